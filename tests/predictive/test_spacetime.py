"""SpaceTimeChecker: timed arm motions against predicted obstacle occupancy (Drake distance queries)."""

import dataclasses

import numpy as np
import pytest

from rmini_drake.planning.leg_trajectory import JointCommandTrajectory
from rmini_drake.planning.world import CollisionSettings, PlacedObstacle, PlanningWorld
from rmini_drake.predictive import spacetime
from rmini_drake.predictive.prediction import ObstaclePrediction, ScenePrediction, Trend
from rmini_drake.predictive.reactions import straight_segments
from rmini_drake.predictive.spacetime import MAX_SAMPLE_DT_S, POSE_CACHE_ENTRIES, SpaceTimeChecker
from rmini_drake.scene import ShapeSpec
from rmini_drake.systems.collision_monitor import ObstacleDistances

HOME = np.array([0, np.pi / 2, np.pi, 0, np.pi, 0])  # wrist at about (0.39, 0, 0.49)
TURNED = HOME + np.array([np.pi / 2, 0, 0, 0, 0, 0])  # wrist at about (0, 0.39, 0.49)
MARGIN_M = 0.01


@pytest.fixture(scope="module")
def world():
    cylinder = PlacedObstacle("cyl", ShapeSpec("cylinder", [0.1, 1.0]))
    return PlanningWorld([], [cylinder], settings=CollisionSettings(margin=1e-3, parallelism=False))


@pytest.fixture
def dut(world):
    return SpaceTimeChecker(world)


def _prediction(position, velocity=(0.0, 0.0, 0.0), *, made_at_s=0.0, base_radius_m=0.005):
    """A constant-velocity prediction whose radius is the base radius alone (no drift, no spread)."""
    return ScenePrediction((ObstaclePrediction(
        obstacle=0, present=True, made_at_s=made_at_s, position=np.asarray(position, dtype=float),
        velocity=np.asarray(velocity, dtype=float), position_std_m=0.0, velocity_std_mps=0.0,
        speed_bound_mps=0.0, accel_bound_mps2=0.0, base_radius_m=base_radius_m, confidence=3.0),))


def _snapshot(prediction):
    """The obstacle frozen where it is now: what a check against the current scene sees."""
    p = prediction.obstacles[0]
    return _prediction(p.position, base_radius_m=p.base_radius_m)


# Approaching along -x: far now (1.5 m), at x = 0.3 after 2 s, where the arm holds HOME.
APPROACHING = _prediction([1.5, 0.0, 0.5], [-0.6, 0.0, 0.0])
# Approaching along -y: at y = 0.57 when the arm arrives at TURNED.
CROSSING = _prediction([0.0, 1.5, 0.5], [0.0, -0.45, 0.0])
FAR_SLOW = _prediction([1.5, 0.0, 0.5], [-0.05, 0.0, 0.0])


def _turn_motion(dut):
    trajectory = JointCommandTrajectory(straight_segments([HOME, TURNED], 0.0, np.full(6, 1.0), np.full(6, 2.0)))
    return dut.sample(trajectory, 0.0, trajectory.end_time), trajectory


def test_hold_catches_a_predicted_conflict_later_in_the_hold(dut):
    conflict = dut.first_conflict(dut.hold(HOME, 0.0, 2.0), APPROACHING, MARGIN_M)
    assert conflict is not None
    assert conflict.obstacle == 0
    assert conflict.slack_m < 0


def test_hold_conflict_is_when_the_obstacle_arrives_not_now(dut):
    conflict = dut.first_conflict(dut.hold(HOME, 0.0, 2.0), APPROACHING, MARGIN_M)
    # Now the cylinder's surface is ~0.9 m from the arm; at 0.6 m/s it needs well over a second.
    assert 1.0 < conflict.time_s <= 2.0


def test_snapshot_of_the_approaching_obstacle_sees_no_conflict_in_the_hold(dut):
    assert dut.first_conflict(dut.hold(HOME, 0.0, 2.0), _snapshot(APPROACHING), MARGIN_M) is None


