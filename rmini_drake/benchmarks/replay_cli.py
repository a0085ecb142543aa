"""What the benchmarks that record one predictive run and replay its decisions share: the run, the command line."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from rmini_drake.atomic_files import atomic_write_text
from rmini_drake.scenario.loader import load_scenario
from rmini_drake.scenario.overlay import parse_assignments
from rmini_drake.simulation import runner


def build_predictive_run(scenario_path: str, overrides: dict, *, duration: float | None, seed: int):
    """The scenario built for a predictive run with measured latency (no replay page), and the
    overrides that made it: (runner's built diagram, overrides)."""
    overrides = dict(overrides, **{"planning.mode": "predictive", "planning.latency": "measured",
                                   "output.replay": False})
    if duration is not None:
        overrides["duration_s"] = duration
    scenario = load_scenario(scenario_path, overrides=overrides)
    return runner.build(scenario, seed=seed, meshcat=None, hardware=False, realtime_rate=0.0), overrides


def replay_main(argv, *, doc: str, run, report, default_output: str, json_name: str, default_seed: int) -> int:
    """Parses `SCENARIO [--duration] [--seed] [--set K=V]... [--output DIR]`, runs `run`, prints
    `report`'s text and writes it (summary.md) beside the figures (json_name) in the output folder."""
    parser = argparse.ArgumentParser(description=doc.splitlines()[0])
    parser.add_argument("scenario")
    parser.add_argument("--duration", type=float, default=None, help="simulated seconds (default: the scenario's)")
    parser.add_argument("--seed", type=int, default=default_seed)
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument("--output", type=Path, default=Path(default_output))
    args = parser.parse_args(argv)
    out = run(args.scenario, parse_assignments(args.set), duration=args.duration, seed=args.seed)
    text = report(out)
    print(text)
    args.output.mkdir(parents=True, exist_ok=True)
    atomic_write_text(args.output / json_name, json.dumps(out, indent=2, default=str))
    atomic_write_text(args.output / "summary.md", text + "\n")
    print(f"results: {args.output}/{json_name}, summary.md")
    return 0
