"""The sweep report reads every summary field generically (new fields become columns)."""

import csv
import json

from rmini_drake.sweep.report import legs_per_minute, write_report
from rmini_drake.sweep.trials import make_trial


def _summary(**extra):
    summary = {"scenario": "s", "seed": 1, "mode": "paper", "collided": True, "time_to_first_collision_s": 12.0,
               "duration_run_s": 12.0, "duration_requested_s": 300.0, "min_clearance_m": -0.01,
               "legs_completed": 6, "collision_cause": "leg planned on an outdated snapshot",
               "wall_time_breakdown_s": {"setup": 1.0}}
    summary.update(extra)
    return summary


def test_legs_per_minute_is_taken_when_present_else_computed():
    assert legs_per_minute(_summary(legs_per_minute=7.5)) == 7.5
    assert legs_per_minute(_summary()) == 30.0  # 6 legs in 12 s


def test_every_summary_field_becomes_a_column_and_times_count_from_entry(tmp_path):
    trials = [make_trial(scenario_name="s.yaml", scenario_text="", overrides={"speed_scaling": 0.5}, seed=seed,
                         group={"speed_scaling": 0.5}, entry_s=5.0) for seed in (1, 2, 3)]
    for trial, summary in zip(trials, (_summary(replans=3, mode_compute_share=0.2),
                                       _summary(collided=False, time_to_first_collision_s=None,
                                                duration_run_s=300.0))):
        folder = tmp_path / "trials" / trial.id
        folder.mkdir(parents=True)
        (folder / "summary.json").write_text(json.dumps(summary))
        (folder / "trial.json").write_text(json.dumps({"worker": "w:1"}))
    (tmp_path / "trials" / trials[2].id).mkdir()
    (tmp_path / "trials" / trials[2].id / "failed.json").write_text(json.dumps({"error": "exit 1: boom"}))
    write_report("t", trials, tmp_path)
    rows = list(csv.DictReader((tmp_path / "results.csv").open()))
    assert [r["status"] for r in rows] == ["done", "done", "failed"]
    assert rows[0]["replans"] == "3" and rows[0]["mode_compute_share"] == "0.2"  # fields the runner may add
    assert rows[0]["wall_time_breakdown_s.setup"] == "1.0"
    assert float(rows[0]["time_from_entry_s"]) == 7.0 and rows[1]["time_from_entry_s"] == ""
    assert float(rows[1]["legs_per_minute"]) == 1.2
    assert rows[2]["error"] == "exit 1: boom"
    report = (tmp_path / "report.md").read_text()
    assert "paper's Table 5" in report and "KS" in report and "boom" in report
    assert "| speed_scaling=0.5 | 2 | 1 | 1/2" in report
    for name in ("cdf_time_to_first_collision.png", "legs_per_minute.png", "min_clearance.png"):
        assert (tmp_path / name).read_bytes()[:4] == b"\x89PNG"


def test_bench_sweep_reports_both_worker_counts(tmp_path):
    from helpers import run_rmini

    out = tmp_path / "bench"
    result = run_rmini("bench-sweep", "--trials", "2", "--duration", "1", "--repeats", "1", "--output", out,
                       timeout=300)
    assert result.returncode == 0, result.stderr
    report = json.loads((out / "bench_sweep.json").read_text())
    assert [c["workers"] for c in report["cases"]] == [1, 2]
    median = report["median"]["wall_s"]
    assert median["speed_up"] == median["one_worker"] / median["two_workers"]
    assert all(c["trials_s"] <= c["wall_s"] for c in report["cases"])
    assert "Speed-up of 2 workers over 1" in (out / "bench_sweep.md").read_text() and "Load average" in result.stdout
