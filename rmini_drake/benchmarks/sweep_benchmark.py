"""Speed-up of a sweep on 2 workers over 1 (the same trials, the same machine, back to back).

The trials' CPU time is measured too: CPU / wall is the number of cores the machine
actually gave the sweep, which bounds the speed-up on a shared machine.

Each trial simulates a fixed span (no stop at first contact, so every trial does the same
work). The 1-worker and 2-worker runs go into fresh folders, so nothing is skipped. The
machine's load average before and after is reported with the figures: on a shared
machine another job's load shows up as a lower speed-up.
"""

from __future__ import annotations

import os
import platform
import tempfile
import time
from pathlib import Path

import numpy as np

from rmini_drake.sweep.engine import run_trials
from rmini_drake.sweep.spec import SweepSpec, expand


def benchmark_trials(scenario: Path, trials: int, duration_s: float):
    spec = SweepSpec(name="bench_sweep", scenario=scenario, seeds=tuple(range(1, trials + 1)), duration_s=duration_s,
                     fixed={"stop_on_first_collision": False}, random_obstacle_phase=True)
    return expand(spec, str(scenario))


def run_sweep_benchmark(scenario: Path, *, trials: int, duration_s: float, repeats: int = 2,
                        say=print) -> dict:
    """1 worker, then 2, `repeats` times alternating (so a change in the machine's load hits both)."""
    cases = []
    load_before = os.getloadavg()
    for workers in (1, 2) * repeats:
        with tempfile.TemporaryDirectory(prefix=f"rmini-bench-sweep-{workers}-") as folder:
            began = time.perf_counter()
            result = run_trials(benchmark_trials(scenario, trials, duration_s), Path(folder), workers=workers,
                                progress=False, say=lambda _: None)
            wall = time.perf_counter() - began
        if result.failed:
            raise RuntimeError(f"{result.failed} benchmark trials failed")
        cases.append({"workers": workers, "wall_s": wall, "trials_s": result.trials_s,
                      "trials_per_minute": 60.0 * trials / wall, "trials_cpu_s": result.cpu_s,
                      "cores_obtained": result.cpu_s / result.trials_s})
        say(f"{workers} worker{'s' if workers > 1 else ''}: {trials} trials of {duration_s:g} sim s in {wall:.1f} s "
            f"({result.trials_s:.1f} s from first submission to last result)")
    summary = {}
    for key in ("wall_s", "trials_s"):
        one = float(np.median([c[key] for c in cases if c["workers"] == 1]))
        two = float(np.median([c[key] for c in cases if c["workers"] == 2]))
        summary[key] = {"one_worker": one, "two_workers": two, "speed_up": one / two}
    return {"scenario": str(scenario), "trials": trials, "duration_s": duration_s, "cases": cases,
            "median": summary,
            "machine": {"cpus": os.cpu_count(), "usable_cpus": len(os.sched_getaffinity(0)),
                        "load_average_before": load_before, "load_average_after": os.getloadavg(),
                        "python": platform.python_version()}}


def format_report(report: dict) -> str:
    lines = [f"Sweep speed-up: {report['trials']} trials of {report['duration_s']:g} sim s "
             f"({Path(report['scenario']).name}, full duration), back to back on {report['machine']['usable_cpus']} "
             f"usable cores, 1 and 2 workers alternating", "",
             "| workers | wall (s) | trials/min | first submission to last result (s) | trials' CPU (s) | "
             "cores obtained |", "|---|---|---|---|---|---|"]
    for case in report["cases"]:
        lines.append(f"| {case['workers']} | {case['wall_s']:.1f} | {case['trials_per_minute']:.2f} | "
                     f"{case['trials_s']:.1f} | {case['trials_cpu_s']:.1f} | {case['cores_obtained']:.2f} |")
    wall, trials = report["median"]["wall_s"], report["median"]["trials_s"]
    lines += ["", f"Speed-up of 2 workers over 1 (medians): {wall['speed_up']:.2f}x on the whole command "
              f"({wall['one_worker']:.1f} s / {wall['two_workers']:.1f} s), {trials['speed_up']:.2f}x on the trials "
              f"alone ({trials['one_worker']:.1f} s / {trials['two_workers']:.1f} s, without the cluster's start-up)."]
    before = ", ".join(f"{v:.2f}" for v in report["machine"]["load_average_before"])
    after = ", ".join(f"{v:.2f}" for v in report["machine"]["load_average_after"])
    lines += ["", "Cores obtained = the trials' CPU time / their wall time: what the machine gave the sweep; "
              "on a shared machine 2 workers get fewer than 2 cores, and the speed-up follows."]
    lines += ["", f"Load average (1, 5, 15 min) before: {before}; after: {after}."]
    return "\n".join(lines) + "\n"
