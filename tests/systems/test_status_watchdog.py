"""StatusWatchdog on its own: decodes status, starts from the first one, flags stale status and faults."""

import numpy as np
from drake import lcmt_panda_status
from pydrake.common.value import AbstractValue
from pydrake.systems.analysis import Simulator

from rmini_drake.lcm_conventions import (
    STATION_FAULT_NONE,
    STATION_FAULT_ROBOT_MODE,
    STATION_FAULT_STALE,
    RobotMode,
)
from rmini_drake.systems.status_watchdog import StatusWatchdog

TIMEOUT_S = 0.1


def _status(utime, q, mode=RobotMode.kMove):
    status = lcmt_panda_status()
    status.num_joints = 6
    status.robot_utime = utime
    status.robot_mode = int(mode)
    status.joint_position = list(q)
    status.joint_velocity = [0.1] * 6
    return status


FIRST = _status(1000, np.arange(6) * 0.1)


def _dut_with_input(message):
    dut = StatusWatchdog(FIRST, TIMEOUT_S)
    context = dut.CreateDefaultContext()
    dut.GetInputPort("status").FixValue(context, AbstractValue.Make(message))
    return dut, context


def _advance(dut, context, seconds, realtime=False):
    simulator = Simulator(dut, context)
    if realtime:
        simulator.set_target_realtime_rate(1.0)  # the age counts wall time
    simulator.AdvanceTo(seconds)
    return simulator.get_context()


def test_it_starts_from_the_first_status_not_zeros():
    dut, context = _dut_with_input(FIRST)
    assert np.allclose(dut.GetOutputPort("position").Eval(context), FIRST.joint_position)


def test_velocity_comes_from_status():
    dut, context = _dut_with_input(FIRST)
    assert np.allclose(dut.GetOutputPort("velocity").Eval(context), 0.1)


def test_fresh_healthy_status_is_no_fault():
    dut, context = _dut_with_input(FIRST)
    assert dut.GetOutputPort("fault").Eval(context)[0] == STATION_FAULT_NONE


def test_a_new_status_updates_the_position():
    q = np.full(6, 0.7)
    dut, context = _dut_with_input(_status(2000, q))
    context = _advance(dut, context, 0.02)
    assert np.allclose(dut.GetOutputPort("position").Eval(context), q)


def test_status_that_stops_advancing_goes_stale():
    dut, context = _dut_with_input(FIRST)  # robot_utime never advances
    context = _advance(dut, context, 3 * TIMEOUT_S, realtime=True)
    assert dut.GetOutputPort("fault").Eval(context)[0] == STATION_FAULT_STALE


def test_a_reflex_mode_is_a_robot_mode_fault():
    dut, context = _dut_with_input(_status(2000, FIRST.joint_position, RobotMode.kReflex))
    context = _advance(dut, context, 0.02)
    assert dut.GetOutputPort("fault").Eval(context)[0] == STATION_FAULT_ROBOT_MODE


def test_a_status_with_the_wrong_joint_count_is_ignored():
    wrong = _status(2000, np.full(6, 0.7))
    wrong.num_joints = 7
    wrong.joint_position = [0.7] * 7
    dut, context = _dut_with_input(wrong)
    context = _advance(dut, context, 0.02)
    assert np.allclose(dut.GetOutputPort("position").Eval(context), FIRST.joint_position)
