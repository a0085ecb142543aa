"""The planning world: r_mini, a floor and obstacles, behind Drake's SceneGraphCollisionChecker.

Static obstacles are welded to the world. Moving obstacles are free bodies of the
checker's plant, so their pose is part of every configuration the checker sees
(DESIGN §3b: poses set in the checker's contexts do not stick). A checker configuration
is therefore the arm's 6 joints plus 7 values (qw qx qy qz x y z) per moving obstacle;
`PlanningWorld.full_configuration` builds one. The obstacles' coordinates carry zero
weight in the distance metric, so edge step size counts arm motion only, and an edge
whose two ends hold different obstacle poses is a space-time check (the obstacle is
interpolated along with the arm).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.plant import CoulombFriction
from pydrake.multibody.tree import SpatialInertia, UnitInertia
from pydrake.planning import (LinearDistanceAndInterpolationProvider, RobotDiagramBuilder,
                              SceneGraphCollisionChecker)
from pydrake.common import Parallelism

from rmini_drake.arm_model import add_r_mini
from rmini_drake.paths import ROBOT_URDF
from rmini_drake.shapes import FLOOR_SIZE, ShapeSpec

# Where an obstacle that is not (yet) in the scene is parked: far below the floor.
ABSENT_POSITION = np.array([0.0, 0.0, -100.0])


@dataclass(frozen=True)
class PlacedObstacle:
    """A named obstacle shape; `pose` is its pose for a static one (ignored for moving)."""

    name: str
    shape: ShapeSpec
    pose: RigidTransform = field(default_factory=RigidTransform)


@dataclass(frozen=True)
class CollisionSettings:
    edge_step_size: float = 0.05  # rad of arm motion between edge samples
    env_padding: float = 0.0  # m added around arm-vs-environment pairs
    self_padding: float = 0.0  # m added around arm-vs-arm pairs
    parallelism: bool = True  # batched checks use all cores


OBSTACLE_COLOR = np.array([0.55, 0.25, 0.75, 0.6])
FLOOR_COLOR = np.array([0.6, 0.6, 0.6, 1.0])


def _register(plant, body, pose, shape, name, color):
    plant.RegisterCollisionGeometry(body, pose, shape, name, CoulombFriction(0.5, 0.5))
    plant.RegisterVisualGeometry(body, pose, shape, name, color)


class PlanningWorld:
    """A SceneGraphCollisionChecker over r_mini and a scene."""

    def __init__(self, static_obstacles: list[PlacedObstacle] = (),
                 moving_obstacles: list[PlacedObstacle] = (),
                 settings: CollisionSettings = CollisionSettings(),
                 urdf_path: Path | str = ROBOT_URDF):
        self.settings = settings
        self.static_obstacles = list(static_obstacles)
        self.moving_obstacles = list(moving_obstacles)
        builder = RobotDiagramBuilder(time_step=0.0)
        plant = builder.plant()
        self.arm = add_r_mini(plant, urdf_path)
        world = plant.world_body()
        _register(plant, world, RigidTransform([0, 0, -FLOOR_SIZE[2] / 2]),
                  ShapeSpec("box", FLOOR_SIZE).to_drake(), "floor", FLOOR_COLOR)
        for obstacle in self.static_obstacles:
            _register(plant, world, obstacle.pose, obstacle.shape.to_drake(), obstacle.name,
                      OBSTACLE_COLOR)
        self._moving_bodies = []
        for obstacle in self.moving_obstacles:
            instance = plant.AddModelInstance(obstacle.name)
            body = plant.AddRigidBody(obstacle.name, instance,
                                      SpatialInertia(1.0, np.zeros(3), UnitInertia(0.01, 0.01, 0.01)))
            _register(plant, body, RigidTransform(), obstacle.shape.to_drake(), obstacle.name,
                      OBSTACLE_COLOR)
            self._moving_bodies.append(body)
        plant.Finalize()
        self.diagram = builder.Build()
        self.plant = self.diagram.plant()
        self.num_positions = self.plant.num_positions()
        self.arm_indices = np.array([self.plant.get_joint(j).position_start()
                                     for j in self.plant.GetJointIndices(self.arm)
                                     if self.plant.get_joint(j).num_positions() == 1])
        self.obstacle_starts = [body.floating_positions_start() for body in self._moving_bodies]
        weights = np.zeros(self.num_positions)
        weights[self.arm_indices] = 1.0
        self.checker = SceneGraphCollisionChecker(
            model=self.diagram,
            robot_model_instances=[self.arm],
            distance_and_interpolation_provider=LinearDistanceAndInterpolationProvider(
                self.plant, weights),
            edge_step_size=settings.edge_step_size,
            env_collision_padding=settings.env_padding,
            self_collision_padding=settings.self_padding,
            implicit_context_parallelism=Parallelism.Max() if settings.parallelism else Parallelism(1),
        )
        self._template = self.full_configuration(np.zeros(6))

    def full_configuration(self, q_arm, obstacle_positions=None) -> np.ndarray:
        """The checker's q: arm joints plus each moving obstacle at the given position.

        obstacle_positions: one xyz (or None for 'absent') per moving obstacle; obstacles
        keep the identity orientation (cylinders stand upright).
        """
        q = np.zeros(self.num_positions) if not hasattr(self, "_template") else self._template.copy()
        q[self.arm_indices] = q_arm
        for k, start in enumerate(self.obstacle_starts):
            position = None if obstacle_positions is None else obstacle_positions[k]
            q[start:start + 4] = (1.0, 0.0, 0.0, 0.0)
            q[start + 4:start + 7] = ABSENT_POSITION if position is None else position
        return q

    def arm_configuration(self, q_full) -> np.ndarray:
        return np.asarray(q_full)[self.arm_indices]

    def config_free(self, q_arm, obstacle_positions=None) -> bool:
        return bool(self.checker.CheckConfigCollisionFree(
            self.full_configuration(q_arm, obstacle_positions)))

    def colliding_pairs(self, q_arm, obstacle_positions=None) -> list[tuple[str, str]]:
        """Names of the geometry pairs in contact at q (for error messages and tests)."""
        plant, context = self.plant, self.checker.plant_context()
        self.checker.UpdatePositions(self.full_configuration(q_arm, obstacle_positions))
        query = plant.get_geometry_query_input_port().Eval(context)
        inspector = query.inspector()
        pairs = []
        for pair in query.ComputePointPairPenetration():
            names = sorted(inspector.GetName(g) for g in (pair.id_A, pair.id_B))
            pairs.append((names[0], names[1]))
        return sorted(set(pairs))

    def clearance(self, q_arm, obstacle_positions=None) -> float:
        """Smallest signed distance between the arm and anything it may touch (m)."""
        clearance = self.checker.CalcRobotClearance(
            self.full_configuration(q_arm, obstacle_positions), 10.0)
        distances = clearance.distances()
        return float(np.min(distances)) if len(distances) else float("inf")
