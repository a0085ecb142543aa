import csv

from helpers import REPO, run_rmini


def test_experiment_writes_table5_in_the_papers_layout(tmp_path):
    experiment = tmp_path / "tiny.yaml"
    experiment.write_text(f"""name: tiny
rows:
  - label: simulation 0.5v
    scenario: {REPO / 'scenarios' / 'seed_dynamic_50.yaml'}
  - label: simulation 0.1v
    scenario: {REPO / 'scenarios' / 'seed_dynamic_10.yaml'}
iterations: 2
duration_s: 7.0
workers: 2
""")
    out = tmp_path / "out"
    result = run_rmini("experiment", experiment, "--output", out)
    assert result.returncode == 0, result.stderr
    rows = list(csv.reader((out / "table5.csv").open()))
    assert rows[0] == ["condition", "iteration_1", "iteration_2"]
    assert [r[0] for r in rows[1:]] == ["simulation 0.5v", "simulation 0.1v"]
    for row in rows[1:]:
        for cell in row[1:]:
            assert cell == "NC" or 0 < float(cell) <= 7.0
    table = (out / "table5.md").read_text()
    assert "The paper's Table 5" in table and "18 of 20" in table and "runs that collided" in table
    assert "Why each collision happened" in table
    assert len(list((out / "trials").iterdir())) == 4  # one folder per run, on the sweep engine
    assert all((trial / "summary.json").is_file() for trial in (out / "trials").iterdir())


def test_experiment_rerun_resumes_without_running_anything(tmp_path):
    experiment = tmp_path / "tiny.yaml"
    experiment.write_text(f"""name: tiny
rows:
  - label: simulation 0.5v
    scenario: {REPO / 'scenarios' / 'seed_dynamic_50.yaml'}
iterations: 2
duration_s: 2.0
workers: 2
""")
    out = tmp_path / "out"
    assert run_rmini("experiment", experiment, "--output", out).returncode == 0
    before = {str(p): p.stat().st_mtime_ns for p in out.glob("trials/*/summary.json")}
    again = run_rmini("experiment", experiment, "--output", out)
    assert again.returncode == 0, again.stderr
    assert "2 of 2 trials already finished" in again.stdout
    assert {str(p): p.stat().st_mtime_ns for p in out.glob("trials/*/summary.json")} == before


def test_experiment_with_a_bad_scenario_fails_before_running(tmp_path):
    experiment = tmp_path / "bad.yaml"
    experiment.write_text("name: bad\nrows:\n  - label: x\n    scenario: missing.yaml\n")
    result = run_rmini("experiment", experiment, "--output", tmp_path / "out")
    assert result.returncode == 2 and "missing.yaml" in result.stderr and "file not found" in result.stderr


def test_comparison_table_gives_each_rows_least_warning_at_contact():
    from rmini_drake.scenario.schema import ExperimentRow, ExperimentSpec
    from rmini_drake.simulation.experiment import format_comparison

    def run(collided, warning=None):
        return {"collided": collided, "time_to_first_collision_s": 7.0 if collided else None,
                "legs_per_minute": 10.0, "legs_completed": 5, "duration_run_s": 30.0, "min_clearance_m": 0.01,
                "collision_warning_s": warning}
    report = {"name": "x", "iterations": 3, "first_seed": 1, "wall_time_s": 1.0, "rows": [
        {"label": "hit", "runs": [run(True, 0.84), run(False), run(True, 0.05)]},
        {"label": "clear", "runs": [run(False), run(False), run(False)]}]}
    spec = ExperimentSpec(name="x", rows=[ExperimentRow(label="hit", baseline="clear"), ExperimentRow(label="clear")])
    lines = format_comparison(report, spec).splitlines()
    assert "least warning at contact (s)" in lines[2]
    hit = next(line for line in lines if line.startswith("| hit |"))
    clear = next(line for line in lines if line.startswith("| clear |"))
    assert hit.split("|")[5].strip() == "0.05" and clear.split("|")[5].strip() == "-"
