"""What a Dask worker does with a trial: one `rmini run` in a child process.

A child process per trial, because OMPL honours one seed per process
(rmini_drake/planning/motion_planner.py: seed_ompl) and because a crash in Drake or OMPL
then fails one trial, not the worker. The child gets the scenario *text* (written to a
scratch folder), so a worker on another machine needs only the project installed. It
runs single-threaded (DRAKE_NUM_THREADS=1: a worker process is one core's worth of work)
and dies with its worker (PR_SET_PDEATHSIG), so a killed worker leaves no run behind.

The task returns the run's summary and its small result files to the client, which is
the only writer of the sweep folder: nothing of a trial is on disk until it is complete.
"""

from __future__ import annotations

import gzip
import json
import os
import resource
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

# Runs in the child before anything else: die when the worker that started it dies.
_CHILD = """
import ctypes, os, runpy, signal, sys
libc = ctypes.CDLL(None, use_errno=True)
libc.prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
if os.getppid() != int(os.environ["RMINI_TRIAL_PARENT"]):
    sys.exit(70)  # the worker died before prctl took effect
sys.argv = ["rmini", *sys.argv[1:]]
runpy.run_module("rmini_drake.cli", run_name="__main__")
"""


class TrialFailed(RuntimeError):
    """A trial's run exited with an error (the message is its last line of stderr)."""


def set_argument(value) -> str:
    """A value as `--set` reads it (JSON is YAML for scalars and lists)."""
    return json.dumps(value)


def run_trial(trial, timeout_s: float | None = None) -> dict:
    """Runs one trial; returns {summary, files, worker, wall_s, cpu_s (the child's CPU time)}. Raises TrialFailed."""
    began = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix=f"rmini-trial-{trial.id}-") as scratch:
        scenario = Path(scratch) / trial.scenario_name
        scenario.write_text(trial.scenario_text)
        output = Path(scratch) / "run"
        command = [sys.executable, "-c", _CHILD, "run", str(scenario), "--output", str(output), "--no-progress",
                   "--no-replay", "--seed", str(trial.seed)]
        for key, value in trial.overrides.items():
            command += ["--set", f"{key}={set_argument(value)}"]
        env = dict(os.environ, RMINI_TRIAL_PARENT=str(os.getpid()), DRAKE_NUM_THREADS="1", OMP_NUM_THREADS="1")
        cpu_before = resource.getrusage(resource.RUSAGE_CHILDREN)
        try:
            completed = subprocess.run(command, capture_output=True, text=True, env=env, timeout=timeout_s,
                                       stdin=subprocess.DEVNULL)
        except subprocess.TimeoutExpired:
            raise TrialFailed(f"trial {trial.id} timed out after {timeout_s:.0f} s") from None
        cpu_after = resource.getrusage(resource.RUSAGE_CHILDREN)  # one task at a time per worker: this child's
        cpu_s = (cpu_after.ru_utime - cpu_before.ru_utime) + (cpu_after.ru_stime - cpu_before.ru_stime)
        if completed.returncode != 0:
            lines = [line for line in completed.stderr.strip().splitlines() if line.strip()]
            last = lines[-1] if lines else "(no error output)"
            raise TrialFailed(f"exit {completed.returncode}: {last}")
        summary = json.loads((output / "summary.json").read_text())
        files = {name: gzip.compress((output / name).read_bytes())
                 for name in ("legs.json", "events.json", "timeseries.csv", "replay.html") if (output / name).is_file()}
    return {"summary": summary, "files": files, "worker": f"{socket.gethostname()}:{os.getpid()}",
            "wall_s": time.perf_counter() - began, "cpu_s": cpu_s}
