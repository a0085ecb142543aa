import numpy as np
import pytest
from pydrake.math import RigidTransform

from rmini_drake.errors import RminiUserError
from rmini_drake.paper import EQ41_GOAL_POSE
from rmini_drake.planning import results as R
from rmini_drake.planning.joint_space import JOINT_SPACE_PLANNERS, PlannerSettings
from rmini_drake.planning.motion_planner import MotionPlanner, check_planner_name
from rmini_drake.planning.task_space_rrt import TASK_SPACE_RRT
from rmini_drake.planning.world import CollisionSettings, PlacedObstacle, PlanningWorld
from rmini_drake.poses import pose_from_paper_form
from rmini_drake.scene.shapes import ShapeSpec


def _assert_valid_path(world, result, start, goal):
    assert result.solved, result.reason
    assert np.allclose(result.path[0], start) and np.allclose(result.path[-1], goal)
    for a, b in zip(result.path[:-1], result.path[1:]):
        assert world.edge_free(a, b)


@pytest.mark.parametrize("name", ["RRT", "RRTConnect", "PRM", "RRTstar", "KPIECE1", "BKPIECE1", "LBKPIECE1"])
def test_moveit_default_planners_solve_the_seed_query(wall_world, seed_query, ik, name):
    start, goal = seed_query
    planner = MotionPlanner(wall_world, PlannerSettings(name=name, time_limit_s=10.0), ik)
    result = planner.plan(start, goal)
    _assert_valid_path(wall_world, result, start, goal)
    assert result.planning_time_s < 10.0 and result.collision_checks > 0


def test_every_exposed_planner_is_selectable_by_name():
    for name in (*JOINT_SPACE_PLANNERS, TASK_SPACE_RRT):
        assert check_planner_name(name) == name
    with pytest.raises(RminiUserError, match="unknown planner 'RRTFast'"):
        check_planner_name("RRTFast")


def test_pose_goal_becomes_the_nearest_collision_free_ik_solution(wall_world, seed_query, ik):
    start, goal = seed_query
    result = MotionPlanner(wall_world, PlannerSettings(name="RRTConnect"), ik).plan(start, EQ41_GOAL_POSE)
    _assert_valid_path(wall_world, result, start, goal)
    reached = ik.kinematics.tool_pose(result.path[-1])
    assert np.allclose(reached.translation(), pose_from_paper_form(EQ41_GOAL_POSE).translation(), atol=1e-6)


def test_simplification_shortens_paths_and_can_be_turned_off(wall_world, seed_query, ik):
    start, goal = seed_query
    raw = [MotionPlanner(wall_world, PlannerSettings(name="RRTConnect", simplify=False), ik).plan(start, goal)
           for _ in range(5)]
    simple = [MotionPlanner(wall_world, PlannerSettings(name="RRTConnect"), ik).plan(start, goal)
              for _ in range(5)]
    assert not any(r.simplified for r in raw) and all(r.simplified for r in simple)
    assert np.median([r.path_length_rad for r in simple]) < np.median([r.path_length_rad for r in raw])


def test_start_in_collision_is_reported(wall_world, seed_query, ik):
    _, goal = seed_query
    inside_wall = np.array([0.0, np.pi / 2, np.pi, 0, np.pi, 0])  # forearm through the box
    result = MotionPlanner(wall_world, PlannerSettings(), ik).plan(inside_wall, goal)
    assert not result.solved and result.reason == R.START_IN_COLLISION and len(result.path) == 0


def test_goal_in_collision_is_reported(wall_world, seed_query, ik):
    start, _ = seed_query
    result = MotionPlanner(wall_world, PlannerSettings(), ik).plan(start, [0.0, np.pi / 2, np.pi, 0, np.pi, 0])
    assert not result.solved and result.reason == R.GOAL_IN_COLLISION


def test_unreachable_pose_goal_is_reported(wall_world, seed_query, ik):
    start, _ = seed_query
    result = MotionPlanner(wall_world, PlannerSettings(), ik).plan(start, [0, 0, 0, 1, 1.4, 0.2, 0.4])
    assert not result.solved and result.reason == R.GOAL_UNREACHABLE


def test_timeout_is_reported(wall_world, seed_query, ik):
    start, goal = seed_query
    result = MotionPlanner(wall_world, PlannerSettings(name="RRT", time_limit_s=1e-4), ik).plan(start, goal)
    assert not result.solved and result.reason == R.TIMEOUT
    assert result.planning_time_s < 0.5


def test_non_positive_time_limit_is_rejected(wall_world, ik):
    with pytest.raises(RminiUserError, match="time_limit_s"):
        MotionPlanner(wall_world, PlannerSettings(time_limit_s=0.0), ik)


@pytest.mark.parametrize("trees", ["connect", "single"])
def test_task_space_rrt_maps_a_pose_path_to_joints(ik, trees):
    # Two trees (the default) and the paper's one tree (Algorithm 2 as written).
    world = PlanningWorld(settings=CollisionSettings(margin=0.02))
    start = np.array([0.3, 1.9, 2.9, 0.2, 3.5, 0.1])
    goal_q = np.array([0.1, 1.8, 2.8, 0.3, 3.3, 0.0])
    goal_pose = ik.kinematics.tool_pose(goal_q)
    result = MotionPlanner(world, PlannerSettings(name=TASK_SPACE_RRT, time_limit_s=10.0), ik,
                           task_space_options=dict(trees=trees)).plan(start, goal_pose)
    assert result.solved, result.reason
    assert np.allclose(result.path[0], start)
    reached = ik.kinematics.tool_pose(result.path[-1])
    assert np.linalg.norm(reached.translation() - goal_pose.translation()) < 1e-3
    for a, b in zip(result.path[:-1], result.path[1:]):
        assert np.max(np.abs(b - a)) <= 1.0 and world.edge_free(a, b)