def test_shorter_hold_ends_before_the_obstacle_arrives(dut):
    assert dut.first_conflict(dut.hold(HOME, 0.0, 0.5), APPROACHING, MARGIN_M) is None


def test_arm_motion_into_a_predicted_obstacle_conflicts(dut):
    motion, trajectory = _turn_motion(dut)
    conflict = dut.first_conflict(motion, CROSSING, MARGIN_M)
    assert conflict is not None
    assert conflict.time_s > 0.5 * trajectory.end_time  # the arm gets there late in the motion


def test_snapshot_of_the_crossing_obstacle_sees_the_arm_motion_clear(dut):
    motion, _ = _turn_motion(dut)
    assert dut.first_conflict(motion, _snapshot(CROSSING), MARGIN_M) is None


def test_far_slow_obstacle_gives_no_conflict(dut):
    assert dut.first_conflict(dut.hold(HOME, 0.0, 2.0), FAR_SLOW, MARGIN_M) is None


def test_far_slow_obstacle_gives_no_conflict_with_the_arm_moving(dut):
    motion, _ = _turn_motion(dut)
    assert dut.first_conflict(motion, FAR_SLOW, MARGIN_M) is None


def test_prediction_radius_is_respected(dut):
    # The cylinder at x = 0.9 is ~0.34 m from the arm at HOME.
    hold = dut.hold(HOME, 0.0, 0.2)
    assert dut.first_conflict(hold, _prediction([0.9, 0.0, 0.5], base_radius_m=0.2), MARGIN_M) is None
    assert dut.first_conflict(hold, _prediction([0.9, 0.0, 0.5], base_radius_m=0.4), MARGIN_M) is not None


def test_margin_is_respected(dut):
    hold = dut.hold(HOME, 0.0, 0.2)
    prediction = _prediction([0.9, 0.0, 0.5], base_radius_m=0.2)
    assert dut.first_conflict(hold, prediction, 0.05) is None
    assert dut.first_conflict(hold, prediction, 0.25) is not None


def test_obstacle_not_yet_seen_gives_no_conflict(dut):
    assert dut.first_conflict(dut.hold(HOME, 0.0, 1.0), ScenePrediction.nothing_seen(1), MARGIN_M) is None


def test_prediction_made_later_starts_moving_later(dut):
    # The same approach predicted from t = 1.5 s: at t = 2 s the cylinder is still at x = 1.2.
    late = _prediction([1.5, 0.0, 0.5], [-0.6, 0.0, 0.0], made_at_s=1.5)
    assert dut.first_conflict(dut.hold(HOME, 0.0, 2.0), late, MARGIN_M) is None


def test_hold_samples_cover_the_interval_finely(dut):
    hold = dut.hold(HOME, 1.0, 3.0)
    assert hold.times[0] == 1.0
    assert hold.times[-1] == 3.0
    assert np.max(np.diff(hold.times)) <= MAX_SAMPLE_DT_S + 1e-12


def test_sampled_motion_follows_the_trajectory(dut):
    motion, trajectory = _turn_motion(dut)
    assert motion.times[-1] == pytest.approx(trajectory.end_time)
    np.testing.assert_allclose(motion.qs[0], HOME)
    np.testing.assert_allclose(motion.qs[-1], TURNED, atol=1e-9)
    assert np.max(np.diff(motion.times)) <= MAX_SAMPLE_DT_S + 1e-12


def test_sampled_motion_steps_bound_the_arm_motion(dut):
    motion, _ = _turn_motion(dut)
    assert len(motion.arm_step_m) == len(motion.times) - 1
    assert np.all(motion.arm_step_m > 0)
    assert np.max(motion.arm_step_m) < 0.05


