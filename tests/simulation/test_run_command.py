"""`rmini run` end to end, as a user runs it (a real process, real files)."""

import csv
import json

import pytest
from helpers import REPO, run_rmini

DYNAMIC = REPO / "scenarios" / "seed_dynamic_50.yaml"


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("run") / "dynamic"
    result = run_rmini("run", DYNAMIC, "--duration", "8", "--seed", "3", "--output", out, "--no-progress")
    assert result.returncode == 0, result.stderr
    return out, result


def test_run_writes_summary_timeseries_plot_and_replay(short_run):
    out, result = short_run
    summary = json.loads((out / "summary.json").read_text())
    for key in ("scenario", "seed", "mode", "speed_scaling", "duration_run_s", "collided", "time_to_first_collision_s",
                "min_clearance_m", "legs_completed", "legs_failed", "planning_time_median_s",
                "planning_time_p95_s", "wall_time_s"):
        assert key in summary
    assert summary["scenario"] == "seed_dynamic_50" and summary["seed"] == 3 and summary["mode"] == "paper"
    rows = list(csv.DictReader((out / "timeseries.csv").open()))
    assert {"time_s", "q_cmd_1", "q_meas_6", "cylinder_x", "cylinder_present", "clearance_cylinder_m"} <= set(rows[0])
    assert float(rows[-1]["time_s"]) <= summary["duration_run_s"] + 1e-6
    assert (out / "joints.png").read_bytes()[:4] == b"\x89PNG"
    html = (out / "replay.html").read_text()
    assert "<html" in html.lower() and "meshcat" in html.lower() and 'src="http' not in html
    assert "results:" in result.stdout and "replay.html" in result.stdout


def test_paper_mode_collides_with_the_moving_cylinder(short_run):
    out, _ = short_run
    summary = json.loads((out / "summary.json").read_text())
    # The cylinder enters at 5 s; a leg planned on an outdated snapshot runs into it.
    assert summary["collided"] and summary["first_collision_with"] == "cylinder"
    assert 5.0 < summary["time_to_first_collision_s"] < 8.0
    assert summary["duration_run_s"] == summary["time_to_first_collision_s"]  # stopped at first contact
    assert summary["min_clearance_m"] < 0
    # A harmonic's only unforeseeable change is its appearance (5 s): the warning counts from there.
    assert summary["collision_warning_s"] == pytest.approx(summary["time_to_first_collision_s"] - 5.0)


def test_each_plan_takes_effect_after_its_latency_and_legs_chain(short_run):
    out, _ = short_run
    legs = json.loads((out / "legs.json").read_text())
    assert len(legs) >= 2 and all(leg["solved"] for leg in legs)
    for leg in legs:
        assert leg["effective_at_s"] == pytest.approx(leg["requested_at_s"] + 0.1)  # fixed latency
    for earlier, later in zip(legs, legs[1:]):
        assert later["requested_at_s"] == pytest.approx(earlier["effective_at_s"] + earlier["duration_s"], abs=0.011)
    rows = list(csv.DictReader((out / "timeseries.csv").open()))
    second = legs[1]
    held = [r for r in rows if second["requested_at_s"] + 0.001 < float(r["time_s"]) < second["effective_at_s"] - 0.001]
    assert held and len({r["q_cmd_1"] for r in held}) == 1  # the command holds during the latency


def test_same_seed_gives_the_same_run(short_run, tmp_path):
    out, _ = short_run
    again = tmp_path / "again"
    result = run_rmini("run", DYNAMIC, "--duration", "8", "--seed", "3", "--output", again, "--no-progress",
                       "--no-replay")
    assert result.returncode == 0, result.stderr
    assert (again / "timeseries.csv").read_text() == (out / "timeseries.csv").read_text()
    first, second = (json.loads((d / "summary.json").read_text()) for d in (out, again))
    for key in ("collided", "time_to_first_collision_s", "min_clearance_m", "legs_completed"):
        assert first[key] == second[key]


def test_existing_output_folder_is_replaced_whole(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "stale.txt").write_text("from an older run")
    result = run_rmini("run", DYNAMIC, "--duration", "1", "--output", out, "--no-progress", "--no-replay")
    assert result.returncode == 0, result.stderr
    assert not (out / "stale.txt").exists() and (out / "summary.json").exists()
    # Strict JSON: no obstacle was present in the first second, so no clearance was measured.
    def reject(constant):
        raise ValueError(constant)
    summary = json.loads((out / "summary.json").read_text(), parse_constant=reject)
    assert summary["min_clearance_m"] is None
    assert [p.name for p in tmp_path.iterdir()] == ["out"]  # no partial or retired folders left


def test_failed_leg_holds_and_retries(tmp_path):
    # A sphere parked on the goal pose for the first 3 s: the first leg cannot be planned.
    scenario = tmp_path / "blocked.yaml"
    scenario.write_text(DYNAMIC.read_text().split("moving_obstacles:")[0] + """moving_obstacles:
  - name: blocker
    shape: sphere
    size: [0.06]
    appear_time_s: 0.0
    waypoints:
      points: [[0.46, -0.29, 0.43], [0.46, -0.29, 0.43], [0.46, -0.29, 1.6], [0.46, -0.29, 1.6]]
      times_s: [0.0, 3.0, 3.01, 100.0]
      loop: false
planner:
  name: RRTConnect
planning:
  latency: fixed
  fixed_latency_s: 0.05
  retry_delay_s: 0.5
duration_s: 6.0
""")
    result = run_rmini("run", scenario, "--output", tmp_path / "out", "--no-progress", "--no-replay")
    assert result.returncode == 0, result.stderr
    legs = json.loads((tmp_path / "out" / "legs.json").read_text())
    failed = [leg for leg in legs if not leg["solved"]]
    assert failed and all(leg["requested_at_s"] <= 3.0 for leg in failed)
    assert failed[0]["reason"] == "goal in collision"
    assert legs[len(failed)]["solved"] and legs[len(failed)]["requested_at_s"] >= 3.0
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["legs_failed"] == len(failed) and not summary["collided"]


def test_rendered_diagram_is_up_to_date():
    from rmini_drake.simulation.diagram_render import committed_drake_version, drake_version
    if committed_drake_version() != drake_version():
        pytest.skip(f"diagrams/ was rendered with drake {committed_drake_version()}; this environment has "
                    f"{drake_version()}, whose own systems have other ports (checked on the default environment)")
    result = run_rmini("diagram", "--check")
    assert result.returncode == 0, result.stdout
