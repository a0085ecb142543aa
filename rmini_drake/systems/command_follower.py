"""CommandFollower: the committed command trajectory, evaluated at the current time."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from rmini_drake.planning.leg_trajectory import JointCommandTrajectory


class CommandFollower(LeafSystem):
    """Evaluates the committed command trajectory at the current time.

    .. pydrake_system::

        name: command_follower
        input_ports:
        - command_trajectory
        output_ports:
        - position_command

    command_trajectory: abstract JointCommandTrajectory; position_command: joints (6).
    No state.
    """

    def __init__(self):
        super().__init__()
        self.set_name("command_follower")
        self._trajectory = self.DeclareAbstractInputPort(
            "command_trajectory", AbstractValue.Make(JointCommandTrajectory.hold(np.zeros(6), 0.0)))
        # A function of time and the input only (not of the plant's state): evaluated once per step.
        self.DeclareVectorOutputPort("position_command", 6, self._calc,
                                     prerequisites_of_calc={self.time_ticket(),
                                                            self._trajectory.ticket()})

    def _calc(self, context, output):
        output.SetFromVector(self._trajectory.Eval(context).value(context.get_time()))
