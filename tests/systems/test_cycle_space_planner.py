"""CycleSpacePlanner on its own, with a stub leg planner: latency hold, retries, counters, snapshots."""

from dataclasses import dataclass

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.trajectories import PiecewisePolynomial

from rmini_drake.planning.leg_trajectory import TimedSegment
from rmini_drake.systems.cycle_space_planner import CycleSpacePlanner

Q_START = np.zeros(6)
TARGETS = [np.zeros(6), np.full(6, 0.3)]
LATENCY_S = 0.2
RETRY_S = 0.5
LEG_S = 1.0


@dataclass
class _Result:
    solved: bool
    reason: str
    path_length_rad: float = 0.0
    waypoints: int = 2


@dataclass
class _Timing:
    trajectory: list
    duration_s: float


class StubLegPlanner:
    """Solves every leg as a 1 s straight ramp, except the calls listed in `fail`."""

    def __init__(self, fail=()):
        self.fail = set(fail)
        self.calls = []  # (q_start, target, snapshot, t_effective)

    def time_path(self, waypoints, t0):
        ramp = PiecewisePolynomial.FirstOrderHold([0.0, LEG_S], np.column_stack([waypoints[0], waypoints[-1]]))
        return _Timing([TimedSegment(t0, t0 + LEG_S, ramp, np.array(waypoints[-1]))], LEG_S)

    def plan(self, q_start, target, snapshot, t_effective):
        self.calls.append((np.array(q_start), np.array(target), list(snapshot), t_effective))
        if len(self.calls) - 1 in self.fail:
            return _Result(False, "timeout"), None
        ramp = PiecewisePolynomial.FirstOrderHold([0.0, LEG_S], np.column_stack([q_start, target]))
        segment = TimedSegment(t_effective, t_effective + LEG_S, ramp, np.array(target))
        return _Result(True, "solved", float(np.linalg.norm(np.subtract(target, q_start)))), _Timing([segment], LEG_S)


def _simulate(until_s, *, stub, obstacle_state=None, first_target=1, start_path=None):
    dut = CycleSpacePlanner(leg_planner=stub, targets=TARGETS, q_initial=Q_START,
                            obstacle_names=[] if obstacle_state is None else ["cylinder"], latency_model="fixed",
                            fixed_latency_s=LATENCY_S, retry_delay_s=RETRY_S, period_s=0.01,
                            first_target=first_target, start_path=start_path)
    context = dut.CreateDefaultContext()
    dut.GetInputPort("position_measured").FixValue(context, Q_START)
    if obstacle_state is not None:
        dut.GetInputPort("cylinder.state").FixValue(context, obstacle_state)
    simulator = Simulator(dut, context)
    simulator.AdvanceTo(until_s)
    return dut, simulator.get_context()


def test_ports_are_named():
    dut = CycleSpacePlanner(leg_planner=StubLegPlanner(), targets=TARGETS, q_initial=Q_START,
                            obstacle_names=["cylinder"], latency_model="fixed", fixed_latency_s=LATENCY_S,
                            retry_delay_s=RETRY_S, period_s=0.01)
    inputs = [dut.get_input_port(i).get_name() for i in range(dut.num_input_ports())]
    outputs = [dut.get_output_port(i).get_name() for i in range(dut.num_output_ports())]
    assert inputs == ["position_measured", "cylinder.state"]
    assert outputs == ["command_trajectory", "cycle_status"]


def test_the_command_holds_the_start_during_the_planning_latency():
    dut, context = _simulate(0.05, stub=StubLegPlanner())
    command = dut.GetOutputPort("command_trajectory").Eval(context)
    assert np.allclose(command.value(LATENCY_S - 1e-3), Q_START)


def test_the_leg_takes_effect_after_the_latency():
    dut, context = _simulate(0.05, stub=StubLegPlanner())
    command = dut.GetOutputPort("command_trajectory").Eval(context)
    assert np.allclose(command.value(LATENCY_S + LEG_S / 2), TARGETS[1] / 2)


def test_the_first_leg_goes_to_first_target():
    stub = StubLegPlanner()
    _simulate(0.05, stub=stub, first_target=0)
    assert np.allclose(stub.calls[0][1], TARGETS[0])


def test_a_failed_leg_is_counted():
    dut, context = _simulate(0.1, stub=StubLegPlanner(fail={0}))
    assert dut.cycle_state(context).legs_failed == 1


def test_a_failed_leg_is_logged_unsolved_with_its_reason():
    dut, context = _simulate(0.1, stub=StubLegPlanner(fail={0}))
    record = dut.cycle_state(context).log[0]
    assert (record.solved, record.reason) == (False, "timeout")


def test_a_failed_leg_is_retried_after_the_retry_delay():
    stub = StubLegPlanner(fail={0})
    _simulate(RETRY_S + 0.05, stub=stub)
    assert stub.calls[1][3] == pytest.approx(RETRY_S + LATENCY_S, abs=0.011)


def test_a_failed_leg_holds_until_the_retry():
    stub = StubLegPlanner(fail={0})
    _simulate(RETRY_S - 0.05, stub=stub)
    assert len(stub.calls) == 1


def test_a_leg_that_ran_to_its_end_is_counted_completed():
    dut, context = _simulate(LATENCY_S + LEG_S + 0.05, stub=StubLegPlanner())
    assert dut.cycle_state(context).legs_completed == 1


def test_the_next_leg_plans_to_the_next_target_from_the_last_one():
    stub = StubLegPlanner()
    _simulate(LATENCY_S + LEG_S + 0.05, stub=stub)
    assert np.allclose(stub.calls[1][0], TARGETS[1]) and np.allclose(stub.calls[1][1], TARGETS[0])


def test_cycle_status_counts_completed_failed_started_and_active():
    dut, context = _simulate(LATENCY_S + LEG_S + 0.05, stub=StubLegPlanner())
    assert list(dut.GetOutputPort("cycle_status").Eval(context)) == [1.0, 0.0, 2.0, 1.0]


def test_the_snapshot_holds_a_present_obstacle_position():
    stub = StubLegPlanner()
    _simulate(0.05, stub=stub, obstacle_state=np.array([0.8, 0.1, 0.5, -0.2, 0, 0, 1.0]))
    assert np.allclose(stub.calls[0][2][0], [0.8, 0.1, 0.5])


def test_the_snapshot_marks_an_absent_obstacle_none():
    stub = StubLegPlanner()
    _simulate(0.05, stub=stub, obstacle_state=np.array([0.8, 0.1, 0.5, 0, 0, 0, 0.0]))
    assert stub.calls[0][2] == [None]


ESCAPED = np.full(6, 0.1)


def test_a_start_path_is_followed_before_the_first_leg_is_planned():
    stub = StubLegPlanner()
    _simulate(LEG_S - 0.1, stub=stub, start_path=np.array([Q_START, ESCAPED]))
    assert stub.calls == []


def test_the_first_leg_is_planned_from_where_the_start_path_ends():
    stub = StubLegPlanner()
    _simulate(LEG_S + 0.05, stub=stub, start_path=np.array([Q_START, ESCAPED]))
    assert np.allclose(stub.calls[0][0], ESCAPED)
