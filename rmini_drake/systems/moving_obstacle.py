"""MovingObstacle: a scripted obstacle, drawn through SceneGraph and reported to the planner."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import FramePoseVector
from pydrake.math import RigidTransform
from pydrake.systems.framework import LeafSystem

from rmini_drake.scene import ABSENT_POSITION

STATE_SIZE = 7  # x, y, z, vx, vy, vz, present (1 or 0)


def unpack_state(state) -> tuple[bool, np.ndarray, np.ndarray]:
    state = np.asarray(state)
    return bool(state[6] > 0.5), state[:3], state[3:6]


class MovingObstacle(LeafSystem):
    """An obstacle moving on a scripted path (harmonic or waypoints), a function of time.

    .. pydrake_system::

        name: moving_obstacle_<name>
        output_ports:
        - geometry_pose
        - state

    geometry_pose: FramePoseVector for its illustration frame in SceneGraph (so meshcat
    draws it); parked far below the floor while absent.
    state: [x, y, z, vx, vy, vz, present] (7), position of the obstacle's origin (m) and
    velocity (m/s); present is 0 before the appear time.
    No inputs, no state: everything follows from the context's time.
    """

    def __init__(self, name: str, motion, frame_id):
        super().__init__()
        self.set_name(f"moving_obstacle_{name}")
        self._motion = motion
        self._frame_id = frame_id
        # Functions of time only: declared so, Drake's cache serves repeated evaluations.
        self.DeclareAbstractOutputPort("geometry_pose", lambda: AbstractValue.Make(FramePoseVector()), self._calc_pose,
                                       prerequisites_of_calc={self.time_ticket()})
        self.DeclareVectorOutputPort("state", STATE_SIZE, self._calc_state, prerequisites_of_calc={self.time_ticket()})

    def _calc_pose(self, context, output):
        sample = self._motion.sample(context.get_time())
        poses = output.get_mutable_value()
        poses.clear()
        poses.set_value(self._frame_id, RigidTransform(sample.position if sample.present else ABSENT_POSITION))

    def _calc_state(self, context, output):
        sample = self._motion.sample(context.get_time())
        output.SetFromVector(np.concatenate([sample.position, sample.velocity, [1.0 if sample.present else 0.0]]))
