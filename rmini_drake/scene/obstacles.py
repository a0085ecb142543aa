"""Placed obstacles: a named shape at a pose (static) or on a motion (moving)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from pydrake.math import RigidTransform

from rmini_drake.scene.obstacle_motion import HarmonicMotion, WaypointMotion
from rmini_drake.scene.shapes import ShapeSpec

# Where an obstacle that is not (yet) in the scene is parked: far below the floor.
ABSENT_POSITION = np.array([0.0, 0.0, -100.0])


@dataclass(frozen=True)
class PlacedObstacle:
    """A named obstacle shape; `pose` is its pose for a static one (ignored for moving)."""

    name: str
    shape: ShapeSpec
    pose: RigidTransform = field(default_factory=RigidTransform)


@dataclass(frozen=True)
class MovingObstacleDef:
    """A validated moving obstacle: its shape and its motion (a function of sim time)."""

    name: str
    shape: ShapeSpec
    motion: HarmonicMotion | WaypointMotion
    appear_time_s: float

    @property
    def placed(self) -> PlacedObstacle:
        return PlacedObstacle(self.name, self.shape)