def test_cache_gives_the_same_clear_answer_with_fewer_queries(world):
    # Measured with samples certified by their own queries only (no measured neighbour), so the
    # cache alone is what saves queries.
    dut = SpaceTimeChecker(world)
    dut._proved_by = lambda reference, qs, *rest: np.zeros(len(qs), dtype=bool)
    motion, _ = _turn_motion(dut)
    cache = {}
    assert dut.first_conflict(motion, FAR_SLOW, MARGIN_M, cache=cache) is None
    later = motion.shifted(0.3)
    before = dut.queries
    assert dut.first_conflict(later, FAR_SLOW, MARGIN_M) is None
    uncached = dut.queries - before
    before = dut.queries
    assert dut.first_conflict(later, FAR_SLOW, MARGIN_M, cache=cache) is None
    assert dut.queries - before < uncached


def test_cache_does_not_hide_a_conflict(dut):
    motion, _ = _turn_motion(dut)
    cache = {}
    assert dut.first_conflict(motion, _snapshot(CROSSING), MARGIN_M, cache=cache) is None
    uncached = dut.first_conflict(motion, CROSSING, MARGIN_M)
    cached = dut.first_conflict(motion, CROSSING, MARGIN_M, cache=cache)
    assert cached == uncached


def test_cache_and_shift_give_the_same_conflict_as_a_fresh_check(dut):
    hold = dut.hold(HOME, 0.0, 2.0)
    cache = {}
    dut.first_conflict(hold, FAR_SLOW, MARGIN_M, cache=cache)
    later = hold.shifted(0.5)  # the hold started 0.5 s later: 0.5 s more of the approach
    assert dut.first_conflict(later, APPROACHING, MARGIN_M, cache=cache) == \
        dut.first_conflict(later, APPROACHING, MARGIN_M)


@pytest.mark.parametrize("x", [0.5, 0.58])  # 0.5: a conflict late in the hold; 0.58: a near miss, clear
def test_a_held_pose_keeps_a_stack_of_distances_so_a_sliding_hold_needs_fewer_queries(world, monkeypatch, x):
    # The re-check's hold window slides 20 ms a tick while an obstacle passes close to the pose.
    passing = _prediction([x, -0.8, 0.5], [0.0, 0.4, 0.0])
    holds = [(0.02 * i, 0.02 * i + 2.0) for i in range(25)]
    fresh = [SpaceTimeChecker(world).first_conflict(SpaceTimeChecker(world).hold(HOME, *h), passing, MARGIN_M)
             for h in holds]

    def ticks(entries):
        monkeypatch.setattr(spacetime, "POSE_CACHE_ENTRIES", entries)
        dut, cache = SpaceTimeChecker(world), {}
        answers = [dut.first_conflict(dut.hold(HOME, *h), passing, MARGIN_M, cache=cache) for h in holds]
        return dut.queries, answers

    stacked_queries, stacked = ticks(POSE_CACHE_ENTRIES)
    last_only_queries, last_only = ticks(1)
    assert stacked == fresh == last_only  # the same answers, conflicts included
    assert (fresh[0] is None) == (x > 0.55)
    assert stacked_queries < 0.7 * last_only_queries, (stacked_queries, last_only_queries)


def test_order_tries_the_given_samples_first(dut):
    hold = dut.hold(HOME, 0.0, 2.0)
    last = len(hold.times) - 1
    conflict = dut.first_conflict(hold, APPROACHING, MARGIN_M, order=[last])
    assert conflict.time_s == pytest.approx(2.0)


@pytest.mark.parametrize("prediction", [APPROACHING, FAR_SLOW, _snapshot(APPROACHING)],
                         ids=["approaching", "far_slow", "snapshot"])
def test_min_slack_is_negative_iff_there_is_a_conflict_with_zero_margin(dut, prediction):
    hold = dut.hold(HOME, 0.0, 2.0)
    assert (dut.min_slack(hold, prediction) < 0) == (dut.first_conflict(hold, prediction, 0.0) is not None)


