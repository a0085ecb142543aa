"""The moving-obstacle experiment (the paper's §4.2, Table 5): scenarios x iterations.

Each run is a separate `rmini run` process (OMPL takes one seed per process), at most
`workers` at a time; iteration k of every row uses seed first_seed + k. The table gives
the time to first collision per iteration (NC when none), the mean time to first
collision over the runs that collided and the collision count, beside the paper's.

Why each collision happened comes from each run's summary (simulation.collision_cause):
what the snapshot of the leg running at contact missed. By default each iteration starts
at a phase of the obstacle's oscillation drawn from its seed (a lab run starts whenever
it starts); otherwise every iteration of a row would meet the obstacle identically. The
phase keeps the obstacle in the far half of its stroke when it enters the scene.
"""

from __future__ import annotations

import csv
import io
import json
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from rmini_drake.atomic_files import atomic_write_text
from rmini_drake.errors import RminiUserError, located
from rmini_drake.paper import TABLE5_COLLIDED, TABLE5_MEAN_TIME_TO_COLLISION_S, TABLE5_ROWS, TABLE5_RUNS
from rmini_drake.scenario.loader import load_scenario
from rmini_drake.scenario.schema import ExperimentSpec
from rmini_drake.scenario.typed_yaml import load_typed_yaml


def load_experiment(path: Path) -> tuple[ExperimentSpec, list[Path]]:
    spec = load_typed_yaml(path, ExperimentSpec)
    source = str(path)
    if not spec.rows:
        raise located(source, "rows", "list at least one {label, scenario}")
    if spec.iterations <= 0:
        raise located(source, "iterations", f"must be positive, got {spec.iterations}")
    if spec.workers <= 0:
        raise located(source, "workers", f"must be positive, got {spec.workers}")
    if spec.duration_s < 0:
        raise located(source, "duration_s", f"must not be negative, got {spec.duration_s}")
    scenarios = []
    for i, row in enumerate(spec.rows):
        scenario = (path.parent / row.scenario).resolve()
        load_scenario(scenario)  # validate every scenario before starting anything
        if not row.label:
            raise located(source, f"rows[{i}].label", "every row needs a label")
        scenarios.append(scenario)
    return spec, scenarios


def iteration_phase(seed: int) -> float:
    """The obstacle phase of an iteration, drawn from its seed: uniform in [0, pi), so the
    oscillating obstacle enters the scene in the far half of its stroke (sin >= 0), as a
    person placing it would, never on top of the arm."""
    return float(np.random.default_rng(seed).uniform(0.0, np.pi))


def _run_one(scenario: Path, seed: int, output: Path, duration: float, replay: bool, random_phase: bool) -> dict:
    command = [sys.executable, "-m", "rmini_drake.cli", "run", str(scenario), "--seed", str(seed),
               "--output", str(output), "--no-progress"]
    if random_phase:
        command += ["--obstacle-phase", repr(iteration_phase(seed))]
    if duration > 0:
        command += ["--duration", str(duration)]
    if not replay:
        command.append("--no-replay")
    completed = subprocess.run(command, capture_output=True, text=True)
    if completed.returncode != 0:
        raise RuntimeError(f"run {output.name} failed (exit {completed.returncode}): "
                           f"{completed.stderr.strip()[-1500:]}")
    return json.loads((output / "summary.json").read_text())


