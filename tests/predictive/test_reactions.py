"""Braking and straight rest-to-rest motions: continuity, rest, and the joint limits."""

import numpy as np
import pytest

from rmini_drake.predictive.reactions import brake, refuge_candidates, straight_segments

Q = np.array([0.1, 1.2, 2.9, -0.3, 3.0, 0.2])
V = np.array([0.8, -0.4, 0.0, 1.5, -0.2, 0.05])
ACCEL = np.array([2.0, 2.0, 3.0, 4.0, 4.0, 5.0])
VEL = np.array([1.0, 1.0, 1.2, 2.0, 2.0, 2.5])
DT = 1e-3


def _derivatives(segment):
    """Positions, and velocities and accelerations by finite differences, over the segment."""
    duration = segment.t1 - segment.t0
    tau, dt = np.linspace(0.0, duration, int(np.ceil(duration / DT)) + 1, retstep=True)
    q = np.array([segment.trajectory.value(s).ravel() for s in tau])
    v = np.diff(q, axis=0) / dt
    a = np.diff(v, axis=0) / dt
    return q, v, a


def _segment_value(segment, tau):
    return segment.trajectory.value(tau).ravel()


def _segment_velocity(segment, tau):
    return segment.trajectory.EvalDerivative(tau, 1).ravel()


# brake

def test_brake_starts_at_the_current_position_and_velocity():
    segment = brake(Q, V, 2.0, ACCEL).segment
    np.testing.assert_allclose(_segment_value(segment, 0.0), Q, atol=1e-12)
    np.testing.assert_allclose(_segment_velocity(segment, 0.0), V, atol=1e-9)


def test_brake_starts_when_asked():
    result = brake(Q, V, 2.0, ACCEL)
    assert result.segment.t0 == 2.0


def test_brake_ends_at_rest_at_its_stop_pose():
    result = brake(Q, V, 2.0, ACCEL)
    duration = result.segment.t1 - result.segment.t0
    np.testing.assert_allclose(_segment_velocity(result.segment, duration), 0.0, atol=1e-9)
    np.testing.assert_allclose(_segment_value(result.segment, duration), result.stop_q, atol=1e-12)
    assert result.stop_time_s == pytest.approx(result.segment.t1)


def test_brake_never_exceeds_the_acceleration_limits():
    _, _, a = _derivatives(brake(Q, V, 0.0, ACCEL).segment)
    assert np.all(np.abs(a) <= ACCEL * (1 + 1e-6) + 1e-6)


def test_brake_uses_the_full_limit_of_the_limiting_joint():
    _, _, a = _derivatives(brake(Q, V, 0.0, ACCEL).segment)
    assert np.max(np.abs(a) / ACCEL) == pytest.approx(1.0, rel=1e-3)


def test_brake_takes_the_slowest_joints_stopping_time():
    result = brake(Q, V, 1.0, ACCEL)
    assert result.stop_time_s - 1.0 == pytest.approx(np.max(np.abs(V) / ACCEL))


def test_brake_stays_on_the_line_of_motion():
    q, _, _ = _derivatives(brake(Q, V, 0.0, ACCEL).segment)
    direction = V / np.linalg.norm(V)
    offsets = q - Q
    along = offsets @ direction
    np.testing.assert_allclose(offsets, np.outer(along, direction), atol=1e-9)


def test_brake_never_reverses():
    _, v, _ = _derivatives(brake(Q, V, 0.0, ACCEL).segment)
    assert np.all(v * V >= -1e-9)


def test_brake_at_rest_has_no_segment():
    result = brake(Q, np.zeros(6), 3.0, ACCEL)
    assert result.segment is None
    np.testing.assert_array_equal(result.stop_q, Q)
    assert result.stop_time_s == 3.0


def test_harder_limits_brake_sooner():
    assert brake(Q, V, 0.0, 2 * ACCEL).stop_time_s < brake(Q, V, 0.0, ACCEL).stop_time_s


# straight_segments

A = np.array([0.0, 1.5, 3.0, 0.0, 3.0, 0.0])
B = np.array([1.2, 1.0, 2.5, 0.4, 2.6, 0.3])


def _limits_hold(segment):
    _, v, a = _derivatives(segment)
    return np.all(np.abs(v) <= VEL * (1 + 1e-6) + 1e-6), np.all(np.abs(a) <= ACCEL * (1 + 1e-3) + 1e-3)


@pytest.mark.parametrize("goal", [B, A + 0.05 * (B - A)], ids=["trapezoidal", "triangular"])
def test_straight_segment_reaches_the_goal_at_rest(goal):
    (segment,) = straight_segments([A, goal], 1.0, VEL, ACCEL)
    duration = segment.t1 - segment.t0
    np.testing.assert_allclose(_segment_value(segment, 0.0), A, atol=1e-12)
    np.testing.assert_allclose(_segment_value(segment, duration), goal, atol=1e-9)
    np.testing.assert_allclose(_segment_velocity(segment, 0.0), 0.0, atol=1e-9)
    np.testing.assert_allclose(_segment_velocity(segment, duration), 0.0, atol=1e-9)