def test_min_slack_of_the_approach_is_negative(dut):
    assert dut.min_slack(dut.hold(HOME, 0.0, 2.0), APPROACHING) < 0


def test_min_slack_of_a_still_obstacle_is_its_clearance_minus_radius(dut, world):
    # No motion: no allowance; the slack is the distance minus the base radius.
    prediction = _prediction([0.9, 0.0, 0.5], base_radius_m=0.1)
    hold = dut.hold(HOME, 0.0, 0.2)
    distance = ObstacleDistances(world, 1.5).distances(HOME, [np.array([0.9, 0.0, 0.5])])[0]
    assert dut.min_slack(hold, prediction) == pytest.approx(distance - 0.1)


def test_min_slack_without_obstacles_seen_is_infinite(dut):
    assert dut.min_slack(dut.hold(HOME, 0.0, 1.0), ScenePrediction.nothing_seen(1)) == np.inf


# Crossing in front of the arm at 6 m/s along +y: at y = -0.15 at t = 0.45 s and y = +0.15 at 0.5 s,
# two consecutive samples of a 1 s hold, and through the arm in between.
DARTING = _prediction([0.35, -0.15 - 6.0 * 0.45, 0.5], [0.0, 6.0, 0.0], base_radius_m=0.0)


def test_darting_obstacle_is_clear_of_the_arm_at_the_samples(world):
    distances = ObstacleDistances(world, 1.5)
    for y in (-0.15, 0.15):
        assert distances.distances(HOME, [np.array([0.35, y, 0.5])])[0] > 0.01


def test_conflict_between_samples_is_caught(dut):
    conflict = dut.first_conflict(dut.hold(HOME, 0.0, 1.0), DARTING, 0.0)
    assert conflict is not None
    assert 0.4 < conflict.time_s < 0.55


# Per-sample margins and the finer samples' cache.

def test_a_margin_per_sample_applies_where_it_is_given(dut, world):
    # A still obstacle 3 cm from HOME (beyond its 5 mm radius): a 1 cm margin passes, a 5 cm
    # one does not, and a per-sample margin fails only where it asks for 5 cm.
    distances = ObstacleDistances(world, 1.5)
    x = 0.6
    while distances.distances(HOME, [np.array([x, 0.0, 0.5])])[0] > 0.035:
        x -= 0.002
    prediction = _prediction([x, 0.0, 0.5])
    hold = dut.hold(HOME, 0.0, 1.0)
    assert dut.first_conflict(hold, prediction, 0.01) is None
    assert dut.first_conflict(hold, prediction, 0.05) is not None
    margins = np.full(len(hold.times), 0.01)
    margins[-3:] = 0.05
    conflict = dut.first_conflict(hold, prediction, margins)
    assert conflict is not None and conflict.time_s >= hold.times[-3] - 1e-9


def test_finer_samples_are_cached_and_give_the_same_answer(dut):
    # The darting obstacle shifted a little later: only the between-samples allowance fails,
    # so the check refines; a second check with the same cache answers with fewer queries.
    prediction = _prediction([0.35, -0.15 - 6.0 * 0.45 - 0.6, 0.5], [0.0, 6.0, 0.0], base_radius_m=0.0)
    hold = dut.hold(HOME, 0.0, 1.0)
    fresh = dut.first_conflict(hold, prediction, 0.0)
    cache = {}
    first = dut.first_conflict(hold, prediction, 0.0, cache=cache)
    # The hold's samples, the finer ones included, share one entry: one pose.
    assert list(cache) == [("at_rest", np.asarray(HOME, dtype=float).tobytes())]
    before = dut.queries
    again = dut.first_conflict(hold, prediction, 0.0, cache=cache)
    assert fresh == first == again
    assert dut.queries - before < len(hold.times)


