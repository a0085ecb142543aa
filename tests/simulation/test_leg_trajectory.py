import numpy as np
import pytest

from rmini_drake.planning import leg_trajectory
from rmini_drake.planning.leg_trajectory import JointCommandTrajectory, TimedSegment, distinct_waypoints, time_leg
from rmini_drake.planning.world import CollisionSettings, PlanningWorld


@pytest.fixture(scope="module")
def world():
    return PlanningWorld(settings=CollisionSettings(margin=0.02, parallelism=False))


def test_leg_respects_scaled_velocity_and_acceleration_limits(world, kinematics, description):
    waypoints = np.array([[0.5, 1.9, 2.9, 1.3, 3.6, -1.3], [0.0, 2.2, 2.5, 1.0, 3.2, -1.0],
                          [-0.5, 2.0, 2.8, 1.6, 2.6, -1.7]])
    scale = 0.5
    vmax, amax = description.velocity_limits * scale, description.acceleration_limits * scale
    timing = time_leg(waypoints, 2.0, plant=kinematics.plant, velocity_limit=vmax, acceleration_limit=amax, world=world)
    command = JointCommandTrajectory(timing.trajectory)
    assert command.start_time == pytest.approx(2.0) and command.end_time == pytest.approx(2.0 + timing.duration_s)
    ts = np.linspace(command.start_time, command.end_time, 3000)
    velocities = np.array([command.velocity(t) for t in ts])
    assert np.all(np.abs(velocities) <= vmax * 1.005)
    assert np.all(np.abs(_accelerations(timing)) <= amax)  # never over the model's (scaled) limit
    # Starts and ends at rest on the first and last waypoints: legs join without jumps.
    assert np.allclose(command.value(command.start_time), waypoints[0], atol=1e-9)
    assert np.allclose(command.value(command.end_time), waypoints[-1], atol=1e-6)
    assert np.allclose(command.velocity(command.start_time), 0, atol=1e-6)
    assert np.allclose(command.value(command.end_time + 10), waypoints[-1], atol=1e-6)


def _accelerations(timing, samples_per_segment=4000):
    """The timed leg's joint accelerations, sampled densely (Toppra's grid has 200 points)."""
    out = []
    for segment in timing.trajectory:
        if segment.trajectory is None:
            continue
        for tau in np.linspace(0.0, segment.t1 - segment.t0, samples_per_segment):
            out.append(segment.trajectory.EvalDerivative(tau, 2).ravel())
    return np.array(out)


@pytest.mark.parametrize("scale", [1.0, 0.5, 0.1])
def test_sampled_accelerations_of_timed_legs_never_exceed_the_models_limits(world, kinematics, description, scale):
    waypoints = np.array([[0.5, 1.9, 2.9, 1.3, 3.6, -1.3], [0.0, 2.2, 2.5, 1.0, 3.2, -1.0],
                          [-0.5, 2.0, 2.8, 1.6, 2.6, -1.7], [0.3, 1.5, 2.4, 1.2, 3.0, -0.9]])
    amax = description.acceleration_limits * scale
    timing = time_leg(waypoints, 0.0, plant=kinematics.plant, velocity_limit=description.velocity_limits * scale,
                      acceleration_limit=amax, world=world)
    assert np.max(np.abs(_accelerations(timing)) / amax) <= 1.0


def test_slower_speed_scaling_gives_a_longer_leg(world, kinematics, description):
    waypoints = np.array([[0.5, 1.9, 2.9, 1.3, 3.6, -1.3], [-0.5, 2.0, 2.8, 1.6, 2.6, -1.7]])
    def timed(scale):
        return time_leg(waypoints, 0.0, plant=kinematics.plant, velocity_limit=description.velocity_limits * scale,
                        acceleration_limit=description.acceleration_limits * scale, world=world)
    fast, slow = timed(0.5), timed(0.1)
    assert slow.duration_s > 4 * fast.duration_s


def test_hold_then_leg_command_holds_until_the_leg_starts():
    q0, q1 = np.zeros(6), np.ones(6)
    command = JointCommandTrajectory([TimedSegment(0.0, 1.0, None, q0)])
    assert np.allclose(command.value(0.5), q0) and np.allclose(command.velocity(0.5), 0)
    assert np.allclose(JointCommandTrajectory.hold(q1, 3.0).value(100.0), q1)


