"""CommandEncoder on its own: position commands as lcmt_panda_command, frozen while faulted."""

import numpy as np
from drake import lcmt_panda_status
from pydrake.systems.analysis import Simulator

from rmini_drake.lcm_conventions import STATION_FAULT_NONE, STATION_FAULT_STALE
from rmini_drake.systems.command_encoder import CommandEncoder

Q_INITIAL = np.zeros(6)
Q_COMMAND = np.full(6, 0.25)


def _run(fault, until_s=0.055):
    dut = CommandEncoder(Q_INITIAL)
    context = dut.CreateDefaultContext()
    dut.GetInputPort("position").FixValue(context, Q_COMMAND)
    dut.GetInputPort("fault").FixValue(context, [fault])
    simulator = Simulator(dut, context)
    simulator.AdvanceTo(until_s)
    return dut.GetOutputPort("command").Eval(simulator.get_context())


def test_healthy_commands_carry_the_input_position():
    assert np.allclose(_run(STATION_FAULT_NONE).joint_position, Q_COMMAND)


def test_healthy_commands_carry_the_latest_update_time():
    assert _run(STATION_FAULT_NONE).utime == 50_000


def test_commands_are_position_mode_with_six_joints():
    message = _run(STATION_FAULT_NONE)
    assert (message.num_joint_position, message.control_mode_expected) == (6, lcmt_panda_status.CONTROL_MODE_POSITION)


def test_the_timestamp_is_frozen_while_faulted():
    assert _run(STATION_FAULT_STALE).utime == 0


def test_the_position_is_frozen_while_faulted():
    assert np.allclose(_run(STATION_FAULT_STALE).joint_position, Q_INITIAL)