def _passing_close(world, speed_mps):
    """Crossing in front of HOME along +y at speed_mps, 3 cm clear at its closest (at t = 0.5 s)."""
    distances = ObstacleDistances(world, 1.5)
    x = 0.5
    while distances.distances(HOME, [np.array([x, 0.0, 0.5])])[0] < 0.03:
        x += 0.002
    return _prediction([x, -speed_mps * 0.5, 0.5], [0.0, speed_mps, 0.0], base_radius_m=0.0)


def test_a_near_miss_after_refine_until_is_answered_as_a_conflict_not_refined(dut, world):
    # 2 m/s: 10 cm between 50 ms samples, so the samples by the closest point pass only when
    # refined. Refined they are clear; past refine_until they are a conflict, at a sample after it.
    prediction, hold = _passing_close(world, 2.0), dut.hold(HOME, 0.0, 1.0)
    assert dut.first_conflict(hold, prediction, 0.0) is None
    assert dut.first_conflict(hold, prediction, 0.0, refine_until=1.0) is None
    unrefined = dut.first_conflict(hold, prediction, 0.0, refine_until=0.2)
    assert unrefined is not None and 0.2 < unrefined.time_s < 0.6


def test_a_real_conflict_is_found_at_the_same_sample_whether_refined_or_not(dut):
    hold = dut.hold(HOME, 0.0, 1.0)
    refined = dut.first_conflict(hold, DARTING, 0.0)
    assert refined is not None
    assert dut.first_conflict(hold, DARTING, 0.0, refine_until=0.0) == refined


def test_intrusion_until_a_time_counts_only_what_comes_before_it(dut):
    # The approaching cylinder reaches the parked arm after more than a second.
    hold = dut.hold(HOME, 0.0, 3.0)
    distances = {}
    assert dut.intrusion(hold, APPROACHING, MARGIN_M, cache=distances, until_s=0.5) == 0.0
    total = dut.intrusion(hold, APPROACHING, MARGIN_M, cache=distances)
    assert total > 0.0
    # The distances measured for the first half-second are reused, and agree with a fresh count.
    assert total == pytest.approx(dut.intrusion(hold, APPROACHING, MARGIN_M))


def test_a_hold_far_from_the_obstacle_needs_a_query_or_two_and_still_sees_it_arrive(dut):
    # One pose throughout: a distance measured at one sample bounds the others through how far
    # the obstacle moved, so a parked arm 1 m from a slow obstacle is certified by ~1 query ...
    slow = _prediction([1.5, 0.0, 0.5], [-0.05, 0.0, 0.0])
    hold = dut.hold(HOME, 0.0, 3.0)
    before = dut.queries
    assert dut.first_conflict(hold, slow, MARGIN_M) is None
    assert dut.queries - before <= 2 < len(hold.times)
    # ... and the approaching cylinder is still caught where it arrives (as sample by sample).
    conflict = dut.first_conflict(hold, APPROACHING, MARGIN_M)
    samples = [k for k in range(len(hold.times))
               if dut.first_conflict(dut.hold(HOME, hold.times[k], hold.times[k]), APPROACHING, MARGIN_M)]
    assert conflict is not None and conflict.time_s <= hold.times[samples[0]] + 1e-9


@pytest.mark.parametrize("prediction", [FAR_SLOW, APPROACHING, CROSSING, _snapshot(CROSSING)],
                         ids=["far", "approaching", "crossing", "crossing-snapshot"])
def test_samples_proved_clear_by_a_measured_one_skip_their_query_and_change_no_answer(world, prediction):
    # d(q', c') >= d(q, c) - (arm displacement bound q -> q') - |c' - c|: a motion far from the
    # obstacle is certified by a few queries; the answer is the one a query per sample gives.
    dut, every_sample = SpaceTimeChecker(world), SpaceTimeChecker(world)
    every_sample._proved_by = lambda reference, qs, *rest: np.zeros(len(qs), dtype=bool)
    motion, _ = _turn_motion(dut)
    conflict = dut.first_conflict(motion, prediction, MARGIN_M)
    assert conflict == every_sample.first_conflict(motion, prediction, MARGIN_M)
    assert dut.queries <= every_sample.queries
    assert dut.intrusion(motion, prediction, MARGIN_M) == pytest.approx(
        every_sample.intrusion(motion, prediction, MARGIN_M), abs=1e-12)
    if prediction is FAR_SLOW:
        assert conflict is None and dut.queries < len(motion.times) / 4


