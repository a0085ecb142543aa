"""`rmini experiment FILE`: the Table 5 experiment (scenarios x iterations) on the sweep engine."""

from __future__ import annotations

import dataclasses
from pathlib import Path

from rmini_drake.errors import RminiUserError


def add_parser(subparsers):
    parser = subparsers.add_parser("experiment", help="run the moving-obstacle experiment (the paper's Table 5)")
    parser.add_argument("experiment", type=Path, help="experiment YAML, e.g. scenarios/seed_table5.yaml")
    parser.add_argument("--output", type=Path, default=None, help="output folder (default results/<name>)")
    parser.add_argument("--iterations", type=int, default=None, help="override the file's iterations")
    parser.add_argument("--duration", type=float, default=None, help="override every run's duration (s)")
    parser.add_argument("--workers", type=int, default=None,
                        help="local worker processes (default: the file's workers)")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="run on a running Dask cluster instead, e.g. tcp://127.0.0.1:8786")
    parser.set_defaults(func=run)


def run(args) -> int:
    from rmini_drake.simulation.experiment import check_output_is_free, load_experiment, run_experiment

    spec, scenarios = load_experiment(args.experiment)
    for name in ("iterations", "workers"):
        value = getattr(args, name)
        if value is not None:
            if value <= 0:
                raise RminiUserError(f"--{name} must be positive, got {value}")
            spec = dataclasses.replace(spec, **{name: value})
    if args.duration is not None:
        if args.duration <= 0:
            raise RminiUserError(f"--duration must be positive, got {args.duration}")
        spec = dataclasses.replace(spec, duration_s=args.duration)
    output = args.output or Path("results") / (spec.name or args.experiment.stem)
    check_output_is_free(output)
    run_experiment(spec, scenarios, output, scheduler=args.scheduler)
    print((output / "table.md").read_text())
    print(f"wrote {output}/table.md, table.png, table5.md, table5.csv, experiment.json, report.md, results.csv "
          "and trials/")
    return 0