def run_experiment(spec: ExperimentSpec, scenarios: list[Path], output: Path, progress=print) -> dict:
    output.mkdir(parents=True, exist_ok=True)
    jobs = []
    for row, scenario in zip(spec.rows, scenarios):
        for k in range(spec.iterations):
            run_dir = output / "runs" / f"{_slug(row.label)}_{k + 1}"
            jobs.append((row.label, k, scenario, spec.first_seed + k, run_dir))
    began = time.perf_counter()
    results = {}
    with ThreadPoolExecutor(max_workers=spec.workers) as pool:  # threads wait on processes
        futures = {pool.submit(_run_one, scenario, seed, run_dir, spec.duration_s, spec.replay,
                               spec.random_obstacle_phase): (label, k)
                   for label, k, scenario, seed, run_dir in jobs}
        for done, future in enumerate(futures, start=1):
            label, k = futures[future]
            results[(label, k)] = future.result()
            summary = results[(label, k)]
            progress(f"[{done}/{len(jobs)}] {label} #{k + 1}: "
                     f"{_cell(summary)} (wall {summary['wall_time_s']:.1f} s)")
    report = {"name": spec.name, "iterations": spec.iterations, "first_seed": spec.first_seed,
              "wall_time_s": time.perf_counter() - began,
              "rows": [{"label": row.label, "scenario": str(sc),
                        "runs": [results[(row.label, k)] for k in range(spec.iterations)]}
                       for row, sc in zip(spec.rows, scenarios)]}
    atomic_write_text(output / "experiment.json", json.dumps(report, indent=1) + "\n")
    atomic_write_text(output / "table5.csv", format_csv(report))
    atomic_write_text(output / "table5.md", format_markdown(report))
    return report


def _slug(label: str) -> str:
    return "".join(c if c.isalnum() else "_" for c in label).strip("_").lower()


def _cell(summary: dict) -> str:
    t = summary["time_to_first_collision_s"]
    return "NC" if t is None else f"{t:.1f}"


def format_csv(report: dict) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer)
    writer.writerow(["condition", *[f"iteration_{k + 1}" for k in range(report["iterations"])]])
    for row in report["rows"]:
        writer.writerow([row["label"], *[_cell(run) for run in row["runs"]]])
    return buffer.getvalue()


def format_markdown(report: dict) -> str:
    n = report["iterations"]
    runs = [run for row in report["rows"] for run in row["runs"]]
    collided = [run for run in runs if run["collided"]]
    mean = np.mean([run["time_to_first_collision_s"] for run in collided]) if collided else None
    header = "| condition \\ iteration | " + " | ".join(f"{k + 1}" for k in range(n)) + " |"
    rule = "|---|" + "---|" * n
    lines = [f"# Table 5 reproduction: {report['name']}", "",
             "Time to first collision (s) per iteration; NC = no collision in the run's duration.", "",
             "## Ours (simulation, paper mode)", "", header, rule]
    for row in report["rows"]:
        lines.append(f"| {row['label']} | " + " | ".join(_cell(run) for run in row["runs"]) + " |")
    lines += ["", "## The paper's Table 5", "", "| condition \\ iteration | 1 | 2 | 3 | 4 | 5 |",
              "|---|---|---|---|---|---|"]
    for label, values in TABLE5_ROWS.items():
        lines.append(f"| {label} | " + " | ".join("NC" if v is None else str(v) for v in values) + " |")
    causes: dict[str, int] = {}
    for run in collided:
        causes[run["collision_cause"]] = causes.get(run["collision_cause"], 0) + 1
    lines += ["", "## Summary", "",
              "| | ours | paper |", "|---|---|---|",
              f"| runs that collided | {len(collided)} of {len(runs)} | {TABLE5_COLLIDED} of {TABLE5_RUNS} |",
              f"| mean time to first collision (s) | {'-' if mean is None else f'{mean:.1f}'} | "
              f"{TABLE5_MEAN_TIME_TO_COLLISION_S:.0f} |", "",
              "Why each collision happened (the leg running at the moment of contact, and the obstacle in the "
              "snapshot that leg was planned on):", ""]
    lines += [f"- {cause}: {count}" for cause, count in sorted(causes.items(), key=lambda kv: -kv[1])] or ["- none"]
    lines += ["", f"Wall time of the experiment: {report['wall_time_s']:.0f} s."]
    return "\n".join(lines) + "\n"


def check_output_is_free(output: Path) -> None:
    if output.exists() and not output.is_dir():
        raise RminiUserError(f"--output: {output} exists and is not a folder")
