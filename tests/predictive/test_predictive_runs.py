"""The predictive mode in the whole diagram: its wiring, a 60-second run, and its bad input."""

import json

import pytest
from helpers import REPO, assert_one_line_error, run_rmini

from rmini_drake.planning import motion_planner
from rmini_drake.predictive.estimator import ObstacleEstimator
from rmini_drake.predictive.planner import PredictiveCyclePlanner
from rmini_drake.predictive.sensor import ObstacleSensor
from rmini_drake.scenario.loader import load_scenario
from rmini_drake.simulation.runner import build
from rmini_drake.systems.moving_obstacle import MovingObstacle

SEED = REPO / "scenarios" / "seed_dynamic_50.yaml"


def test_the_predictive_planner_learns_of_obstacles_only_through_the_sensor():
    scenario = load_scenario(SEED, overrides={"planning.mode": "predictive", "output.replay": False})
    # OMPL takes one seed per process (motion_planner.seed_ompl): reuse whatever seeded it already.
    built = build(scenario, seed=motion_planner._seeded_with or 0, meshcat=None, hardware=False, realtime_rate=0.0)
    connections = built.sim.diagram.connection_map()
    sources = {}
    for (system, _), (source, _) in connections.items():
        sources.setdefault(system, []).append(source)
    planner = next(s for s in sources if isinstance(s, PredictiveCyclePlanner))
    estimator = next(s for s in sources if isinstance(s, ObstacleEstimator))
    assert [type(s) for s in sources[estimator]] == [ObstacleSensor]
    assert not any(isinstance(s, MovingObstacle) for s in sources[planner])
    assert estimator in sources[planner]
    sensor = sources[estimator][0]
    assert all(isinstance(s, MovingObstacle) for s in sources[sensor])


def test_a_minute_of_the_literal_cylinder_with_noisy_late_measurements_has_no_contact(tmp_path):
    # The paper's 0.6 Hz cylinder (it appears mid-leg at 5 s), 5 mm noise, 30 ms late.
    result = run_rmini("run", SEED, "--mode", "predictive", "--duration", "60", "--no-replay", "--no-progress",
                       "--set", "perception.noise_std_m=0.005", "--set", "perception.latency_s=0.03",
                       "--output", tmp_path / "run", timeout=900)
    assert result.returncode == 0, result.stderr[-2000:]
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["mode"] == "predictive"
    assert summary["collided"] is False
    assert summary["min_clearance_m"] > 0
    assert summary["legs_completed"] >= 2
    # events.json says what the planner decided when and why: one entry per counted reaction.
    events = json.loads((tmp_path / "run" / "events.json").read_text())
    kinds = [e["kind"] for e in events]
    assert kinds.count("retreat") + kinds.count("unsafe_retreat") == summary["retreats"]
    assert kinds.count("replan") == summary["replans"]
    assert all(e["detail"] and e["time_s"] <= 60.0 for e in events)


@pytest.mark.parametrize("setting, fragments", [
    ("perception.rate_hz=-30", ["perception.rate_hz", "must be a positive rate"]),
    ("perception.noise_std_m=-0.01", ["perception.noise_std_m", "must be >= 0"]),
    ("perception.latency_s=-0.1", ["perception.latency_s", "must be >= 0"]),
    ("perception.dropout=1.0", ["perception.dropout", "must be in [0, 1)"]),
    ("perception.dropout=-0.2", ["perception.dropout", "must be in [0, 1)"]),
    ("perception.source=radar", ["perception.source", "unknown source 'radar'", "synthetic, lcm"]),
    ("perception.channel=''", ["perception.channel", "non-empty LCM channel name"]),
    ("perception.timeout_s=0", ["perception.timeout_s", "must be a positive time"]),
    ("perception.timeout_s=-1", ["perception.timeout_s", "must be a positive time"]),
    ("predictive.reaction_speed_scaling=0", ["predictive.reaction_speed_scaling", "must be in (0, 1]"]),
    ("planning.mode=clairvoyant", ["planning.mode", "unknown mode 'clairvoyant'"]),
    ("predictive.recheck_rate_hz=10", ["predictive.recheck_rate_hz", "at least 50 Hz"]),
    ("predictive.accept_taper_m=-0.01", ["predictive.accept_taper_m", "must be >= 0"]),
    ("predictive.planner=Teleport", ["predictive.planner", "unknown planner 'Teleport'"]),
])
def test_bad_predictive_input_is_one_line_naming_the_key(tmp_path, setting, fragments):
    result = run_rmini("run", SEED, "--set", setting, "--duration", "1", "--output", tmp_path / "run")
    assert_one_line_error(result, *fragments)
    assert not (tmp_path / "run").exists()


def test_an_lcm_source_in_simulation_is_one_line_asking_for_hardware(tmp_path):
    result = run_rmini("run", SEED, "--mode", "predictive", "--set", "perception.source=lcm", "--duration", "1",
                       "--output", tmp_path / "run")
    assert_one_line_error(result, "perception.source: lcm needs --hardware")


def test_an_unknown_mode_flag_is_one_line_naming_the_key(tmp_path):
    result = run_rmini("run", SEED, "--mode", "psychic", "--duration", "1", "--output", tmp_path / "run")
    assert_one_line_error(result, "planning.mode", "psychic")
