"""timeseries.csv and joints.png from a finished run's loggers."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np


def _log(sim, context, key):
    log = sim.loggers[key].FindLog(context)
    return log.sample_times(), log.data()


def collect_timeseries(sim, context, until_s: float) -> tuple[list[str], np.ndarray]:
    """Header and rows (one per logged sample up to `until_s`)."""
    times, command = _log(sim, context, "command")
    _, measured = _log(sim, context, "measured")
    _, clearance = _log(sim, context, "clearance")
    header = ["time_s", *[f"q_cmd_{i}" for i in range(1, 7)], *[f"q_meas_{i}" for i in range(1, 7)]]
    columns = [times[None, :], command, measured]
    for name in sim.obstacle_names:
        _, state = _log(sim, context, f"obstacle:{name}")
        header += [f"{name}_x", f"{name}_y", f"{name}_z", f"{name}_present"]
        columns.append(state[[0, 1, 2, 6], :])
    header += ["clearance_min_m", *[f"clearance_{name}_m" for name in sim.monitor_names]]
    columns.append(clearance)
    n = min(c.shape[1] for c in columns)
    rows = np.vstack([c[:, :n] for c in columns]).T
    return header, rows[rows[:, 0] <= until_s + 1e-9]


def write_timeseries(sim, context, path: Path, until_s: float) -> None:
    header, rows = collect_timeseries(sim, context, until_s)
    with path.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(header)
        for row in rows:
            writer.writerow(["" if not np.isfinite(v) else f"{v:.6g}" for v in row])


# Reaction kinds (the predictive planner's events) marked on joints.png: kinds -> (colour, legend).
REACTION_MARKS = {("replan",): ("tab:purple", "replan"),
                  ("stop", "unsafe_stop", "late_stop"): ("tab:red", "stop"),
                  ("retreat", "unsafe_retreat"): ("tab:green", "retreat")}


def planner_events(sim) -> list | None:
    """The predictive planner's decisions as (time, kind, detail), or None for a planner that keeps none."""
    metrics = getattr(sim.planner, "metrics", None)
    return None if metrics is None else list(metrics.events)


def write_events(sim, path: Path) -> None:
    """events.json: each decision of the predictive planner with its time and reason (nothing
    for a planner that keeps none)."""
    events = planner_events(sim)
    if events is not None:
        path.write_text(json.dumps([{"time_s": round(float(when), 4), "kind": kind, "detail": detail}
                                    for when, kind, detail in events], indent=1) + "\n")


def write_joint_plot(sim, context, path: Path, until_s: float, summary) -> None:
    """Joints over time (commanded and measured), obstacle presence and proximity shaded (Fig. 9)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    header, rows = collect_timeseries(sim, context, until_s)
    t = rows[:, 0]
    reactions = planner_events(sim) or []
    fig, axes = plt.subplots(6, 1, figsize=(11, 10), sharex=True)
    clearance = rows[:, header.index("clearance_min_m")]
    near = np.isfinite(clearance) & (clearance < 0.15)
    present = np.zeros(len(t), dtype=bool)
    for name in sim.obstacle_names:
        present |= rows[:, header.index(f"{name}_present")] > 0.5
    for i, ax in enumerate(axes):
        ax.plot(t, rows[:, 1 + i], color="tab:blue", lw=1.0, label="commanded")
        ax.plot(t, rows[:, 7 + i], color="tab:orange", lw=0.8, ls="--", label="measured")
        ax.set_ylabel(f"joint {i + 1} [rad]")
        ax.fill_between(t, 0, 1, where=present, transform=ax.get_xaxis_transform(), color="0.85", lw=0,
                        label="obstacle present")
        ax.fill_between(t, 0, 1, where=near, transform=ax.get_xaxis_transform(), color="gold", alpha=0.5, lw=0,
                        label="obstacle within 0.15 m")
        if summary.collided:
            ax.axvline(summary.time_to_first_collision_s, color="crimson", lw=1.5, label="first collision")
        for kind, (colour, label) in REACTION_MARKS.items():
            times = [e[0] for e in reactions if e[1] in kind and e[0] <= until_s]
            for k, when in enumerate(times):
                ax.axvline(when, color=colour, lw=0.7, alpha=0.8, label=label if k == 0 else None)
    axes[0].legend(loc="upper right", fontsize=7, ncol=8)
    axes[-1].set_xlabel("time [s]")
    outcome = (f"first collision at {summary.time_to_first_collision_s:.2f} s" if summary.collided
               else "no collision")
    fig.suptitle(f"{summary.scenario}: {summary.mode} mode, speed {summary.speed_scaling:g}, seed {summary.seed}: "
                 f"{outcome}")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