# A leg of the demo's 0.6 Hz runs, from the start pose: the paths below repeat one of its
# states to within a few nanoradians, as a planner's path can.
REPEAT_START = np.array([0.526627, 1.897765, 2.942576, 1.354746, 3.682115, -1.32021])
REPEAT_MIDDLE = np.array([0.438467, 1.784894, 2.768402, 1.54222, 3.320986, -1.246402])
REPEAT_GOAL = np.array([-0.562498, 2.00936, 2.764062, 1.667247, 2.576148, -1.684885])


def _repeating_paths():
    """Seeded paths with a state repeated at 3.5e-9, 1e-8 and 1e-7 rad: at its start, in its
    middle and just before its end."""
    rng = np.random.default_rng(1)
    for gap in (3.5e-9, 1e-8, 1e-7):
        for _ in range(6):
            nudge = rng.normal(size=6)
            nudge *= gap / np.linalg.norm(nudge)
            yield from (np.array(w) for w in ([REPEAT_START, REPEAT_START + nudge, REPEAT_MIDDLE, REPEAT_GOAL],
                                              [REPEAT_START, REPEAT_MIDDLE, REPEAT_MIDDLE + nudge, REPEAT_GOAL],
                                              [REPEAT_START, REPEAT_MIDDLE, REPEAT_GOAL - nudge, REPEAT_GOAL]))


def test_waypoints_a_few_nanoradians_apart_are_merged_and_the_leg_is_timed(world, kinematics, description):
    # Timing such a path, Drake's Toppra raised SystemExit (not a RuntimeError: nothing caught
    # it, and a 0.6 Hz demo run ended at 19 s with no result) for 1-2 of every 6 repeats here.
    # They are merged now.
    for waypoints in _repeating_paths():
        timing = time_leg(waypoints, 0.0, plant=kinematics.plant, velocity_limit=description.velocity_limits * 0.5,
                          acceleration_limit=description.acceleration_limits * 0.5, world=world)
        command = JointCommandTrajectory(timing.trajectory)
        ts = np.linspace(command.start_time, command.end_time, 400)
        assert np.all(np.isfinite([command.velocity(t) for t in ts]))
        np.testing.assert_allclose(command.value(0.0), REPEAT_START, atol=1e-9)
        np.testing.assert_allclose(command.value(command.end_time), REPEAT_GOAL, atol=1e-6)


def test_merging_keeps_both_ends_and_every_waypoint_farther_apart():
    a, b, c = np.zeros(6), np.full(6, 0.5), np.ones(6)
    merged = distinct_waypoints(np.array([a, a + 1e-9, b, b + 2e-6, c - 1e-8, c]))
    np.testing.assert_array_equal(merged, np.array([a, b, c]))
    np.testing.assert_array_equal(distinct_waypoints(np.array([a, b + 1e-3, c])), np.array([a, b + 1e-3, c]))
    # A leg that goes nowhere is its end alone (a hold, not a spline).
    np.testing.assert_array_equal(distinct_waypoints(np.array([a, a + 1e-7])), (a + 1e-7)[None, :])


def test_a_path_toppra_fails_on_inside_drake_is_a_runtime_error_not_an_exit(kinematics, description, monkeypatch):
    # Unmerged, the same repeats made Drake's Toppra raise SystemExit (4 of 36 with Python 3.11's
    # wheels here, none with 3.12's); the callers fall back on a RuntimeError (straight
    # segments, or the next candidate), so that is what comes out, whichever Toppra trips.
    for waypoints in _repeating_paths():
        try:
            leg_trajectory._toppra(leg_trajectory._spline(waypoints), kinematics.plant,
                                   description.velocity_limits * 0.5, description.acceleration_limits * 0.5)
        except RuntimeError as error:
            assert "Toppra could not time this path" in str(error)
    # And where it does trip: a Toppra whose solve fails that way (Drake's own message).
    failure = "Failure at piecewise_trajectory.cc:19 in PiecewiseTrajectory(): condition failed."

    class TrippingToppra(leg_trajectory.Toppra):
        def SolvePathParameterization(self):
            raise SystemExit(failure)

    monkeypatch.setattr(leg_trajectory, "Toppra", TrippingToppra)
    path = leg_trajectory._spline(np.array([REPEAT_START, REPEAT_MIDDLE, REPEAT_GOAL]))
    with pytest.raises(RuntimeError, match="Toppra could not time this path: Failure at piecewise_trajectory"):
        leg_trajectory._toppra(path, kinematics.plant, description.velocity_limits, description.acceleration_limits)
