"""Small sweeps for the tests: 2-second runs of the seed scenario, real processes."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
SCENARIO = REPO / "scenarios" / "seed_dynamic_50.yaml"


def write_sweep(folder: Path, *, seeds=(1, 2), appear=(0.5,), duration=2.0, name="tiny", extra="") -> Path:
    path = folder / f"{name}.yaml"
    path.write_text(f"""name: {name}
scenario: {SCENARIO}
seeds: {list(seeds)}
duration_s: {duration}
grid:
  moving_obstacles[0].appear_time_s: {list(appear)}
{extra}""")
    return path


def rmini(*args) -> list[str]:
    return [sys.executable, "-m", "rmini_drake.cli", *map(str, args)]


def finished(out: Path) -> list[Path]:
    return sorted(out.glob("trials/*/summary.json"))


def wait_for(predicate, timeout: float, what: str, poll: float = 0.2):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(poll)
    raise AssertionError(f"timed out after {timeout} s waiting for {what}")


def trial_records(out: Path) -> dict[str, dict]:
    return {p.parent.name: json.loads((p.parent / "trial.json").read_text()) for p in finished(out)}


def stop(process: subprocess.Popen) -> None:
    """Ends a process this test started (and its group), by its id."""
    if process.poll() is None:
        try:
            os.killpg(process.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        process.wait(timeout=30)