@pytest.mark.parametrize("goal", [B, A + 0.05 * (B - A)], ids=["trapezoidal", "triangular"])
def test_straight_segment_stays_within_the_velocity_limits(goal):
    (segment,) = straight_segments([A, goal], 0.0, VEL, ACCEL)
    assert _limits_hold(segment)[0]


@pytest.mark.parametrize("goal", [B, A + 0.05 * (B - A)], ids=["trapezoidal", "triangular"])
def test_straight_segment_stays_within_the_acceleration_limits(goal):
    (segment,) = straight_segments([A, goal], 0.0, VEL, ACCEL)
    assert _limits_hold(segment)[1]


def test_long_straight_segment_cruises_at_the_limiting_joints_velocity_limit():
    (segment,) = straight_segments([A, B], 0.0, VEL, ACCEL)
    _, v, _ = _derivatives(segment)
    assert np.max(np.abs(v) / VEL) == pytest.approx(1.0, rel=1e-3)


def test_straight_segment_stays_on_the_line():
    (segment,) = straight_segments([A, B], 0.0, VEL, ACCEL)
    q, _, _ = _derivatives(segment)
    s = (q - A) @ (B - A) / ((B - A) @ (B - A))
    np.testing.assert_allclose(q, A + np.outer(s, B - A), atol=1e-9)
    assert np.all(np.diff(s) >= -1e-12)


def test_shorter_move_is_faster():
    (long,) = straight_segments([A, B], 0.0, VEL, ACCEL)
    (short,) = straight_segments([A, A + 0.3 * (B - A)], 0.0, VEL, ACCEL)
    assert short.t1 - short.t0 < long.t1 - long.t0


def test_higher_limits_are_faster():
    (slow,) = straight_segments([A, B], 0.0, VEL, ACCEL)
    (fast,) = straight_segments([A, B], 0.0, 2 * VEL, 2 * ACCEL)
    assert fast.t1 - fast.t0 < slow.t1 - slow.t0


def test_waypoints_give_consecutive_segments():
    C = np.array([0.5, 1.2, 2.0, -0.2, 3.1, 0.1])
    segments = straight_segments([A, B, C], 2.0, VEL, ACCEL)
    assert len(segments) == 2
    assert segments[0].t0 == 2.0
    assert segments[1].t0 == pytest.approx(segments[0].t1)
    np.testing.assert_allclose(segments[1].q_hold, C)
    np.testing.assert_allclose(_segment_value(segments[1], 0.0), B, atol=1e-9)


def test_repeated_waypoint_is_skipped():
    segments = straight_segments([A, A, B], 0.0, VEL, ACCEL)
    assert len(segments) == 1
    np.testing.assert_allclose(_segment_value(segments[0], 0.0), A, atol=1e-12)


def test_no_motion_gives_a_hold():
    (segment,) = straight_segments([A, A], 1.5, VEL, ACCEL)
    assert segment.trajectory is None
    assert segment.t0 == segment.t1 == 1.5
    np.testing.assert_array_equal(segment.q_hold, A)


# refuge_candidates

@pytest.fixture(scope="module")
def world():
    from rmini_drake.planning.world import CollisionSettings, PlacedObstacle, PlanningWorld
    from rmini_drake.scene import ShapeSpec
    cylinder = PlacedObstacle("cyl", ShapeSpec("cylinder", [0.1, 1.0]))
    return PlanningWorld([], [cylinder], settings=CollisionSettings(margin=1e-3, parallelism=False))


def _refuges(world, description, seed, count=5):
    return refuge_candidates(world, description.lower_limits, description.upper_limits, [A, B], count=count,
                             seed=seed)


def test_refuges_start_with_the_named_poses(world, description):
    refuges = _refuges(world, description, 3)
    np.testing.assert_array_equal(refuges[0], A)
    np.testing.assert_array_equal(refuges[1], B)


def test_refuges_add_the_requested_count(world, description):
    assert len(_refuges(world, description, 3, count=5)) == 2 + 5


def test_random_refuges_are_free_and_within_the_joint_limits(world, description):
    for q in _refuges(world, description, 3)[2:]:
        assert world.config_free(q)
        assert np.all(q >= description.lower_limits) and np.all(q <= description.upper_limits)


def test_refuges_are_reproducible_by_seed(world, description):
    a, b = _refuges(world, description, 3), _refuges(world, description, 3)
    assert all(np.array_equal(p, q) for p, q in zip(a, b))
    c = _refuges(world, description, 4)
    assert not np.array_equal(a[2], c[2])
