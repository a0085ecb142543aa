"""`rmini compare DIR [DIR ...]`: the summaries of finished runs side by side."""

from __future__ import annotations

import json
from pathlib import Path

from rmini_drake.errors import RminiUserError

ROWS = [  # (label, summary key, format)
    ("mode", "mode", "{}"),
    ("planner", "planner", "{}"),
    ("simulated (s)", "duration_run_s", "{:.1f}"),
    ("collided", "collided", "{}"),
    ("first contact at (s)", "time_to_first_collision_s", "{:.2f}"),
    ("why", "collision_cause", "{}"),
    ("warning (s)", "collision_warning_s", "{:.2f}"),  # since the obstacle appeared or last turned
    ("min clearance (m)", "min_clearance_m", "{:.3f}"),
    ("time below 2 cm (s)", "time_below_2cm_s", "{:.2f}"),
    ("legs completed", "legs_completed", "{}"),
    ("legs/min", "legs_per_minute", "{:.1f}"),
    ("time stopped (s)", "time_stopped_s", "{:.1f}"),
    ("replans / stops / retreats", None, None),
    ("re-check p95 (ms)", "recheck_latency_p95_s", "ms"),
    ("replan p95 (ms)", "replan_latency_p95_s", "ms"),
    ("mode compute share", "mode_compute_share", "{:.2f}"),
    ("real-time factor", "real_time_factor", "{:.1f}x"),
]


def add_parser(subparsers):
    parser = subparsers.add_parser("compare", help="print the summaries of finished runs side by side")
    parser.add_argument("runs", type=Path, nargs="+", help="run output folders (each with summary.json)")
    parser.set_defaults(func=run)


def _cell(summary: dict, key, fmt) -> str:
    if key is None:
        return f"{summary.get('replans', 0)} / {summary.get('stops', 0)} / {summary.get('retreats', 0)}"
    value = summary.get(key)
    if value is None:
        return "-"
    if fmt == "ms":
        return f"{1e3 * value:.1f}"
    return fmt.format(value)


def format_table(summaries: list[tuple[Path, dict]]) -> str:
    header = "| | " + " | ".join(str(path) for path, _ in summaries) + " |"
    lines = [header, "|---|" + "---|" * len(summaries)]
    for label, key, fmt in ROWS:
        lines.append(f"| {label} | " + " | ".join(_cell(s, key, fmt) for _, s in summaries) + " |")
    return "\n".join(lines)


def run(args) -> int:
    summaries = []
    for folder in args.runs:
        path = folder / "summary.json"
        if not path.is_file():
            raise RminiUserError(f"{folder}: no summary.json (is it a finished `rmini run` output folder?)")
        try:
            summaries.append((folder, json.loads(path.read_text())))
        except json.JSONDecodeError as error:
            raise RminiUserError(f"{path}: not valid JSON ({error.msg}, line {error.lineno})") from None
    print(format_table(summaries))
    for folder, _ in summaries:
        replay = folder / "replay.html"
        if replay.is_file():
            print(f"replay: {replay} (open in a browser)")
    return 0
