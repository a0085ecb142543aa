"""CommandFollower on its own: the committed trajectory evaluated at the context's time."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.trajectories import PiecewisePolynomial

from rmini_drake.planning.leg_trajectory import JointCommandTrajectory, TimedSegment
from rmini_drake.systems.command_follower import CommandFollower

Q0 = np.zeros(6)
Q1 = np.full(6, 0.5)


def _ramp_command():
    ramp = PiecewisePolynomial.FirstOrderHold([0.0, 2.0], np.column_stack([Q0, Q1]))
    return JointCommandTrajectory([TimedSegment(0.0, 1.0, None, Q0), TimedSegment(1.0, 3.0, ramp, Q1)])


def _evaluate(t):
    dut = CommandFollower()
    context = dut.CreateDefaultContext()
    dut.GetInputPort("command_trajectory").FixValue(context, AbstractValue.Make(_ramp_command()))
    context.SetTime(t)
    return dut.GetOutputPort("position_command").Eval(context)


def test_ports_are_named():
    dut = CommandFollower()
    assert dut.get_input_port().get_name() == "command_trajectory"
    assert dut.get_output_port().get_name() == "position_command"


def test_it_holds_during_a_hold_segment():
    assert np.allclose(_evaluate(0.5), Q0)


def test_it_follows_a_timed_segment_from_its_start_time():
    assert np.allclose(_evaluate(2.0), 0.5 * (Q0 + Q1))


def test_it_holds_the_last_value_after_the_end():
    assert np.allclose(_evaluate(10.0), Q1)


def test_it_has_no_state():
    assert CommandFollower().CreateDefaultContext().num_total_states() == 0
