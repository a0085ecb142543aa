"""step_out_pose: the nearest pose that keeps a route's full margin from a sweep a cycle pose touches."""

import numpy as np
import pytest
from helpers import REPO

from rmini_drake.modes.predictive import make_predictive_leg_planner, region_planner
from rmini_drake.predictive.planner import END_GHOST_MARGIN_M
from rmini_drake.predictive.step_out import step_out_pose
from rmini_drake.scenario.loader import build_planning_problem, load_scenario


@pytest.fixture(scope="module")
def setting():
    scenario = load_scenario(REPO / "scenarios" / "seed_dynamic_50.yaml", overrides={"planning.mode": "predictive"})
    problem = build_planning_problem(scenario, parallelism=False)
    planner = region_planner(scenario, make_predictive_leg_planner(scenario, problem).planner.settings)
    # The paper's cylinder over its whole stroke, as 12 ghosts; the near end (x = 0.3 m) is
    # 2 cm from the start pose, inside the region world's 3 cm margin.
    ghosts = [np.array([x, 0.0, 0.5]) for x in np.linspace(0.3, 1.7, 12)]
    return problem, planner.world, ghosts


def _dut(problem, world, ghosts, **kw):
    description = problem.ik.kinematics.description
    shrunk = END_GHOST_MARGIN_M - world.settings.margin
    args = dict(edge_ghosts=ghosts, edge_padding=[shrunk] + [0.0] * (len(ghosts) - 1),
                lower=description.lower_limits, upper=description.upper_limits, rng=np.random.default_rng(0))
    args.update(kw)
    return step_out_pose(world, problem.start_q, ghosts, **args)


def test_a_pose_touching_the_sweep_steps_out_to_a_near_pose_that_keeps_the_full_margin(setting):
    problem, world, ghosts = setting
    assert not world.config_free(problem.start_q, ghosts)
    stepped = _dut(problem, world, ghosts)
    assert stepped is not None
    assert world.config_free(stepped, ghosts)
    assert np.linalg.norm(stepped - problem.start_q) <= 1.0 + 1e-9
    description = problem.ik.kinematics.description
    assert np.all(stepped >= description.lower_limits) and np.all(stepped <= description.upper_limits)
    # The straight edge out keeps the few millimetres the pose itself keeps from the near end.
    shrunk = END_GHOST_MARGIN_M - world.settings.margin
    with world.moving_padding([shrunk] + [0.0] * (len(ghosts) - 1)):
        assert world.edge_free(problem.start_q, stepped, ghosts, ghosts)
    # Seeded: the same directions give the same pose.
    np.testing.assert_array_equal(stepped, _dut(problem, world, ghosts))


def test_a_pose_already_clear_of_the_sweep_is_its_own_step_out(setting):
    problem, world, ghosts = setting
    far = [g + np.array([0.0, 0.0, 5.0]) for g in ghosts]
    np.testing.assert_array_equal(_dut(problem, world, far), problem.start_q)


def test_no_step_out_within_the_distances_tried_is_none(setting):
    problem, world, ghosts = setting
    assert _dut(problem, world, ghosts, radii=(1e-3,)) is None
