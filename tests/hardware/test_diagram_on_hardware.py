"""The diagram, the driver and the emulated arm as three processes (LCM on UDP multicast
loopback, a pseudo-terminal): `rmini run --hardware` against the same diagram as in
simulation, with the hardware station swapped in."""

import csv
import json
import signal
import time

import numpy as np
import pytest
from harness import PYTHON, ManagedProcess, mode_is
from helpers import REPO as REPO_ROOT

from rmini_drake.hardware import lcm_bridge
from rmini_drake.lcm_conventions import STATUS_CHANNEL
from rmini_drake.simulation.realtime_pacing import CHUNK_S, MAX_LAG_S

SCENARIO = REPO_ROOT / "scenarios" / "hardware_benchmark.yaml"
FAST_GUARD = ("--startup-guard", "0.2")
SLACK = 0.1  # [s] scheduler noise allowance on reaction times
STATUS_TIMEOUT = 0.1


@pytest.fixture(scope="module")
def start_joints():
    from rmini_drake.scenario.loader import build_planning_problem, load_scenario
    q = build_planning_problem(load_scenario(SCENARIO), parallelism=False).start_q
    return ",".join(f"{v:.6f}" for v in q)


def _diagram(procs, lcm_url, out, duration):
    return procs.add(ManagedProcess([PYTHON, "-m", "rmini_drake.cli", "run", str(SCENARIO), "--hardware",
                                     "--lcm-url", lcm_url, "--duration", str(duration), "--output", str(out),
                                     "--no-progress", "--no-replay"], "diagram"))


def _current_mode(arm):
    modes = [e["mode"] for e in arm.events() if e.get("event") == "mode"]
    return modes[-1] if modes else None


def _rows(out):
    rows = list(csv.DictReader((out / "timeseries.csv").open()))
    t = np.array([float(r["time_s"]) for r in rows])
    cmd = np.array([[float(r[f"q_cmd_{i}"]) for i in range(1, 7)] for r in rows])
    meas = np.array([[float(r[f"q_meas_{i}"]) for i in range(1, 7)] for r in rows])
    return t, cmd, meas


def test_the_diagram_runs_a_cycle_of_the_benchmark_on_the_emulated_arm(procs, lcm_url, start_joints, tmp_path):
    arm = procs.emulator(f"--initial-pose={start_joints}")
    procs.driver(arm.path, lcm_url, *FAST_GUARD)
    out = tmp_path / "hw"
    began = time.monotonic()  # the emulator's event clock: tracking must start after the diagram did
    diagram = _diagram(procs, lcm_url, out, 12)
    assert diagram.wait(timeout=90) == 0, diagram.stderr[-5:]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["station_fault"] is None and not summary["collided"]
    assert summary["legs_completed"] >= 1 and summary["legs_failed"] == 0
    assert arm.wait_for_event(mode_is("tracking"), timeout=0.1, after=began) is not None
    t, cmd, meas = _rows(out)
    assert np.abs(cmd[-1] - cmd[0]).max() > 0.5  # it really moved...
    assert np.abs(meas - cmd).max() < 0.25  # ...and the arm followed (first-order lag, LCM + serial latency)
    assert np.allclose(meas[0], [float(v) for v in start_joints.split(",")], atol=1e-3)  # started from status


