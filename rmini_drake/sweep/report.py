"""A sweep's results: `results.csv` (a row per trial), `report.md` and plots.

Every field of a run's summary becomes a column, whatever the run wrote (a mode that adds
fields adds columns); nested mappings become dotted columns. Per group of the grid: the
CDF of the time to first collision with NC as censored, legs per minute and minimum
clearance, with bootstrap intervals; for paper mode, the paper's 20 Table 5 values beside
ours (median, quartiles, NC fraction, two-sample Kolmogorov-Smirnov statistic), with our
times counted both from the start and from the obstacle's entry.
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rmini_drake.atomic_files import atomic_write, atomic_write_text
from rmini_drake.paper import TABLE5_ROWS
from rmini_drake.sweep import stats
from rmini_drake.sweep.store import SweepStore
from rmini_drake.sweep.trials import Trial

PAPER_TIMES = [v for row in TABLE5_ROWS.values() for v in row]  # the paper's 20 runs (None = NC)


@dataclass
class Group:
    label: str
    values: dict
    rows: list = field(default_factory=list)  # finished rows
    failed: list = field(default_factory=list)  # (trial id, error)

    def column(self, name):
        return [r.get(name) for r in self.rows]


def group_label(trial: Trial) -> str:
    if trial.label:
        return trial.label
    if not trial.group:
        return "all"
    return ", ".join(f"{k.split('.')[-1]}={v}" for k, v in trial.group.items())


def _flatten(prefix: str, value, into: dict) -> None:
    if isinstance(value, dict):
        for k, v in value.items():
            _flatten(f"{prefix}.{k}" if prefix else str(k), v, into)
    else:
        into[prefix] = value


def legs_per_minute(summary: dict) -> float | None:
    if summary.get("legs_per_minute") is not None:
        return float(summary["legs_per_minute"])
    run = summary.get("duration_run_s")
    if not run or summary.get("legs_completed") is None:
        return None
    return 60.0 * summary["legs_completed"] / run


def collect(trials: list[Trial], store: SweepStore) -> tuple[list[dict], list[Group]]:
    rows, groups = [], {}
    for trial in trials:
        meta, summary, error = store.load(trial.id)
        label = group_label(trial)
        group = groups.setdefault(label, Group(label, dict(trial.group)))
        row = {"trial": trial.id, "status": "done" if summary else ("failed" if error else "missing"),
               "error": error or "", "group": label}
        for key, value in trial.group.items():
            row[key] = value
        row["seed"] = trial.seed
        row["obstacle_entry_s"] = trial.entry_s
        if summary is not None:
            _flatten("", summary, row)
            t = summary.get("time_to_first_collision_s")
            row["time_from_entry_s"] = (t - trial.entry_s) if (t is not None and trial.entry_s is not None) else None
            row["legs_per_minute"] = legs_per_minute(summary)
            row["worker"] = (meta or {}).get("worker")
            group.rows.append(row)
        elif error:
            group.failed.append((trial.id, error))
        rows.append(row)
    return rows, list(groups.values())


def format_csv(rows: list[dict]) -> str:
    columns: list[str] = []
    for row in rows:
        for key in row:
            if key not in columns:
                columns.append(key)
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=columns, extrasaction="ignore")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: ("" if row.get(k) is None else row.get(k)) for k in columns})
    return buffer.getvalue()


def _fmt(value, digits=1, unit=""):
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "-"
    if isinstance(value, float) and math.isinf(value):
        return "NC"
    return f"{value:.{digits}f}{unit}"


def _times(group: Group, from_entry: bool) -> np.ndarray:
    name = "time_from_entry_s" if from_entry else "time_to_first_collision_s"
    return stats.times_with_censoring(group.column(name))


@dataclass
class Comparison:
    median: float
    q1: float
    q3: float
    nc_fraction: float
    ks: float
    p: float


def compare(times: np.ndarray, reference: np.ndarray) -> Comparison:
    return Comparison(stats.quantile_censored(times, 0.5), stats.quantile_censored(times, 0.25),
                      stats.quantile_censored(times, 0.75), float(np.mean(~np.isfinite(times))) if len(times) else
                      math.nan, stats.ks_statistic(times, reference), stats.ks_permutation_p(times, reference))


def format_markdown(name: str, groups: list[Group], total: int, wall_note: str = "") -> str:
    lines = [f"# Sweep {name}", "", f"{total} trials in {len(groups)} groups. Times to first collision are "
             "from the start of the run; NC = no collision in the run (censored at its duration). "
             "Intervals are 95 % percentile bootstrap intervals (exact bounds for a rate of 0 or 1).", "",
             "| group | runs | failed | collided (95 % CI) | time to 1st collision: median [q1, q3] s | "
             "from obstacle entry s | legs/min mean (95 % CI) | min clearance m: median (min) |",
             "|---|---|---|---|---|---|---|---|"]
    for g in groups:
        n = len(g.rows)
        collided = sum(1 for r in g.rows if r.get("collided"))
        lo, hi = stats.rate_ci(collided, n)
        t, te = _times(g, False), _times(g, True)
        legs = np.array([v for v in g.column("legs_per_minute") if v is not None], float)
        legs_ci = stats.bootstrap_ci(legs, np.mean)
        clearance = np.array([v for v in g.column("min_clearance_m") if v is not None], float)

        def quartiles(x):
            return (f"{_fmt(stats.quantile_censored(x, 0.5))} [{_fmt(stats.quantile_censored(x, 0.25))}, "
                    f"{_fmt(stats.quantile_censored(x, 0.75))}]") if len(x) else "-"
        lines.append(
            f"| {g.label} | {n} | {len(g.failed)} | {collided}/{n} = {_fmt(collided / n if n else None, 2)} "
            f"({_fmt(lo, 2)}-{_fmt(hi, 2)}) | {quartiles(t)} | {quartiles(te)} | "
            f"{_fmt(float(np.mean(legs)) if len(legs) else None)} ({_fmt(legs_ci[0])}-{_fmt(legs_ci[1])}) | "
            f"{_fmt(float(np.median(clearance)) if len(clearance) else None, 3)} "
            f"({_fmt(float(np.min(clearance)) if len(clearance) else None, 3)}) |")
    paper_groups = [g for g in groups if g.rows and all(r.get("mode") == "paper" for r in g.rows)]
    if paper_groups:
        reference = stats.times_with_censoring(PAPER_TIMES)
        ref = compare(reference, reference)
        lines += ["", "## Against the paper's Table 5 (its 20 runs, all conditions pooled)", "",
                  "KS = two-sample Kolmogorov-Smirnov statistic between our times and the paper's 20 (NC as "
                  "censored beyond every time); p from 2000 permutations.", "",
                  "| group | counted from | median s | q1 s | q3 s | NC fraction | KS | p |",
                  "|---|---|---|---|---|---|---|---|",
                  f"| paper (Table 5) | as reported | {_fmt(ref.median)} | {_fmt(ref.q1)} | {_fmt(ref.q3)} | "
                  f"{_fmt(ref.nc_fraction, 2)} | - | - |"]
        for g in paper_groups:
            for from_entry in (False, True):
                c = compare(_times(g, from_entry), reference)
                lines.append(f"| {g.label} | {'obstacle entry' if from_entry else 'start'} | {_fmt(c.median)} | "
                             f"{_fmt(c.q1)} | {_fmt(c.q3)} | {_fmt(c.nc_fraction, 2)} | {_fmt(c.ks, 2)} | "
                             f"{_fmt(c.p, 3)} |")
        lines += _pooled_comparison(paper_groups, reference)
        causes: dict[str, int] = {}
        for g in paper_groups:
            for r in g.rows:
                if r.get("collision_cause"):
                    key = f"{g.label}: {r['collision_cause']}"
                    causes[key] = causes.get(key, 0) + 1
        if causes:
            lines += ["", "Why each collision happened (per group):", ""]
            lines += [f"- {k}: {v}" for k, v in sorted(causes.items())]
    failures = [(g.label, tid, err) for g in groups for tid, err in g.failed]
    if failures:
        lines += ["", "## Failed trials (rerun the sweep to retry them)", ""]
        lines += [f"- {label} / {tid}: {err}" for label, tid, err in failures]
    lines += ["", "Plots: `cdf_time_to_first_collision.png`, `legs_per_minute.png`, `min_clearance.png`; "
              "a row per trial in `results.csv`."]
    if wall_note:
        lines += ["", wall_note]
    return "\n".join(lines) + "\n"


def _pooled_comparison(groups: list[Group], reference: np.ndarray) -> list[str]:
    """Each value of each grid key, pooled over the other keys, against the paper's 20 values."""
    keys = [k for k in groups[0].values if len({str(g.values.get(k)) for g in groups}) > 1] if groups else []
    if not keys or len(groups) < 2:
        return []
    lines = ["", "Pooled over the other grid keys (each value of one key, all its runs):", "",
             "| key = value | runs | collided | counted from | median s | q1 s | q3 s | NC fraction | KS | p |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for key in keys:
        for value in dict.fromkeys(str(g.values.get(key)) for g in groups):
            pooled = Group(f"{key.split('.')[-1]} = {value}", {})
            for g in groups:
                if str(g.values.get(key)) == value:
                    pooled.rows += g.rows
            collided = sum(1 for r in pooled.rows if r.get("collided"))
            for from_entry in (False, True):
                c = compare(_times(pooled, from_entry), reference)
                lines.append(f"| {pooled.label} | {len(pooled.rows)} | {collided} | "
                             f"{'obstacle entry' if from_entry else 'start'} | {_fmt(c.median)} | {_fmt(c.q1)} | "
                             f"{_fmt(c.q3)} | {_fmt(c.nc_fraction, 2)} | {_fmt(c.ks, 2)} | {_fmt(c.p, 3)} |")
    return lines


def write_plots(output: Path, groups: list[Group]) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    paper = any(g.rows and all(r.get("mode") == "paper" for r in g.rows) for g in groups)
    horizon = max([r.get("duration_requested_s") or 0 for g in groups for r in g.rows] + [1.0])
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5), sharey=True)
    for ax, from_entry in zip(axes, (False, True)):
        grid = np.linspace(0, horizon, 600)
        for g in groups:
            if g.rows:
                ax.step(grid, stats.ecdf(_times(g, from_entry), grid), where="post", label=g.label)
        if paper:
            ax.step(grid, stats.ecdf(stats.times_with_censoring(PAPER_TIMES), grid), where="post", color="black",
                    linestyle="--", linewidth=2, label="paper Table 5 (20 runs)")
        ax.set_xscale("symlog", linthresh=1.0)
        ax.set_xlim(0, horizon)
        ax.set_xlabel("time to first collision (s) from " + ("the obstacle's entry" if from_entry else "the start"))
        ax.grid(True, alpha=0.3)
    axes[0].set_ylabel("fraction of runs collided (NC = censored)")
    axes[0].legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    _save(fig, output / "cdf_time_to_first_collision.png")

    for column, ylabel, name in (("legs_per_minute", "legs per minute", "legs_per_minute.png"),
                                 ("min_clearance_m", "minimum clearance (m)", "min_clearance.png")):
        fig, ax = plt.subplots(figsize=(max(6, 1.2 * len(groups) + 2), 4.5))
        for i, g in enumerate(groups):
            values = [v for v in g.column(column) if v is not None]
            jitter = np.random.default_rng(i).uniform(-0.15, 0.15, len(values))
            ax.plot(i + jitter, values, "o", alpha=0.6)
            if values:
                ax.plot([i - 0.3, i + 0.3], [np.median(values)] * 2, color="black")
        ax.set_xticks(range(len(groups)), [g.label for g in groups], rotation=20, ha="right", fontsize=7)
        ax.set_ylabel(ylabel)
        ax.grid(True, axis="y", alpha=0.3)
        fig.tight_layout()
        _save(fig, output / name)
    plt.close("all")


def _save(fig, path: Path) -> None:
    atomic_write(path, lambda tmp: fig.savefig(tmp, format="png", dpi=110))


def write_report(name: str, trials: list[Trial], output: Path, wall_note: str = "") -> list[Group]:
    store = SweepStore(output)
    rows, groups = collect(trials, store)
    atomic_write_text(output / "results.csv", format_csv(rows))
    write_plots(output, groups)
    atomic_write_text(output / "report.md", format_markdown(name, groups, len(trials), wall_note))
    return groups
