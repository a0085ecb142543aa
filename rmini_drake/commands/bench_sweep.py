"""`rmini bench-sweep`: the speed-up of a sweep on 2 workers over 1 on this machine."""

from __future__ import annotations

import json
from pathlib import Path

from rmini_drake.errors import RminiUserError


def add_parser(subparsers):
    parser = subparsers.add_parser("bench-sweep", help="benchmark sweeps: speed-up of 2 Dask workers over 1")
    parser.add_argument("--scenario", type=Path, default=None, help="default scenarios/seed_dynamic_50.yaml")
    parser.add_argument("--trials", type=int, default=8, help="trials per case (default 8)")
    parser.add_argument("--duration", type=float, default=60.0, help="simulated seconds per trial (default 60)")
    parser.add_argument("--repeats", type=int, default=2, help="alternating 1- and 2-worker rounds (default 2)")
    parser.add_argument("--output", type=Path, default=Path("results/bench_sweep"))
    parser.set_defaults(func=run)


def run(args) -> int:
    from rmini_drake.atomic_files import atomic_write_text
    from rmini_drake.benchmarks.sweep_benchmark import format_report, run_sweep_benchmark

    if args.trials <= 0:
        raise RminiUserError(f"--trials must be positive, got {args.trials}")
    if args.repeats <= 0:
        raise RminiUserError(f"--repeats must be positive, got {args.repeats}")
    if not args.duration > 0:
        raise RminiUserError(f"--duration must be positive, got {args.duration}")
    scenario = args.scenario or Path("scenarios") / "seed_dynamic_50.yaml"  # from a checkout's root
    if not Path(scenario).is_file():
        raise RminiUserError(f"scenario not found: {scenario} (give one: rmini bench-sweep SCENARIO)")
    report = run_sweep_benchmark(scenario, trials=args.trials, duration_s=args.duration, repeats=args.repeats)
    text = format_report(report)
    atomic_write_text(args.output / "bench_sweep.json", json.dumps(report, indent=1) + "\n")
    atomic_write_text(args.output / "bench_sweep.md", text)
    print(text)
    print(f"wrote {args.output}/bench_sweep.json, bench_sweep.md")
    return 0
