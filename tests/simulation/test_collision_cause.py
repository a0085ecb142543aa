"""Collision causes: the running leg re-checked against its own snapshot, on the real collision model."""

import numpy as np
import pytest

from rmini_drake.planning.world import CollisionSettings, PlacedObstacle, PlanningWorld
from rmini_drake.scene import ShapeSpec
from rmini_drake.simulation import collision_cause as cc
from rmini_drake.systems.collision_monitor import ObstacleDistances

HOME = np.array([0, np.pi / 2, np.pi, 0, np.pi, 0])  # reaching forward along +x, wrist near (0.39, 0, 0.49)
AWAY = np.array([np.pi / 2, np.pi / 2, np.pi, 0, np.pi, 0])  # the same, turned to +y
TOUCHING = (0.35, 0.0, 0.5)  # the cylinder through the forearm at HOME
BESIDE = (0.15, 0.28, 0.5)  # beside the forearm at HOME, nearer the base axis than TOUCHING


@pytest.fixture(scope="module")
def distances():
    cylinder = PlacedObstacle("cylinder", ShapeSpec("cylinder", (0.1, 1.0)))
    world = PlanningWorld(moving_obstacles=[cylinder], settings=CollisionSettings(parallelism=False))
    return ObstacleDistances(world).by_name


def _leg(effective, duration, snapshot):
    return {"solved": True, "effective_at_s": effective, "duration_s": duration, "snapshot": snapshot}


def _cause(distances, snapshot, *, measured=HOME, commanded=HOME, t=3.0):
    legs = [_leg(0.1, 2.0, [None]), _leg(2.2, 2.0, [snapshot])]
    return cc.collision_cause(t, "cylinder", legs, moving_names=["cylinder"], measured_q=measured,
                              commanded_q=commanded, distances=distances)


def test_the_geometry_of_this_test(distances):
    assert distances(HOME, [TOUCHING])["cylinder"] < 0
    assert distances(HOME, [BESIDE])["cylinder"] > 0
    assert distances(AWAY, [TOUCHING])["cylinder"] > 0


def test_no_contact_has_no_cause(distances):
    assert cc.collision_cause(None, None, [], moving_names=["cylinder"]) is None


def test_a_leg_planned_before_the_obstacle_appeared(distances):
    assert _cause(distances, None, t=1.0) == cc.ABSENT


def test_an_arm_holding_after_its_last_leg(distances):
    assert _cause(distances, TOUCHING, t=5.0) == cc.HOLDING


def test_an_arm_moving_outside_a_leg_was_reacting(distances):
    legs = [_leg(0.1, 2.0, [None]), _leg(2.2, 2.0, [TOUCHING])]
    assert cc.collision_cause(5.0, "cylinder", legs, moving_names=["cylinder"], measured_q=HOME, commanded_q=HOME,
                              distances=distances, commanded_moving=True) == cc.REACTING


def test_clear_in_its_snapshot_is_an_outdated_snapshot(distances):
    assert _cause(distances, (1.5, 0.0, 0.5)) == cc.OUTDATED


def test_an_obstacle_sliding_sideways_into_the_arm_is_an_outdated_snapshot(distances):
    # Nearer the base axis in the snapshot than at contact: judged by that distance this
    # was "already that close in the snapshot"; re-checked, the arm was clear of it there.
    assert np.hypot(*BESIDE[:2]) < np.hypot(*TOUCHING[:2])
    assert _cause(distances, BESIDE) == cc.OUTDATED


def test_in_collision_with_its_snapshot_where_it_was_planned_is_a_planning_fault(distances):
    assert _cause(distances, TOUCHING) == cc.PLANNING_FAULT


def test_in_collision_with_its_snapshot_only_where_it_was_measured_is_a_tracking_fault(distances):
    assert _cause(distances, TOUCHING, commanded=AWAY) == cc.TRACKING_FAULT
