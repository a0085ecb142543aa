"""The predictive mode on the hardware path: `rmini run --hardware --mode predictive` against
`rmini driver` + `rmini emulate-arm` (three processes), the cylinder synthetic (simulated in
the diagram and sensed by its ObstacleSensor) or measured by `rmini obstacle-tracker` over
LCM (a fourth process)."""

import json
import time

import pytest
from harness import PYTHON, ManagedProcess, mode_is
from helpers import REPO as REPO_ROOT

SCENARIO = REPO_ROOT / "scenarios" / "hardware_predictive.yaml"
FAST_GUARD = ("--startup-guard", "0.2")
DURATION_S = 25  # the cylinder (0.06 Hz) appears at 3 s, after the first leg started


@pytest.fixture(scope="module")
def start_joints():
    from rmini_drake.scenario.loader import build_planning_problem, load_scenario
    q = build_planning_problem(load_scenario(SCENARIO), parallelism=False).start_q
    return ",".join(f"{v:.6f}" for v in q)


def _run(procs, lcm_url, out, *extra):
    return procs.add(ManagedProcess([PYTHON, "-m", "rmini_drake.cli", "run", str(SCENARIO), "--hardware",
                                     "--mode", "predictive", "--lcm-url", lcm_url, "--duration", str(DURATION_S),
                                     "--output", str(out), "--no-progress", "--no-replay", *extra], "diagram"))


def _summary(out):
    return json.loads((out / "summary.json").read_text())


def test_predictive_mode_runs_legs_on_the_emulated_arm_around_the_synthetic_cylinder(procs, lcm_url, start_joints,
                                                                                     tmp_path):
    arm = procs.emulator(f"--initial-pose={start_joints}")
    procs.driver(arm.path, lcm_url, *FAST_GUARD)
    out = tmp_path / "hw"
    began = time.monotonic()
    diagram = _run(procs, lcm_url, out)
    assert diagram.wait(timeout=240) == 0, diagram.stderr[-5:]
    summary = _summary(out)
    assert summary["mode"] == "predictive" and summary["station_fault"] is None
    assert summary["collided"] is False and summary["min_clearance_m"] > 0
    assert summary["legs_completed"] >= 1
    assert arm.wait_for_event(mode_is("tracking"), timeout=0.1, after=began) is not None  # the arm really moved
