"""`rmini bench-sim SCENARIO`: real-time factor of a run and where its wall time goes."""

from __future__ import annotations

from pathlib import Path

from rmini_drake.errors import RminiUserError


def add_parser(subparsers):
    parser = subparsers.add_parser("bench-sim", help="benchmark a simulation run: real-time factor and breakdown")
    parser.add_argument("scenario", type=Path)
    parser.add_argument("--duration", type=float, default=None, help="simulated seconds (default: the scenario's)")
    parser.add_argument("--seed", type=int, default=None)
    parser.add_argument("--stop-on-collision", action="store_true",
                        help="end at first contact as the scenario says (default: run the full duration)")
    parser.add_argument("--output", type=Path, default=Path("results/bench_sim"))
    parser.set_defaults(func=run)


def run(args) -> int:
    from rmini_drake.benchmarks.sim_benchmark import format_report, run_sim_benchmark
    from rmini_drake.commands.run import shortcut_overrides
    from rmini_drake.scenario.loader import load_scenario

    scenario = load_scenario(args.scenario, overrides=shortcut_overrides(duration=args.duration, seed=args.seed))
    if not scenario.spec.moving_obstacles and not scenario.spec.static_obstacles:
        raise RminiUserError(f"{args.scenario}: nothing to benchmark (no obstacles)")
    seed = scenario.spec.planner.seed
    report = run_sim_benchmark(scenario, seed, args.stop_on_collision, args.output)
    print(format_report(report))
    print(f"wrote {args.output}/bench_sim.json")
    return 0
