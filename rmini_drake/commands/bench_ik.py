"""`rmini bench-ik`: Newton IK vs Drake's InverseKinematics, figures printed and written."""

from __future__ import annotations

from pathlib import Path

from rmini_drake.benchmarks.ik_benchmark import format_report, run_ik_benchmark, write_report
from rmini_drake.errors import RminiUserError


def add_parser(subparsers):
    parser = subparsers.add_parser(
        "bench-ik", help="benchmark the Newton IK against Drake's optimisation-based IK")
    parser.add_argument("--targets", type=int, default=1000, help="random reachable targets (default 1000)")
    parser.add_argument("--optimisation-targets", type=int, default=200,
                        help="how many of them Drake's InverseKinematics solves (default 200)")
    parser.add_argument("--rounds", type=int, default=3, help="alternating timing rounds (default 3)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--output", type=Path, default=Path("results/bench_ik"),
                        help="folder for ik_bench.json and ik_bench.txt (default results/bench_ik)")
    parser.set_defaults(func=run)


def run(args) -> int:
    for name in ("targets", "optimisation_targets", "rounds"):
        if getattr(args, name) <= 0:
            raise RminiUserError(f"--{name.replace('_', '-')} must be positive, got {getattr(args, name)}")
    report = run_ik_benchmark(args.targets, args.optimisation_targets, args.rounds, args.seed)
    print(format_report(report))
    path = write_report(report, args.output)
    print(f"wrote {path}")
    return 0