def test_task_space_rrt_reports_a_goal_pose_out_of_reach_before_searching(ik):
    # Its goal tree is rooted at the goal pose's joints: a pose no IK reaches is said at once.
    world = PlanningWorld(settings=CollisionSettings(margin=0.02))
    start = np.array([0.3, 1.9, 2.9, 0.2, 3.5, 0.1])
    far = RigidTransform([1.6, 0.0, 0.4])
    result = MotionPlanner(world, PlannerSettings(name=TASK_SPACE_RRT, time_limit_s=0.2), ik).plan(start, far)
    assert not result.solved and result.reason == R.GOAL_UNREACHABLE


def test_task_space_rrt_crosses_the_wall_with_a_certified_joint_path(wall_world, seed_query, ik):
    # Two trees (the default): every step within max_joint_step (no IK branch jumps), every
    # edge certified, the goal pose reached. (The paper's one tree solves 12 of 50 such
    # queries in 10 s: README.)
    start, goal = seed_query
    planner = MotionPlanner(wall_world, PlannerSettings(name=TASK_SPACE_RRT, time_limit_s=20.0), ik)
    result = planner.plan(start, EQ41_GOAL_POSE)
    _assert_valid_path(wall_world, result, start, goal)
    assert np.max(np.abs(np.diff(result.path, axis=0))) <= 1.0


def test_task_space_rrt_keeps_joints_only_for_poses_a_motion_reached(wall_world, seed_query, ik):
    # A pose tried from one parent and refused is solved again from the next one's joints.
    from rmini_drake.planning.task_space_rrt import TaskSpaceRrt
    start, goal = seed_query
    dut = TaskSpaceRrt(wall_world, ik, PlannerSettings(name=TASK_SPACE_RRT))
    state = dut.space.allocState()
    dut._poses.set_state(state, ik.kinematics.tool_pose(goal))
    assert dut.tree_joints(state) is None
    near_goal = dut.solve(state, goal + 0.05)
    assert near_goal is not None and np.allclose(near_goal, goal, atol=1e-3)
    assert dut.tree_joints(state) is None  # solving is not accepting
    dut.accept(state, near_goal)
    assert np.array_equal(dut.tree_joints(state), near_goal)
    with pytest.raises(ValueError, match="trees"):
        TaskSpaceRrt(wall_world, ik, PlannerSettings(name=TASK_SPACE_RRT), trees="both")


def test_moving_obstacle_snapshot_is_planned_around(ik):
    cylinder = PlacedObstacle("cylinder", ShapeSpec("cylinder", (0.1, 1.0)))
    world = PlanningWorld(moving_obstacles=[cylinder], settings=CollisionSettings(margin=0.02))
    start = np.array([0.6, np.pi / 2, np.pi, 0, np.pi, 0])
    goal = np.array([-0.6, np.pi / 2, np.pi, 0, np.pi, 0])
    snapshot = [np.array([0.45, 0.0, 0.5])]  # between the two, where the straight sweep passes
    assert not world.edge_free(start, goal, snapshot, snapshot)
    result = MotionPlanner(world, PlannerSettings(name="RRTConnect"), ik).plan(start, goal, snapshot)
    assert result.solved
    for a, b in zip(result.path[:-1], result.path[1:]):
        assert world.edge_free(a, b, snapshot, snapshot)


def test_a_screened_path_through_a_thin_plate_is_never_returned(ik):
    # The straight edge crosses a 2 mm plate; screening it at its two ends only lets the
    # planner connect straight through. Certification must refuse that path, and the
    # final certified attempt must plan around the plate.
    plate = PlacedObstacle("plate", ShapeSpec("box", (0.6, 0.002, 1.0)), RigidTransform([0.4, 0.0, 0.5]))
    world = PlanningWorld([plate], settings=CollisionSettings(margin=0.01))
    start = np.array([0.6, np.pi / 2, np.pi, 0, np.pi, 0])
    goal = start.copy()
    goal[0] = -0.6
    settings = PlannerSettings(name="RRTConnect", time_limit_s=10.0, screen_coarseness=1e6, screened_attempts=2)
    result = MotionPlanner(world, settings, ik).plan(start, goal)
    assert result.solved, result.reason
    assert result.attempts == 3
    _assert_valid_path(world, result, start, goal)
    assert not world.edge_free(start, goal)


def test_screened_planning_returns_certified_paths_on_the_seed_query(wall_world, seed_query, ik):
    # (The certificate proves each sample keeps the margin and what lies between keeps clear,
    # not the margin: the dense re-check is made in the same scene without it, as `rmini bench`
    # makes it. Re-checked in the margined world a 0.01 rad sample between two certified ones
    # failed once in CI: 3 of 300 paths fail that way, 0 of the same 300 collide.)
    from rmini_drake.benchmarks.planner_benchmark import dense_colliding_samples
    start, goal = seed_query
    bare = PlanningWorld(wall_world.static_obstacles, settings=CollisionSettings(margin=1e-9))
    planner = MotionPlanner(wall_world, PlannerSettings(name="RRTConnect", screen_coarseness=3.0), ik)
    for _ in range(10):
        result = planner.plan(start, goal)
        _assert_valid_path(wall_world, result, start, goal)
        # Re-checked without the margin every 0.01 rad: no sample collides.
        assert dense_colliding_samples(bare, result.path, 0.01) == 0


def test_invalid_screening_settings_are_rejected():
    with pytest.raises(RminiUserError, match="screen_coarseness"):
        PlannerSettings(screen_coarseness=0.5).validate()
    with pytest.raises(RminiUserError, match="screened_attempts"):
        PlannerSettings(screened_attempts=-1).validate()
