"""Sweep files -> trials: the grid's product x seeds, stable ids, one-line errors."""

import pytest
from helpers import assert_one_line_error, run_rmini

from rmini_drake.errors import RminiUserError
from rmini_drake.sweep.spec import expand, load_sweep

from .sweep_helpers import SCENARIO, write_sweep


def test_trials_are_the_grids_product_times_the_seeds(tmp_path):
    path = write_sweep(tmp_path, seeds=(1, 2, 3), appear=(0.5, 1.0),
                       extra="  speed_scaling: [0.5, 0.1]\n")
    trials = expand(load_sweep(path), str(path))
    assert len(trials) == 2 * 2 * 3 and len({t.id for t in trials}) == 12
    first = trials[0]
    assert first.overrides == {"duration_s": 2.0, "moving_obstacles[0].appear_time_s": 0.5, "speed_scaling": 0.5,
                               "planner.seed": 1}
    assert first.group == {"moving_obstacles[0].appear_time_s": 0.5, "speed_scaling": 0.5}
    assert first.entry_s == 0.5


def test_ids_depend_on_overrides_and_seed_only(tmp_path):
    a = expand(load_sweep(write_sweep(tmp_path, seeds=(1, 2))), "a")
    (tmp_path / "b").mkdir()
    b = expand(load_sweep(write_sweep(tmp_path / "b", seeds=(2, 1), name="other")), "b")
    assert {t.id for t in a} == {t.id for t in b}  # another sweep name and seed order: same trials
    c = expand(load_sweep(write_sweep(tmp_path, seeds=(1, 2), duration=3.0)), "c")
    assert not {t.id for t in a} & {t.id for t in c}


def test_seeds_as_first_and_count(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(f"scenario: {SCENARIO}\nseeds: {{first: 5, count: 3}}\n")
    assert load_sweep(path).seeds == (5, 6, 7)


def test_random_obstacle_phase_is_drawn_from_the_seed(tmp_path):
    path = write_sweep(tmp_path, seeds=(1, 2), extra="random_obstacle_phase: true\n")
    phases = [t.overrides["moving_obstacles[0].harmonic.phase_rad"] for t in expand(load_sweep(path), "x")]
    assert phases[0] != phases[1] and all(0 <= p < 3.1416 for p in phases)
    assert phases == [t.overrides["moving_obstacles[0].harmonic.phase_rad"] for t in expand(load_sweep(path), "x")]


@pytest.mark.parametrize("text, fragments", [
    ("scenario: {s}\nseeds: [1]\ngird: {{}}\n", ["gird", "unknown key"]),
    ("scenario: {s}\nseeds: {{first: 1}}\n", ["seeds.count", "positive whole number"]),
    ("scenario: {s}\nseeds: [1, 1]\n", ["seeds", "repeat"]),
    ("scenario: nope.yaml\nseeds: [1]\n", ["scenario", "not found"]),
    ("scenario: {s}\nseeds: [1]\ngrid:\n  planner.nmae: [RRT]\n", ["planner.nmae", "unknown key"]),
    ("scenario: {s}\nseeds: [1]\ngrid:\n  speed_scaling: [0.5, 3.0]\n", ["speed_scaling=3.0", "must be in (0, 1]"]),
    ("scenario: {s}\nseeds: [1]\ngrid:\n  moving_obstacles[4].appear_time_s: [1]\n", ["index 4 is out of range"]),
    ("scenario: {s}\nseeds: [1]\ngrid:\n  speed_scaling: 0.5\n", ["grid.speed_scaling", "non-empty list"]),
])
def test_bad_sweep_file_is_a_one_line_error_before_anything_runs(tmp_path, text, fragments):
    path = tmp_path / "bad.yaml"
    path.write_text(text.format(s=SCENARIO))
    with pytest.raises(RminiUserError):
        expand(load_sweep(path), str(path))
    result = run_rmini("sweep", path, "--output", tmp_path / "out", "--no-progress")
    assert_one_line_error(result, "bad.yaml", *fragments)
    assert not (tmp_path / "out").exists()


def test_bad_workers_is_a_one_line_error(tmp_path):
    result = run_rmini("sweep", write_sweep(tmp_path), "--workers", "0", "--output", tmp_path / "out")
    assert_one_line_error(result, "--workers must be positive")


def test_unreachable_scheduler_is_a_one_line_error(tmp_path):
    result = run_rmini("sweep", write_sweep(tmp_path), "--scheduler", "tcp://127.0.0.1:9", "--output",
                       tmp_path / "out", "--no-progress", timeout=120)
    assert_one_line_error(result, "--scheduler tcp://127.0.0.1:9", "cannot reach a Dask scheduler")
