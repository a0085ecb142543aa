"""`--set KEY=VALUE` overrides laid over a scenario file (rmini_drake/scenario/overlay.py)."""

import json

import pytest
from helpers import REPO, assert_one_line_error, run_rmini

from rmini_drake.errors import RminiUserError
from rmini_drake.scenario.loader import load_scenario
from rmini_drake.scenario.overlay import load_with_overrides, parse_assignment, parse_assignments, split_key
from rmini_drake.scenario.schema import Scenario

DYNAMIC = REPO / "scenarios" / "seed_dynamic_50.yaml"


def test_keys_split_into_fields_and_indices():
    assert split_key("moving_obstacles[0].harmonic.center[2]") == ["moving_obstacles", 0, "harmonic", "center", 2]


def test_values_are_read_as_yaml():
    assert parse_assignment("planner.name=RRTConnect") == ("planner.name", "RRTConnect")
    assert parse_assignment("a=0.06") == ("a", 0.06)
    assert parse_assignment("a=[1, 0, 0]") == ("a", [1, 0, 0])
    assert parse_assignment("a=false") == ("a", False)


def test_overrides_change_only_what_they_name():
    spec = load_with_overrides(DYNAMIC, Scenario, parse_assignments([
        "planner.name=RRTConnect", "moving_obstacles[0].harmonic.frequency_hz=0.06", "speed_scaling=0.1"]))
    assert spec.planner.name == "RRTConnect"
    assert spec.planner.time_limit_s == 10.0  # the file's value, kept
    assert spec.moving_obstacles[0].harmonic.frequency_hz == 0.06
    assert spec.moving_obstacles[0].harmonic.amplitude_m == 0.7  # the rest of the list element kept
    assert spec.moving_obstacles[0].appear_time_s == 5.0
    assert spec.speed_scaling == 0.1
    assert spec.planning.fixed_latency_s == 0.1  # untouched section


def test_an_element_of_a_list_field_can_be_set():
    spec = load_with_overrides(DYNAMIC, Scenario, {"initial.pose[4]": 0.44})
    assert spec.initial.pose == [0.0, 0.71, 0.0, 0.71, 0.44, 0.25, 0.42]


def test_two_overrides_in_one_list_element_both_apply():
    spec = load_with_overrides(DYNAMIC, Scenario, {"moving_obstacles[0].harmonic.frequency_hz": 0.06,
                                                   "moving_obstacles[0].harmonic.phase_rad": 1.0})
    harmonic = spec.moving_obstacles[0].harmonic
    assert (harmonic.frequency_hz, harmonic.phase_rad) == (0.06, 1.0)


def test_exponent_without_a_dot_is_a_number_for_a_number_field():
    assert load_with_overrides(DYNAMIC, Scenario, {"duration_s": "1e-3"}).duration_s == 0.001


def test_load_scenario_takes_overrides_before_deriving_anything():
    scenario = load_scenario(DYNAMIC, overrides={"moving_obstacles[0].harmonic.frequency_hz": 0.06})
    motion = scenario.moving_obstacles[0].motion  # derived from the overridden spec
    assert motion.omega == pytest.approx(2 * 3.141592653589793 * 0.06)


def test_load_scenario_without_overrides_still_works():
    assert load_scenario(DYNAMIC).spec.moving_obstacles[0].harmonic.frequency_hz == 0.6


@pytest.mark.parametrize("overrides, fragments", [
    ({"planner.nmae": "x"}, ["--set planner.nmae", "unknown key 'nmae'", "time_limit_s"]),
    ({"moving_obstacles[3].harmonic.frequency_hz": 1.0}, ["moving_obstacles[3]", "index 3 is out of range",
                                                         "has 1 entry"]),
    ({"duration_s": "abc"}, ["--set duration_s", "expected a number, got 'abc'"]),
    ({"planner.seed": 1.5}, ["--set planner.seed", "expected a whole number"]),
    ({"speed_scaling.x": 1}, ["speed_scaling", "single value"]),
    ({"moving_obstacles.x": 1}, ["moving_obstacles", "give an index"]),
])
def test_bad_override_names_file_key_and_problem(overrides, fragments):
    with pytest.raises(RminiUserError) as error:
        load_with_overrides(DYNAMIC, Scenario, overrides)
    message = str(error.value)
    assert message.startswith(str(DYNAMIC)) and "\n" not in message
    for fragment in fragments:
        assert fragment in message


def test_an_override_is_validated_like_the_file():
    with pytest.raises(RminiUserError, match=r"speed_scaling: must be in \(0, 1\]"):
        load_scenario(DYNAMIC, overrides={"speed_scaling": 2.0})


def test_rmini_run_applies_set_and_shortcuts(tmp_path):
    out = tmp_path / "out"
    result = run_rmini("run", DYNAMIC, "--duration", "2", "--seed", "4", "--no-progress", "--no-replay",
                       "--set", "planner.name=RRTConnect", "--set", "moving_obstacles[0].appear_time_s=0.5",
                       "--output", out)
    assert result.returncode == 0, result.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["planner"] == "RRTConnect" and summary["seed"] == 4 and summary["duration_requested_s"] == 2.0
    assert summary["min_clearance_m"] is not None  # the cylinder appeared at 0.5 s, inside the 2 s run
    assert not (out / "replay.html").exists()


@pytest.mark.parametrize("assignment, fragments", [
    ("planner.nmae=RRT", ["seed_dynamic_50.yaml", "--set planner.nmae", "unknown key"]),
    ("moving_obstacles[2].harmonic.frequency_hz=0.06", ["index 2 is out of range"]),
    ("moving_obstacles[0].harmonic.frequency_hz=fast", ["frequency_hz", "expected a number, got 'fast'"]),
    ("planner.name=RRTFast", ["planner.name", "unknown planner 'RRTFast'"]),
    ("noequals", ["expected KEY=VALUE"]),
])
def test_rmini_run_bad_set_is_a_one_line_error(tmp_path, assignment, fragments):
    result = run_rmini("run", DYNAMIC, "--duration", "1", "--set", assignment, "--output", tmp_path / "o",
                       "--no-progress")
    assert_one_line_error(result, *fragments)
    assert not (tmp_path / "o").exists()
