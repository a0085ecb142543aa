"""waiting.py: which obstacles roam, the cover of a sweep, and a pose's clearance from it."""

import dataclasses

import numpy as np
import pytest
from helpers import sphere_scene

from rmini_drake.predictive.prediction import ObstaclePrediction, PeriodicModel, ScenePrediction
from rmini_drake.predictive.spacetime import SpaceTimeChecker
from rmini_drake.predictive.waiting import ROAMING_AFTER_S, SweepDistances, roaming, sweep_clearance, sweep_cover

START_TOOL = np.array([0.43, 0.25, 0.42])  # where the seed scenario's start pose puts the tool


@pytest.fixture(scope="module")
def sphere_problem():
    return sphere_scene(0.05)[1]


def round_the_tool(centre, reach_m=0.3):
    """Points reach_m from `centre` ahead of it, to either side, above and below (none behind,
    where the arm is): a sweep that goes round it without any point of it near; the box they
    span holds it."""
    return np.asarray(centre) + reach_m * np.array([[1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]])


def roamer(sweep, *, tracked_s=20.0, periodic=None, present=True, obstacle=0):
    z = np.zeros(3)
    return ObstaclePrediction(obstacle, present, 0.0, np.array([1.0, 0.0, 0.5]), z, 0.003, 0.01, 1.0, 1.0, 0.01, 3.0,
                              sweep=None if sweep is None else np.asarray(sweep, float), tracked_s=tracked_s,
                              periodic=periodic)


def test_only_an_obstacle_tracked_long_without_a_period_roams():
    sweep = round_the_tool(START_TOOL)
    periodic = PeriodicModel(period_s=2.0, times=np.arange(-2.0, 1e-9, 0.05),
                             positions=np.tile([1.0, 0.0, 0.5], (41, 1)), mismatch_m=0.005)
    prediction = ScenePrediction((roamer(sweep, obstacle=0), roamer(sweep, periodic=periodic, obstacle=1),
                                  roamer(sweep, tracked_s=ROAMING_AFTER_S - 0.5, obstacle=2),
                                  roamer(None, obstacle=3), roamer(sweep, present=False, obstacle=4)))
    assert roaming(prediction) == [0]
    assert roaming(prediction, after_s=ROAMING_AFTER_S - 1.0) == [0, 2]


def test_a_sweeps_cover_keeps_its_points_and_fills_the_box_between_them():
    rng = np.random.default_rng(0)
    # A tilted box's worth of sweep points (the cover must not assume the world's axes).
    rotation, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    local = rng.uniform([-0.4, -0.3, -0.1], [0.4, 0.3, 0.1], size=(40, 3))
    sweep = np.array([0.7, 0.0, 0.5]) + local @ rotation.T
    cover = sweep_cover(sweep, 0.2)
    assert all(np.any(np.all(np.isclose(cover, p), axis=1)) for p in sweep)
    inside = np.array([0.7, 0.0, 0.5]) + rng.uniform(local.min(axis=0), local.max(axis=0), size=(200, 3)) @ rotation.T
    gaps = np.min(np.linalg.norm(inside[:, None, :] - cover[None, :, :], axis=2), axis=1)
    assert np.max(gaps) <= 0.2 * np.sqrt(3) / 2 + 1e-9
    assert len(cover) < len(sweep) + 120  # 0.8 x 0.6 x 0.2 m at 0.2 m: a few dozen grid points


@pytest.fixture
def round_the_start(sphere_problem):
    """(checker, its SweepDistances, a sweep that goes round the start pose's tool, the start pose)."""
    checker = SpaceTimeChecker(sphere_problem.world)
    return checker, SweepDistances(checker), ScenePrediction((roamer(round_the_tool(START_TOOL)),)), \
        sphere_problem.start_q


def test_a_pose_the_sweep_goes_round_is_near_it_by_its_cover_though_far_from_every_point(round_the_start):
    _, distances, prediction, q = round_the_start
    by_points = sweep_clearance(distances, q, prediction, [0], covered=False)
    by_cover = sweep_clearance(distances, q, prediction, [0], covered=True)
    assert by_points > 0.15  # WAIT_SEPARATION_M: far enough, by its points alone
    assert by_cover < 0.1  # within a grid step of the tool: the box's face runs through it
    # The same sweep 1 m away along y: far by its cover too.
    aside = ScenePrediction((roamer(round_the_tool(START_TOOL + [0.0, 1.0, 0.0])),))
    assert sweep_clearance(distances, q, aside, [0], covered=True) > 0.4


def test_sweep_distances_are_measured_once_per_pose_and_sweep(round_the_start):
    checker, distances, prediction, q = round_the_start
    first = sweep_clearance(distances, q, prediction, [0], covered=False)
    queries = checker.queries
    assert sweep_clearance(distances, q, prediction, [0], covered=False) == first
    assert checker.queries == queries
    moved = ScenePrediction((dataclasses.replace(prediction.obstacles[0],
                                                 sweep=prediction.obstacles[0].sweep + [0.0, 0.05, 0.0]),))
    sweep_clearance(distances, q, moved, [0], covered=False)
    assert checker.queries == queries + len(moved.obstacles[0].sweep)
