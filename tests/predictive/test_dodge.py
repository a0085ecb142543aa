"""dodge_segments: a short move off the best-guess path of an obstacle coming at a parked arm."""

import numpy as np
import pytest
from helpers import sphere_scene

from rmini_drake.planning.leg_trajectory import JointCommandTrajectory
from rmini_drake.predictive.dodge import dodge_segments
from rmini_drake.predictive.prediction import ObstaclePrediction, ScenePrediction
from rmini_drake.predictive.spacetime import SpaceTimeChecker

COARSENESS = 4.0  # as coarse as the planner samples its dodges
START_TOOL = np.array([0.43, 0.25, 0.42])  # where the seed scenario's start pose puts the tool


@pytest.fixture(scope="module")
def sphere_problem():
    return sphere_scene(0.085)[1]


def _coming_at(target, *, distance_m, speed_mps, heading=(0.82, 0.28, 0.42)):
    """An obstacle `distance_m` from `target`, heading straight at it (r4_08's sphere: 0.5 m/s)."""
    away = np.asarray(heading, float) / np.linalg.norm(heading)
    return ScenePrediction((ObstaclePrediction(0, True, 0.0, np.asarray(target) + distance_m * away,
                                               -speed_mps * away, 0.003, 0.02, 1.0, 1.0, 0.01, 3.0),))


def _dodge(problem, prediction, seed=0):
    checker = SpaceTimeChecker(problem.world)
    limits = problem.ik.kinematics.description
    return checker, dodge_segments(checker, problem.world, problem.start_q, 0.0, prediction, until_s=2.0,
                                   velocity_limit=limits.velocity_limits, acceleration_limit=limits.acceleration_limits,
                                   lower=limits.lower_limits, upper=limits.upper_limits,
                                   rng=np.random.default_rng(seed), ceiling_m=0.1, coarseness=COARSENESS)


def test_a_parked_arm_that_the_guess_runs_into_is_given_a_short_move_the_guess_misses(sphere_problem):
    coming = _coming_at(START_TOOL, distance_m=0.6, speed_mps=0.5)
    checker, segments = _dodge(sphere_problem, coming)
    q = sphere_problem.start_q
    staying, _ = checker.nominal_guess(checker.hold(q, 0.0, 2.0), coming, 2.0)
    assert staying < 2.0  # the arm standing still is met on the guess
    assert segments is not None
    command = JointCommandTrajectory(segments)
    np.testing.assert_allclose(command.value(0.0), q)
    assert command.end_time < 1.0  # short: a refuge takes 2-4 s
    assert 0.2 < np.linalg.norm(command.final_position - q) < 0.55
    met, least = checker.nominal_guess(checker.sample(command, 0.0, 2.0), coming, 2.0, ceiling_m=0.1)
    assert met == np.inf and least > 0.0
    assert sphere_problem.world.edge_free(q, command.final_position)


def test_the_same_seed_gives_the_same_dodge(sphere_problem):
    coming = _coming_at(START_TOOL, distance_m=0.6, speed_mps=0.5)
    _, a = _dodge(sphere_problem, coming, seed=3)
    _, b = _dodge(sphere_problem, coming, seed=3)
    np.testing.assert_array_equal(a[-1].q_hold, b[-1].q_hold)


def test_an_obstacle_already_upon_the_arm_leaves_no_dodge(sphere_problem):
    # Centred on the tool: every pose within half a radian is still inside it on the guess.
    upon = _coming_at(START_TOOL, distance_m=0.0, speed_mps=0.0)
    _, segments = _dodge(sphere_problem, upon)
    assert segments is None