def test_killing_the_driver_faults_the_diagram_within_its_threshold(procs, lcm_url, start_joints, tmp_path):
    arm = procs.emulator(f"--initial-pose={start_joints}")
    driver = procs.driver(arm.path, lcm_url, *FAST_GUARD)
    out = tmp_path / "hw"
    began = time.monotonic()
    diagram = _diagram(procs, lcm_url, out, 30)
    assert arm.wait_for_event(mode_is("tracking"), timeout=30, after=began) is not None
    # Killed mid-leg, so the last status is where the measured joints last changed: the first
    # leg is planned on the simulation thread (0.8 s here), and 1 s after tracking began CI
    # once killed it before the arm had moved at all.
    time.sleep(3.0)
    driver.kill()
    assert diagram.wait(timeout=30) == 3  # a hardware fault ends the run with its own exit code
    assert any("hardware fault" in line and "stale" in line for line in diagram.stderr), diagram.stderr[-3:]
    summary = json.loads((out / "summary.json").read_text())
    assert "stale" in summary["station_fault"]
    t, _, meas = _rows(out)
    changed = np.flatnonzero(np.any(np.abs(np.diff(meas, axis=0)) > 1e-9, axis=1))
    assert len(changed), f"the arm had not moved when the driver was killed (run ended at {t[-1]:.2f} s): " \
        "the last status cannot be timed"
    last_status = t[changed[-1] + 1]
    reaction = summary["duration_run_s"] - last_status
    # The stale status is noticed at the diagram's first tick after the timeout: a leg being
    # planned on the simulation thread then (its wall time is in legs.json; 0.5 s on this slow
    # machine) delays it by up to that plan's wall time.
    legs = json.loads((out / "legs.json").read_text()) if (out / "legs.json").exists() else []
    longest_plan = max([leg.get("planning_wall_s") or 0.0 for leg in legs], default=0.0)
    assert reaction <= STATUS_TIMEOUT + 0.02 + SLACK + longest_plan, \
        f"faulted {reaction * 1e3:.0f} ms after the last status (longest plan {longest_plan * 1e3:.0f} ms)"


def test_killing_the_diagram_makes_the_arm_hold_within_the_command_expiry(procs, lcm_url, start_joints, tmp_path):
    arm = procs.emulator(f"--initial-pose={start_joints}")
    procs.driver(arm.path, lcm_url, *FAST_GUARD)
    began = time.monotonic()
    diagram = _diagram(procs, lcm_url, tmp_path / "hw", 30)
    assert arm.wait_for_event(mode_is("tracking"), timeout=30, after=began) is not None
    time.sleep(1.0)
    # Kill while the diagram is streaming: during a long plan it sends nothing and the arm
    # is already holding, so there would be no hold *after* the kill to time.
    deadline = time.monotonic() + 20
    while _current_mode(arm) != "tracking" and time.monotonic() < deadline:
        time.sleep(0.02)
    assert _current_mode(arm) == "tracking"
    killed = diagram.kill()
    hold = arm.wait_for_event(mode_is("holding"), timeout=2.0, after=killed)
    assert hold is not None
    reaction = hold["t"] - killed
    assert reaction <= 0.1 + 0.02 + SLACK, f"held {reaction * 1e3:.0f} ms after the diagram died"


def test_hardware_without_a_hardware_block_is_a_one_line_error(tmp_path):
    import subprocess
    dynamic = REPO_ROOT / "scenarios" / "seed_dynamic_50.yaml"
    result = subprocess.run([PYTHON, "-m", "rmini_drake.cli", "run", str(dynamic), "--hardware", "--output",
                             str(tmp_path / "o")], capture_output=True, text=True, timeout=120)
    assert result.returncode == 2 and "needs a 'hardware:' block" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1


def test_no_driver_is_a_clear_start_up_error(tmp_path, lcm_url):
    import subprocess
    scenario = tmp_path / "quick.yaml"
    scenario.write_text(SCENARIO.read_text().replace("startup_timeout_s: 5.0", "startup_timeout_s: 0.5"))
    result = subprocess.run([PYTHON, "-m", "rmini_drake.cli", "run", str(scenario), "--hardware", "--lcm-url", lcm_url,
                             "--output", str(tmp_path / "o")], capture_output=True, text=True, timeout=120)
    assert result.returncode == 2 and "no status on RMINI_STATUS" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1


