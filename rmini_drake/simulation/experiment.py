"""The moving-obstacle experiment (the paper's §4.2, Table 5): scenarios x iterations.

Runs on the sweep engine (rmini_drake/sweep/): each run is a Dask task running `rmini
run` in its own process (OMPL takes one seed per process), on `workers` local worker
processes or a running cluster; iteration k of every row uses seed first_seed + k. The table gives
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
from pathlib import Path

import numpy as np

from rmini_drake.atomic_files import atomic_write_text
from rmini_drake.errors import RminiUserError, located
from rmini_drake.paper import TABLE5_COLLIDED, TABLE5_MEAN_TIME_TO_COLLISION_S, TABLE5_ROWS, TABLE5_RUNS
from rmini_drake.scenario.loader import load_scenario
from rmini_drake.scenario.overlay import parse_assignments
from rmini_drake.scenario.schema import ExperimentSpec
from rmini_drake.scenario.typed_yaml import load_typed_yaml
from rmini_drake.sweep.trials import Trial, iteration_phase, make_trial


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
    labels = [row.label for row in spec.rows]
    for i, row in enumerate(spec.rows):
        scenario = (path.parent / row.scenario).resolve()
        if not row.label:
            raise located(source, f"rows[{i}].label", "every row needs a label")
        try:
            overrides = parse_assignments(row.set)
        except RminiUserError as error:
            raise located(source, f"rows[{i}].set", str(error)) from None
        load_scenario(scenario, overrides=overrides)  # validate every row before starting anything
        if row.baseline and row.baseline not in labels:
            raise located(source, f"rows[{i}].baseline", f"no row is labelled {row.baseline!r}")
        scenarios.append(scenario)
    return spec, scenarios


def experiment_trials(spec: ExperimentSpec, scenarios: list[Path]) -> list[list[Trial]]:
    """The experiment as sweep trials: per row, one trial per iteration (seed first_seed + k)."""
    from rmini_drake.scenario.overlay import load_with_overrides, obstacle_phase_overrides
    from rmini_drake.scenario.schema import Scenario

    rows = []
    for row, scenario in zip(spec.rows, scenarios):
        base = {"output.replay": spec.replay, **parse_assignments(row.set)}
        if spec.duration_s > 0:
            base["duration_s"] = spec.duration_s
        loaded = load_with_overrides(scenario, Scenario, base)
        entry = min((o.appear_time_s for o in loaded.moving_obstacles), default=None)
        text = scenario.read_text()
        trials = []
        for k in range(spec.iterations):
            seed = spec.first_seed + k
            overrides = dict(base)
            if spec.random_obstacle_phase:
                overrides.update(obstacle_phase_overrides(loaded, iteration_phase(seed)))
            trials.append(make_trial(scenario_name=scenario.name, scenario_text=text, overrides=overrides, seed=seed,
                                     group={"row": row.label}, entry_s=entry, label=row.label))
        rows.append(trials)
    return rows


def run_experiment(spec: ExperimentSpec, scenarios: list[Path], output: Path, progress=print, *,
                   scheduler: str | None = None, show_progress: bool = False) -> dict:
    """Runs the experiment on the sweep engine (rmini_drake/sweep/engine.py) into `output`.

    A rerun resumes: finished runs (output/trials/<id>/summary.json) are not run again."""
    from rmini_drake.sweep.engine import run_trials
    from rmini_drake.sweep.report import write_report
    from rmini_drake.sweep.store import SweepStore

    rows = experiment_trials(spec, scenarios)
    trials = [t for row in rows for t in row]
    result = run_trials(trials, output, workers=None if scheduler else spec.workers, scheduler=scheduler,
                        progress=show_progress, say=progress)
    store = SweepStore(output)
    failures = []
    report_rows = []
    for row, sc, row_trials in zip(spec.rows, scenarios, rows):
        runs = []
        for k, trial in enumerate(row_trials):
            _, summary, error = store.load(trial.id)
            if summary is None:
                failures.append(f"{row.label} #{k + 1} ({trial.id}): {error or 'not run'}")
            runs.append(summary)
        report_rows.append({"label": row.label, "scenario": str(sc), "trials": [t.id for t in row_trials],
                            "runs": runs})
    write_report(spec.name or "experiment", trials, output)
    if failures:
        raise RminiUserError(f"{len(failures)} of {len(trials)} runs failed (rerun to retry them; see "
                             f"{output}/report.md): {failures[0]}")
    report = {"name": spec.name, "iterations": spec.iterations, "first_seed": spec.first_seed,
              "wall_time_s": result.wall_s, "rows": report_rows}
    atomic_write_text(output / "experiment.json", json.dumps(report, indent=1) + "\n")
    atomic_write_text(output / "table5.csv", format_csv(report))
    atomic_write_text(output / "table5.md", format_markdown(report))
    atomic_write_text(output / "table.md", format_comparison(report, spec))
    write_comparison_plot(report, spec, output / "table.png")
    return report


def _row_figures(row: dict) -> dict:
    runs = [r for r in row["runs"] if r is not None]
    times = [r["time_to_first_collision_s"] for r in runs if r["collided"]]
    legs = [r.get("legs_per_minute") or (60.0 * r["legs_completed"] / r["duration_run_s"]
                                         if r["duration_run_s"] else 0.0) for r in runs]
    clearances = [r["min_clearance_m"] for r in runs if r["min_clearance_m"] is not None]
    warnings = [r["collision_warning_s"] for r in runs if r["collided"] and r.get("collision_warning_s") is not None]
    return {"runs": len(runs), "collided": sum(r["collided"] for r in runs),
            "median_ttc": float(np.median(times)) if times else None,
            "least_warning": float(np.min(warnings)) if warnings else None,
            "legs_per_minute": float(np.mean(legs)) if legs else 0.0,
            "min_clearance": float(np.min(clearances)) if clearances else None}


def format_comparison(report: dict, spec: ExperimentSpec) -> str:
    """Every row: collisions, time to first collision, legs/min and its ratio to the row's baseline, clearance."""
    figures = {row["label"]: _row_figures(row) for row in report["rows"]}
    baselines = {row.label: row.baseline for row in spec.rows}
    lines = [f"# {report['name']}: collisions and cycle rate per row", "",
             "| row | runs | collided | median time to first collision (s) | least warning at contact (s) | "
             "legs/min | vs baseline | min clearance (m) |", "|---|---|---|---|---|---|---|---|"]
    for label, f in figures.items():
        base = figures.get(baselines.get(label) or "")
        ratio = f"{f['legs_per_minute'] / base['legs_per_minute']:.0%} of {baselines[label]}" \
            if base and base["legs_per_minute"] > 0 else "-"
        ttc = "NC" if f["median_ttc"] is None else f"{f['median_ttc']:.1f}"
        clearance = "-" if f["min_clearance"] is None else f"{f['min_clearance']:.3f}"
        warning = "-" if f["least_warning"] is None else f"{f['least_warning']:.2f}"
        lines.append(f"| {label} | {f['runs']} | {f['collided']} | {ttc} | {warning} | {f['legs_per_minute']:.1f} | "
                     f"{ratio} | {clearance} |")
    lines += ["", f"{report['iterations']} seeds per row from {report['first_seed']}; NC = no collision. "
              "Warning: from the obstacle's last change no measurement could foresee (its appearance, a corner "
              "of its waypoint track) to the contact; this arm's tool needs ~0.26 s to move 10 cm from rest, and a "
              "turn takes ~0.1 s to show in 30 Hz measurements 30 ms late. "
              f"Wall time {report['wall_time_s']:.0f} s."]
    return "\n".join(lines) + "\n"


def write_comparison_plot(report: dict, spec: ExperimentSpec, path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figures = [(row["label"], _row_figures(row)) for row in report["rows"]]
    fig, ax = plt.subplots(figsize=(max(6.0, 0.9 * len(figures)), 4.0))
    labels = [label for label, _ in figures]
    rates = [f["legs_per_minute"] for _, f in figures]
    colours = ["tab:red" if f["collided"] else "tab:green" for _, f in figures]
    ax.bar(range(len(figures)), rates, color=colours)
    for k, (_, f) in enumerate(figures):
        ax.text(k, rates[k], f"{f['collided']}/{f['runs']} hit", ha="center", va="bottom", fontsize=8)
    ax.set_xticks(range(len(figures)), labels, rotation=30, ha="right", fontsize=8)
    ax.set_ylabel("legs per minute (mean)")
    ax.set_title(f"{report['name']}: cycle rate; red = some run collided")
    fig.tight_layout()
    staging = path.with_name(f".{path.name}.partial.png")
    fig.savefig(staging, dpi=110)
    plt.close(fig)
    staging.replace(path)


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
