import pytest

from rmini_drake.paper import BENCHMARK_BOX_POSE, BENCHMARK_BOX_SIZE
from rmini_drake.planning.motion_planner import seed_ompl
from rmini_drake.planning.world import CollisionSettings, PlacedObstacle, PlanningWorld
from rmini_drake.poses import pose_from_paper_form
from rmini_drake.scene.shapes import ShapeSpec

# One seed for the whole test process (OMPL honours only the first).
seed_ompl(7)


@pytest.fixture(scope="session")
def wall_world():
    wall = PlacedObstacle("benchmark_box", ShapeSpec("box", BENCHMARK_BOX_SIZE),
                          pose_from_paper_form(BENCHMARK_BOX_POSE))
    return PlanningWorld([wall], settings=CollisionSettings(margin=0.025))


@pytest.fixture(scope="session")
def seed_query(wall_world, ik, description):
    from rmini_drake.paper import EQ41_GOAL_POSE, EQ41_INITIAL_POSE
    from rmini_drake.planning.goals import GoalResolver
    resolver = GoalResolver(ik, wall_world)
    start = resolver.resolve(EQ41_INITIAL_POSE, description.configurations["home"]).q
    goal = resolver.resolve(EQ41_GOAL_POSE, start).q
    return start, goal