POSES = [HOME, TURNED, HOME + np.array([-np.pi / 2, 0, 0, 0, 0, 0]), HOME + np.array([0, -0.4, 0.3, 0, 0, 0])]


@pytest.mark.parametrize("prediction", [FAR_SLOW, APPROACHING, CROSSING], ids=["far", "approaching", "crossing"])
def test_parked_poses_scored_together_get_each_pose_own_hold_answer(dut, prediction):
    # Scoring poses together shares the prediction's arrays between their holds; each answer
    # is the one that pose's own hold check gives.
    together = dut.parked_clear_until(POSES, 0.0, 3.0, prediction, MARGIN_M)
    alone = [dut.first_conflict(dut.hold(q, 0.0, 3.0), prediction, MARGIN_M) for q in POSES]
    assert together == [np.inf if c is None else c.time_s for c in alone]
    if prediction is APPROACHING:
        assert np.isfinite(together[0])  # the obstacle arrives where HOME holds


@pytest.mark.parametrize("prediction", [FAR_SLOW, APPROACHING, CROSSING], ids=["far", "approaching", "crossing"])
def test_coarse_unrefined_scores_are_within_one_coarse_sample_of_the_fine_ones(dut, prediction):
    # The cheap scoring a reaction ranks refuges by: half the samples, each keeping half the
    # obstacle's travel to its neighbours, near misses not refined.
    fine = dut.parked_clear_until(POSES, 0.0, 3.0, prediction, MARGIN_M)
    coarse = dut.parked_clear_until(POSES, 0.0, 3.0, prediction, MARGIN_M, coarseness=2.0, refine=False)
    step = 2.0 * MAX_SAMPLE_DT_S
    assert all(c == f or abs(c - f) <= step + 1e-9 for c, f in zip(coarse, fine))
    if prediction is FAR_SLOW:
        assert coarse == fine == [np.inf] * len(POSES)
    else:
        assert any(np.isfinite(coarse))


def test_coarser_samples_are_fewer_and_a_motion_they_pass_is_clear_at_every_fine_sample(dut):
    trajectory = JointCommandTrajectory(straight_segments([HOME, TURNED], 0.0, np.full(6, 1.0), np.full(6, 2.0)))
    fine = dut.sample(trajectory, 0.0, trajectory.end_time)
    coarse = dut.sample(trajectory, 0.0, trajectory.end_time, coarseness=2.0)
    assert len(coarse.times) < 0.6 * len(fine.times)
    assert np.max(coarse.arm_step_m) <= 2.5 * np.max(fine.arm_step_m)
    assert len(dut.hold(HOME, 0.0, 2.0, coarseness=2.0).times) < 0.6 * len(dut.hold(HOME, 0.0, 2.0).times)
    # An obstacle standing 0.2 m off the turn's path (|c| = 0.6 m, the wrist sweeps radius 0.39):
    # the coarse check passes it, and so does every sample 4x finer, without any allowance.
    beside = _prediction([0.42, 0.42, 0.5])
    assert dut.first_conflict(coarse, beside, MARGIN_M) is None
    dense = dut.sample(trajectory, 0.0, trajectory.end_time, coarseness=0.25)
    _, bare = dut.requirements(dense, beside, MARGIN_M, allowance=False)
    assert all(dut.distances(q, [np.array([0.42, 0.42, 0.5])])[0] >= need[0] for q, need in zip(dense.qs, bare))


