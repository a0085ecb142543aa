"""The driver's safety filter, rule by rule, with explicit times."""

import numpy as np
import pytest

from rmini_drake.hardware.safety import Action, SafetyConfig, SafetyFilter
from rmini_drake.lcm_conventions import DriverFault

HOME = np.array([0.0, 1.5708, 3.1416, 0.0, 3.1416, 0.0])


@pytest.fixture
def config(description):
    return SafetyConfig(lower=description.lower_limits, upper=description.upper_limits,
                        velocity_limits=description.velocity_limits, period=0.01, limit_margin=0.05,
                        jump_threshold=0.3, command_expiry=0.1, startup_guard=0.5, reset_tolerance=0.05)


@pytest.fixture
def running(config):
    """A filter whose arm reported HOME at t=0 and whose start-up guard is over at t=1."""
    safety = SafetyFilter(config)
    safety.on_status(HOME, 0, 0.0)
    return safety


def test_nothing_is_sent_before_the_first_arm_status(config):
    safety = SafetyFilter(config)
    assert safety.decide(0.0).action is Action.NOTHING
    assert safety.offer_command(HOME, 0.0) == "startup"


def test_commands_are_refused_during_the_startup_guard(running):
    assert running.offer_command(HOME + 0.01, 0.49) == "startup"
    assert running.decide(0.49).action is Action.HOLD
    assert running.faults(0.49) & DriverFault.STARTUP_GUARD
    assert running.offer_command(HOME + 0.01, 0.51) is None
    assert running.decide(0.51).action is Action.TRACK
    assert running.counters.rejected_startup == 1


def test_commands_are_clamped_inside_the_limits_minus_the_margin(config):
    near_limit = HOME.copy()
    near_limit[0] = config.upper[0] - 0.1
    safety = SafetyFilter(config)
    safety.on_status(near_limit, 0, 0.0)
    beyond = near_limit.copy()
    beyond[0] = config.upper[0] + 0.1
    assert safety.offer_command(beyond, 1.0) is None
    target = None
    for k in range(100):
        target = safety.decide(1.0 + 0.01 * k).target
        safety.offer_command(beyond, 1.0 + 0.01 * k)
    assert target[0] == pytest.approx(config.upper[0] - 0.05)
    assert safety.counters.commands_clamped >= 1


def test_each_step_is_limited_to_velocity_limit_times_period(running, config):
    goal = HOME + 0.25
    running.offer_command(goal, 1.0)
    first = running.decide(1.0).target
    np.testing.assert_allclose(first - HOME, config.velocity_limits * 0.01)
    running.offer_command(goal, 1.01)
    second = running.decide(1.01).target
    np.testing.assert_allclose(second - first, config.velocity_limits * 0.01)


def test_a_jump_is_rejected_latched_and_cleared_only_by_a_reset_at_the_current_pose(running):
    jump = HOME.copy()
    jump[2] += 0.5
    assert running.offer_command(jump, 1.0) == "jump"
    assert running.decide(1.0).action is Action.HOLD
    assert running.faults(1.0) & DriverFault.JUMP
    assert running.offer_command(HOME + 0.01, 1.1) == "faulted"  # even a small one, until reset
    assert running.offer_reset(HOME + 0.2, 1.2) is not None  # not the current pose
    assert running.faults(1.2) & DriverFault.JUMP
    assert running.offer_reset(HOME + 0.01, 1.3) is None
    assert running.decide(1.3).action is Action.RESET
    assert not running.faults(1.3) & DriverFault.JUMP
    running.on_reset_confirmed()
    assert running.offer_command(HOME + 0.01, 1.4) is None
    assert running.decide(1.4).action is Action.TRACK


def test_a_reset_is_resent_until_confirmed_and_gives_up_after_its_timeout(running):
    running.offer_reset(HOME, 1.0)
    assert [running.decide(1.0 + 0.1 * k).action for k in range(5)] == [Action.RESET] * 5
    assert running.decide(1.6).action is Action.HOLD
    assert running.counters.resets_failed == 1


def test_an_arm_fault_refuses_commands_and_holds(running):
    running.on_status(HOME, 0x0001, 1.0)  # the arm's watchdog latched
    assert running.offer_command(HOME, 1.0) == "faulted"
    assert running.decide(1.0).action is Action.HOLD
    assert running.faults(1.0) & DriverFault.ARM_FAULT


def test_a_command_older_than_its_expiry_makes_the_arm_hold(running):
    running.offer_command(HOME + 0.01, 1.0)
    assert running.decide(1.099).action is Action.TRACK
    assert running.decide(1.101).action is Action.HOLD
    assert running.faults(1.101) & DriverFault.COMMAND_STALE
    assert running.counters.commands_expired == 1


def test_tracking_resumes_from_the_measured_pose_after_a_hold(running, config):
    running.offer_command(HOME + 0.2, 1.0)
    for k in range(5):
        running.decide(1.0 + 0.01 * k)
    running.decide(1.5)  # expired: hold
    running.on_status(HOME + 0.03, 0, 1.5)
    running.offer_command(HOME + 0.2, 1.6)
    target = running.decide(1.6).target
    np.testing.assert_allclose(target, HOME + 0.03 + config.velocity_limits * 0.01)


def test_a_lost_link_forces_a_hold(running):
    running.offer_command(HOME + 0.01, 1.0)
    assert running.decide(1.0, link_ok=False).action is Action.HOLD


def test_malformed_commands_are_counted_and_flagged(running):
    running.reject_malformed("joint_count")
    assert running.counters.rejected_joint_count == 1
    assert running.faults(1.0) & DriverFault.BAD_COMMAND
    running.offer_command(HOME, 1.0)
    assert not running.faults(1.0) & DriverFault.BAD_COMMAND


def test_a_new_session_restarts_the_guard_and_forgets_old_commands(running):
    running.offer_command(HOME + 0.01, 1.0)
    running.restart_session()
    assert running.decide(1.01).action is Action.HOLD
    running.on_status(HOME, 0, 2.0)
    assert running.offer_command(HOME + 0.01, 2.1) == "startup"
    assert running.offer_command(HOME + 0.01, 2.6) is None
