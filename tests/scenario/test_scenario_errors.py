"""Every kind of bad scenario input: one line naming file, key and problem; exit code 2."""

import pytest
from helpers import REPO, assert_one_line_error, run_rmini

BENCHMARK = (REPO / "scenarios" / "seed_benchmark.yaml").read_text()


def _write(tmp_path, text, name="bad.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.mark.parametrize("edit, fragments", [
    (lambda t: t.replace("time_limit_s: 10.0", "time_limt_s: 10.0"),
     ["bad.yaml", "planner.time_limt_s", "unknown key"]),
    (lambda t: t.replace("time_limit_s: 10.0", "time_limit_s: soon"),
     ["planner.time_limit_s", "expected a number"]),
    (lambda t: t.replace("time_limit_s: 10.0", "time_limit_s: -1"),
     ["planner.time_limit_s", "must be positive"]),
    (lambda t: t.replace("name: RRTConnect", "name: RRTFast"),
     ["planner.name", "unknown planner 'RRTFast'"]),
    (lambda t: t.replace("0.46, -0.29, 0.43]", "0.46, .nan, 0.43]"),
     ["goal.pose[5]", "must be finite"]),
    (lambda t: t.replace("size: [0.5, 0.05, 0.575]", "size: [0.5, -0.05, 0.575]"),
     ["static_obstacles[0]", "sizes must be positive"]),
    (lambda t: t.replace("shape: box", "shape: torus"),
     ["static_obstacles[0]", "unknown shape 'torus'"]),
    (lambda t: t.replace("  pose: [0.0, 0.71, 0.0, 0.71, 0.46, -0.29, 0.43]", "  pose: [0, 0, 0, 1, 1.5, 0, 0.4]"),
     ["goal.pose", "unreachable"]),
    (lambda t: t.replace("initial:\n  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]",
                         "initial:\n  joints: [0.0, 1.5708, 3.1416, 0.0, 3.1416, 0.0]"),
     ["initial.joints", "in collision", "benchmark_box"]),
    (lambda t: t.replace("initial:\n  pose: [0.0, 0.71, 0.0, 0.71, 0.43, 0.25, 0.42]",
                         "initial:\n  joints: [0.0, 9.0, 3.1416, 0.0, 3.1416, 0.0]"),
     ["initial.joints[1]", "outside joint2's limits"]),
    (lambda t: t + "robot_model: models/missing.urdf\n", ["robot_model", "model file not found"]),
    (lambda t: t.replace("planner:\n", "planner: [1, 2]\nplanner_unused:\n"), ["planner", "expected a mapping"]),
    (lambda t: t + "  : [\n", ["not valid YAML"]),
])
def test_bad_scenario_is_a_one_line_error(tmp_path, edit, fragments):
    path = _write(tmp_path, edit(BENCHMARK))
    result = run_rmini("bench", path, "--queries", "1", "--planners", "RRTConnect", "--no-progress",
                       "--output", tmp_path / "out")
    assert_one_line_error(result, *fragments)
    assert not (tmp_path / "out" / "summary.md").exists()


def test_missing_scenario_file(tmp_path):
    assert_one_line_error(run_rmini("bench", tmp_path / "nope.yaml"), "nope.yaml", "file not found")


@pytest.mark.parametrize("args, fragment", [
    (["--planners", "RRT,Nope"], "unknown planner 'Nope'"),
    (["--time-limit", "0"], "--time-limit must be a positive"),
    (["--queries", "0"], "--queries must be positive"),
])
def test_bad_bench_arguments(tmp_path, args, fragment):
    assert_one_line_error(run_rmini("bench", REPO / "scenarios" / "seed_benchmark.yaml", *args), fragment)
