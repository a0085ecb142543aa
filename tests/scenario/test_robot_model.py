"""A scenario's robot_model is the one model of the run: a copy of r_mini under another name,
with other limits, reaches the loader's checks, the IK, the planning world and the leg timing."""

import numpy as np
import pytest

from rmini_drake.errors import RminiUserError
from rmini_drake.modes.paper import make_leg_planner
from rmini_drake.paths import ROBOT_DESCRIPTION_YAML, ROBOT_URDF
from rmini_drake.scenario.loader import build_planning_problem, load_scenario

SLOW = "velocity: 0.6, acceleration: 1.5"  # half of r_mini's joint1-3 limits


@pytest.fixture
def other_model(tmp_path):
    text = ROBOT_DESCRIPTION_YAML.read_text()
    text = text.replace("velocity: 1.2, acceleration: 3.0", SLOW)
    # joint 6 narrowed to +-2.0 rad: a joint target outside it is refused by the loader
    text = text.replace("joint6: {lower: -3.14159265, upper: 3.14159265", "joint6: {lower: -2.0, upper: 2.0")
    (tmp_path / "other_arm.yaml").write_text(text)
    (tmp_path / "other_arm.urdf").write_text(ROBOT_URDF.read_text())
    return tmp_path


def _scenario(folder, goal="pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]"):
    path = folder / "other.yaml"
    path.write_text("robot_model: other_arm.urdf\n"
                    "initial:\n  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]\n"
                    f"goal:\n  {goal}\n"
                    "speed_scaling: 0.5\n")
    return load_scenario(path)


def test_the_scenario_loads_the_description_beside_its_urdf(other_model):
    scenario = _scenario(other_model)
    assert scenario.robot_model == other_model / "other_arm.urdf"
    assert np.allclose(scenario.description.velocity_limits[:3], 0.6)


def test_the_loader_checks_targets_against_the_scenarios_limits(other_model):
    with pytest.raises(RminiUserError, match=r"goal.joints\[5\].*outside joint6's limits \[-2.0000, 2.0000\]"):
        _scenario(other_model, goal="joints: [0.0, 1.5, 3.0, 0.0, 3.1, 2.5]")


def test_the_ik_uses_the_scenarios_model(other_model):
    problem = build_planning_problem(_scenario(other_model), parallelism=False)
    assert np.allclose(problem.ik.kinematics.description.velocity_limits[:3], 0.6)


def test_the_leg_timing_uses_the_scenarios_limits(other_model):
    scenario = _scenario(other_model)
    leg_planner = make_leg_planner(scenario, build_planning_problem(scenario, parallelism=False))
    assert np.allclose(leg_planner.velocity_limit[:3], 0.6 * 0.5)
    assert np.allclose(leg_planner.acceleration_limit[:3], 1.5 * 0.5)


def test_a_model_without_a_description_beside_it_is_a_located_error(tmp_path):
    (tmp_path / "bare.urdf").write_text(ROBOT_URDF.read_text())
    path = tmp_path / "bare_scenario.yaml"
    path.write_text("robot_model: bare.urdf\ninitial:\n  joints: [0, 1.5, 3.0, 0, 3.1, 0]\n"
                    "goal:\n  joints: [0.5, 1.5, 3.0, 0, 3.1, 0]\n")
    with pytest.raises(RminiUserError, match="robot_model: .*bare.urdf has no robot description bare.yaml"):
        load_scenario(path)
