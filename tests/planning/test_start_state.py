"""Start-state fixing: out of the clearance margin when the start touches nothing; refuse contact."""

import numpy as np
import pytest
from helpers import REPO

from rmini_drake.errors import RminiUserError
from rmini_drake.planning.start_state import escape_path
from rmini_drake.scenario.loader import build_planning_problem, load_scenario

INSIDE_MARGIN = np.array([0.37, 1.8, 3.0, 0.95, 3.52, -0.92])  # 19 mm from the wall; the margin is 25 mm


@pytest.fixture(scope="module")
def problem():
    return build_planning_problem(load_scenario(REPO / "scenarios" / "hardware_benchmark.yaml"), parallelism=False)


def test_this_start_is_inside_the_margin_without_contact(problem):
    assert 0.0 < problem.world.clearance(INSIDE_MARGIN) < problem.world.settings.margin


def test_a_start_that_keeps_the_margin_needs_no_way_out(problem):
    assert escape_path(problem.world, problem.initial_q, problem.initial_q) is None


def test_the_way_out_starts_at_the_measured_pose(problem):
    path = escape_path(problem.world, INSIDE_MARGIN, problem.initial_q)
    assert np.allclose(path[0], INSIDE_MARGIN)


def test_the_way_out_ends_where_the_margin_is_kept(problem):
    path = escape_path(problem.world, INSIDE_MARGIN, problem.initial_q)
    assert problem.world.config_free(path[-1])


def test_the_way_out_touches_nothing(problem):
    path = escape_path(problem.world, INSIDE_MARGIN, problem.initial_q)
    samples = [path[0] + s * (path[1] - path[0]) for s in np.linspace(0, 1, 50)]
    assert min(problem.world.clearance(q) for q in samples) > 0.0


def test_a_start_in_contact_is_refused_naming_the_contact(problem, description):
    home = description.configurations["home"]  # inside the benchmark box
    with pytest.raises(RminiUserError, match="is in contact in the scenario .*benchmark_box"):
        escape_path(problem.world, home, problem.initial_q)
