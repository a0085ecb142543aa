"""StatusWatchdog: the driver's lcmt_panda_status decoded, and its age watched."""

from __future__ import annotations

import time

import numpy as np
from drake import lcmt_panda_status
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem

from rmini_drake.lcm_conventions import HEALTHY_MODES, STATION_FAULT_NONE, STATION_FAULT_ROBOT_MODE, STATION_FAULT_STALE


class StatusWatchdog(LeafSystem):
    """Decodes lcmt_panda_status and watches its age.

    .. pydrake_system::

        name: status_watchdog
        input_ports:
        - status
        output_ports:
        - position
        - velocity
        - fault

    status: abstract lcmt_panda_status, from an LcmSubscriberSystem.
    position (6), velocity (6), fault (1): 0 healthy, 1 robot_mode not
      idle/move (driver or arm fault), 2 no new status for `timeout_s`.
    Discrete state, four groups: clock [last robot_utime, age (s), wall clock of the last
      update], position (6), velocity (6), robot_mode (1); updated every `period_s`; it
      starts from the first status, never from zeros.

    The age is wall time during which the diagram was listening and heard nothing: each
    update adds the wall time since the previous one, but at most `MAX_COUNTED_GAP_S`, so
    a stall of the diagram itself (a long plan, during which no LCM is pumped and the arm
    holds its last command) is not mistaken for a silent arm; sim time cannot be used,
    as the simulator catches up after a stall far faster than status arrives.
    """

    MAX_COUNTED_GAP_S = 0.02

    def __init__(self, first_status: lcmt_panda_status, timeout_s: float, period_s: float = 0.005):
        super().__init__()
        self.set_name("status_watchdog")
        self._timeout = timeout_s
        self._status = self.DeclareAbstractInputPort("status", AbstractValue.Make(lcmt_panda_status()))
        self._clock = self.DeclareDiscreteState(BasicVector([float(first_status.robot_utime), 0.0, time.monotonic()]))
        self._position = self.DeclareDiscreteState(BasicVector(np.asarray(first_status.joint_position, dtype=float)))
        self._velocity = self.DeclareDiscreteState(BasicVector(np.asarray(first_status.joint_velocity, dtype=float)))
        self._mode = self.DeclareDiscreteState(BasicVector([float(first_status.robot_mode)]))
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)
        self.DeclareVectorOutputPort("position", 6, lambda c, o: o.SetFromVector(self._group(c, self._position)),
                                     prerequisites_of_calc={self.xd_ticket()})
        self.DeclareVectorOutputPort("velocity", 6, lambda c, o: o.SetFromVector(self._group(c, self._velocity)),
                                     prerequisites_of_calc={self.xd_ticket()})
        self.DeclareVectorOutputPort("fault", 1, self._calc_fault, prerequisites_of_calc={self.xd_ticket()})

    @staticmethod
    def _group(context, index):
        return context.get_discrete_state(index).get_value()

    def _update(self, context, discrete_state):
        message = self._status.Eval(context)
        last_utime, age, last_wall = self._group(context, self._clock)
        now = time.monotonic()
        age += min(now - last_wall, self.MAX_COUNTED_GAP_S)
        if message.num_joints == 6 and float(message.robot_utime) != last_utime:
            last_utime, age = float(message.robot_utime), 0.0
            discrete_state.get_mutable_vector(self._position).SetFromVector(message.joint_position)
            discrete_state.get_mutable_vector(self._velocity).SetFromVector(message.joint_velocity)
            discrete_state.get_mutable_vector(self._mode).SetFromVector([float(message.robot_mode)])
        discrete_state.get_mutable_vector(self._clock).SetFromVector([last_utime, age, now])

    def _calc_fault(self, context, output):
        age = self._group(context, self._clock)[1]
        mode = int(self._group(context, self._mode)[0])
        if age > self._timeout:
            output.SetFromVector([STATION_FAULT_STALE])
        elif mode not in HEALTHY_MODES:
            output.SetFromVector([STATION_FAULT_ROBOT_MODE])
        else:
            output.SetFromVector([STATION_FAULT_NONE])
