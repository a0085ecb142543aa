import numpy as np
import pytest

from rmini_drake.model_facts import solve_eq41_poses
from rmini_drake.paper import BENCHMARK_BOX_POSE, BENCHMARK_BOX_SIZE
from rmini_drake.planning.world import CollisionSettings, PlacedObstacle, PlanningWorld
from rmini_drake.poses import pose_from_paper_form
from rmini_drake.scene.shapes import ShapeSpec


@pytest.fixture(scope="module")
def wall_world():
    wall = PlacedObstacle("benchmark_box", ShapeSpec("box", BENCHMARK_BOX_SIZE),
                          pose_from_paper_form(BENCHMARK_BOX_POSE))
    return PlanningWorld([wall], settings=CollisionSettings(parallelism=False))


def test_every_named_configuration_is_free_of_self_collision_and_floor(floor_world, description):
    for name, q in description.configurations.items():
        assert (description.lower_limits <= q).all() and (q <= description.upper_limits).all(), name
        assert floor_world.config_free(q), (name, floor_world.colliding_pairs(q))


def test_adjacent_links_are_filtered_but_folded_wrist_self_collides(floor_world):
    # Home: adjacent links touch at every joint yet nothing is reported.
    assert floor_world.colliding_pairs(np.array([0, np.pi / 2, np.pi, 0, np.pi, 0])) == []
    # Folding the tool flange back onto the forearm roll yoke is a real self-collision
    # (link 6 vs link 4, not adjacent), so filtering is not hiding everything.
    pairs = floor_world.colliding_pairs(np.array([0, np.pi / 2, np.pi, 0, 0.0, 0]))
    assert ("r_mini::r_mini_link4_collision0", "r_mini::r_mini_link6_collision0") in pairs


def test_dh_zero_puts_the_forearm_through_the_floor(floor_world):
    assert ("floor", "r_mini::r_mini_link3_collision2") in floor_world.colliding_pairs(np.zeros(6))


def test_eq41_solutions_from_home_are_free_of_the_benchmark_box(wall_world, ik, description):
    for name, result in solve_eq41_poses(ik, description.configurations["home"]).items():
        assert wall_world.config_free(result.q), (name, wall_world.colliding_pairs(result.q))
        assert wall_world.clearance(result.q) > 0.01