def test_an_lcm_url_the_driver_cannot_use_is_a_located_error(tmp_path):
    import subprocess
    scenario = tmp_path / "memq.yaml"
    scenario.write_text(SCENARIO.read_text().replace("lcm_url: udpm://239.255.76.67:7667?ttl=0", "lcm_url: memq://"))
    result = subprocess.run([PYTHON, "-m", "rmini_drake.cli", "run", str(scenario), "--hardware", "--output",
                             str(tmp_path / "o")], capture_output=True, text=True, timeout=120)
    assert result.returncode == 2 and "memq.yaml: hardware.lcm_url" in result.stderr
    assert "only inside one process" in result.stderr and len(result.stderr.strip().splitlines()) == 1


def test_a_diagram_stalled_mid_leg_pauses_its_clock_instead_of_rushing_the_arm(procs, lcm_url, start_joints,
                                                                                tmp_path):
    # Before realtime_pacing.NoCatchUp, the Simulator made up a stall as fast as it could run:
    # the commands on the wire outran the plan (and once, 0.305 rad from the arm, latched JUMP).
    arm = procs.emulator(f"--initial-pose={start_joints}")
    driver = procs.driver(arm.path, lcm_url, *FAST_GUARD)
    # The commands as the arm took them: each status carries the target the arm last
    # acknowledged and the arm's own clock, both stamped by the real-time processes. (Stamped
    # on arrival in this process instead, a burst of messages queued while pytest waited for
    # the CPU looked like a burst on the wire: a busy CI host failed this test twice.)
    wire = []  # (arm clock in s, acknowledged target)
    listener = lcm_bridge.open_lcm(lcm_url)

    def heard(data):
        status = lcm_bridge.decode_status(data)
        if status.robot_utime > 0:
            wire.append((status.robot_utime * 1e-6, np.array(status.joint_position_desired)))

    listener.Subscribe(STATUS_CHANNEL, heard)
    out = tmp_path / "hw"
    began = time.monotonic()
    diagram = _diagram(procs, lcm_url, out, 10)
    assert arm.wait_for_event(mode_is("tracking"), timeout=60, after=began) is not None
    stall_at = time.monotonic() + 3.0  # mid-leg (unpaced, this stall latched JUMP in 2 of 2 runs)
    while diagram.alive():
        listener.HandleSubscriptions(5)
        if stall_at is not None and time.monotonic() >= stall_at:
            diagram.proc.send_signal(signal.SIGSTOP)
            time.sleep(0.5)
            diagram.proc.send_signal(signal.SIGCONT)
            stall_at = None
    assert diagram.wait(timeout=5) == 0, (diagram.stderr[-5:], driver.stderr[-5:])
    summary = json.loads((out / "summary.json").read_text())
    assert summary["station_fault"] is None and not summary["collided"]
    assert not any("JUMP" in line for line in driver.stderr), driver.stderr
    t, cmd, _ = _rows(out)
    planned = np.max(np.abs(np.diff(cmd, axis=0)) / np.diff(t)[:, None], axis=0)  # per joint, in sim time
    # The targets over windows of at least window_s of the arm's clock. Paced, the diagram
    # still catches up a lag below MAX_LAG_S (checked every CHUNK_S), so a window may carry that
    # much more trajectory, and a target reaches the arm up to a driver cycle late: at most
    # (window_s + MAX_LAG_S + CHUNK_S + 10 ms) / window_s = 1.14x the planned speed. Unpaced,
    # the 0.5 s stall made up at once puts twice the trajectory into a window.
    window_s = 0.5
    allowed = (window_s + MAX_LAG_S + CHUNK_S + 0.01) / window_s
    fastest = np.zeros(6)
    for i, (t0, q0) in enumerate(wire):
        later = next(((t1, q1) for t1, q1 in wire[i:] if t1 - t0 >= window_s), None)
        if later is not None:
            fastest = np.maximum(fastest, np.abs(later[1] - q0) / (later[0] - t0))
    assert np.all(fastest <= allowed * planned + 0.02), (fastest, planned, allowed)
    assert any("behind real time" in line for line in diagram.stderr)