def test_nominal_contact_follows_the_predicted_centres_without_their_radius_or_the_margin(dut):
    # APPROACHING reaches the arm holding HOME after about 2 s; with a 0.3 m radius it conflicts 1 s sooner.
    wide = ScenePrediction((dataclasses.replace(APPROACHING.obstacles[0], base_radius_m=0.3),))
    hold = dut.hold(HOME, 0.0, 3.0)
    assert dut.first_conflict(hold, wide, MARGIN_M).time_s < 1.2
    assert not dut.nominal_contact(hold, wide, until_s=1.2)  # its centre is far from the arm until then
    assert dut.nominal_contact(hold, wide)  # it gets there
    assert dut.nominal_contact(hold, APPROACHING) == dut.nominal_contact(hold, wide)  # the radius does not count
    assert not dut.nominal_contact(hold, FAR_SLOW)
    assert not dut.nominal_contact(hold, ScenePrediction.nothing_seen(1))


def test_nominal_contact_follows_the_trend_of_an_obstacle_at_the_end_of_its_swing(dut):
    # At rest at x = 0.9 m (a constant-velocity guess: it stays there), its trend accelerating
    # it back toward the arm at 1 m/s^2: it reaches the arm holding HOME within 1 s.
    still = ScenePrediction((dataclasses.replace(FAR_SLOW.obstacles[0], position=np.array([0.9, 0.0, 0.5]),
                                                 velocity=np.zeros(3)),))
    trend = Trend(np.array([0.9, 0.0, 0.5]), np.zeros(3), np.array([-1.0, 0.0, 0.0]))
    turning = ScenePrediction((dataclasses.replace(still.obstacles[0], trend=trend),))
    hold = dut.hold(HOME, 0.0, 1.2)
    assert not dut.nominal_contact(hold, still)
    assert dut.nominal_contact(hold, turning)
    assert not dut.nominal_contact(hold, turning, until_s=0.5)  # still 0.775 m off at 0.5 s
    # Distances measured at the occupancy's centres (another place) are not taken for the trend's.
    cache = {}
    dut.intrusion(hold, turning, MARGIN_M, cache=cache)
    assert cache and dut.nominal_contact(hold, turning, cache=cache)
    assert not dut.nominal_contact(hold, still, cache=cache)


def test_nominal_guess_clearance_is_the_least_best_guess_distance_up_to_its_ceiling(dut):
    hold = dut.hold(HOME, 0.0, 1.2)  # the obstacle's centre comes from x = 1.5 to 0.78 m
    centres = APPROACHING.nominal_at_arrays(hold.times)
    exact = min(float(dut.distances(HOME, [row[0]])[0]) for row in centres)
    assert 0.05 < exact < 1.0
    assert dut.nominal_guess(hold, APPROACHING, ceiling_m=10.0)[1] == pytest.approx(exact)
    assert dut.nominal_guess(hold, APPROACHING, ceiling_m=0.05)[1] == 0.05  # nothing below it
    assert dut.nominal_guess(hold, APPROACHING, until_s=0.5, ceiling_m=10.0)[1] > exact + 0.2  # 0.42 m farther then
    assert dut.nominal_guess(hold, ScenePrediction.nothing_seen(1), ceiling_m=0.1)[1] == 0.1


def test_a_span_no_motion_has_is_refused_at_once_not_sampled_until_memory_runs_out(dut):
    # Sampled at >= 1 ms steps, an end time of inf (or days away) would grow a list until the
    # machine ran out of memory; it is a caller's bug, named at once.
    q = np.zeros(6)
    trajectory = JointCommandTrajectory.hold(q, 0.0)
    for t1 in (np.inf, np.nan, 1e6):
        with pytest.raises(ValueError, match="not finite or longer than"):
            dut.sample(trajectory, 0.0, t1)
        with pytest.raises(ValueError, match="not finite or longer than"):
            dut.hold(q, 0.0, t1)
    assert len(dut.sample(trajectory, 0.0, 10.0).times) > 1 and len(dut.hold(q, 0.0, 10.0).times) > 1
