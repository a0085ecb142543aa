"""CommandEncoder: position commands as lcmt_panda_command, frozen while the station is faulted."""

from __future__ import annotations

import numpy as np
from drake import lcmt_panda_command, lcmt_panda_status
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem

from rmini_drake.lcm_conventions import COMMAND_PERIOD_S, STATION_FAULT_NONE


class CommandEncoder(LeafSystem):
    """Position command -> lcmt_panda_command (position mode), silent while the station is faulted.

    .. pydrake_system::

        name: command_encoder
        input_ports:
        - position
        - fault
        output_ports:
        - command

    position: joints (6); fault: the station's fault code (1, lcm_conventions.STATION_FAULT_*);
    command: abstract lcmt_panda_command, published by an LcmPublisherSystem.
    Discrete state: [time of the last healthy command, its joints (6)], every COMMAND_PERIOD_S.
    While faulted it repeats the last healthy command's timestamp, so the driver sees no new
    command and holds the arm when that command expires.
    """

    def __init__(self, q_initial):
        super().__init__()
        self.set_name("command_encoder")
        self._position = self.DeclareVectorInputPort("position", 6)
        self._fault = self.DeclareVectorInputPort("fault", 1)
        self._last = self.DeclareDiscreteState(BasicVector(np.concatenate([[0.0], q_initial])))
        self.DeclarePeriodicDiscreteUpdateEvent(COMMAND_PERIOD_S, 0.0, self._update)
        self.DeclareAbstractOutputPort("command", lambda: AbstractValue.Make(lcmt_panda_command()), self._calc,
                                       prerequisites_of_calc={self.xd_ticket()})

    def _update(self, context, discrete_state):
        if self._fault.Eval(context)[0] == STATION_FAULT_NONE:
            discrete_state.get_mutable_vector(self._last).SetFromVector(
                np.concatenate([[context.get_time()], self._position.Eval(context)]))

    def _calc(self, context, output):
        last = context.get_discrete_state(self._last).get_value()
        message = lcmt_panda_command()
        message.utime = int(last[0] * 1e6)
        message.num_joint_position = 6
        message.joint_position = list(last[1:])
        message.num_joint_velocity = 0
        message.joint_velocity = []
        message.num_joint_torque = 0
        message.joint_torque = []
        message.control_mode_expected = lcmt_panda_status.CONTROL_MODE_POSITION
        output.set_value(message)
