"""`rmini bench SCENARIO`: the planner benchmark (Fig. 5), optionally against mplib."""

from __future__ import annotations

import math
from pathlib import Path

from rmini_drake.benchmarks.planner_benchmark import DEFAULT_PLANNERS, run_planner_benchmark, write_report
from rmini_drake.errors import RminiUserError
from rmini_drake.planning.motion_planner import PLANNER_NAMES, check_planner_name
from rmini_drake.scenario.loader import build_planning_problem, load_scenario


def add_parser(subparsers):
    parser = subparsers.add_parser("bench", help="benchmark planners on a scenario (the paper's Fig. 5)")
    parser.add_argument("scenario", type=Path, help="scenario YAML, e.g. scenarios/seed_benchmark.yaml")
    parser.add_argument("--planners", default=",".join(DEFAULT_PLANNERS),
                        help=f"comma-separated planner names (default {','.join(DEFAULT_PLANNERS)}; "
                             f"available: {', '.join(PLANNER_NAMES)})")
    parser.add_argument("--queries", type=int, default=50, help="queries per planner (default 50)")
    parser.add_argument("--time-limit", type=float, default=None,
                        help="seconds per query (default: the scenario's planner.time_limit_s)")
    parser.add_argument("--seed", type=int, default=None, help="OMPL seed (default: the scenario's)")
    parser.add_argument("--output", type=Path, default=Path("results/bench"),
                        help="output folder (default results/bench)")
    parser.add_argument("--peer", choices=["mplib"], default=None,
                        help="also plan the same queries with a peer library, at each of its settings "
                             "(needs `make peer-env`)")
    parser.add_argument("--before", action="store_true",
                        help="also plan each query with the planner as it was before lazy certification "
                             "(every edge certified), in the same run, and report the ratios")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.set_defaults(func=run)


def run(args) -> int:
    planners = [name.strip() for name in args.planners.split(",") if name.strip()]
    if not planners:
        raise RminiUserError("--planners: give at least one planner name")
    for name in planners:
        check_planner_name(name)
    if args.queries <= 0:
        raise RminiUserError(f"--queries must be positive, got {args.queries}")
    scenario = load_scenario(args.scenario)
    time_limit = scenario.spec.planner.time_limit_s if args.time_limit is None else args.time_limit
    if not (math.isfinite(time_limit) and time_limit > 0):
        raise RminiUserError(f"--time-limit must be a positive number of seconds, got {time_limit}")
    seed = scenario.spec.planner.seed if args.seed is None else args.seed
    report = run_planner_benchmark(scenario, planners, args.queries, time_limit, seed,
                                   progress=not args.no_progress, before=args.before)
    if args.peer == "mplib":
        from rmini_drake.benchmarks.mplib_peer import run_mplib_peer_settings
        from rmini_drake.planning.motion_planner import MotionPlanner
        problem = build_planning_problem(scenario)
        ours = MotionPlanner(problem.world, scenario.planner_settings("RRTConnect", time_limit), problem.ik)
        report.peer = run_mplib_peer_settings(problem, "RRTConnect", args.queries, time_limit, seed,
                                              plan_ours=lambda: ours.plan(problem.start_q, problem.goal))
    summary = write_report(report, args.output)
    print(summary.read_text())
    print(f"wrote {args.output}/bench.csv, bench.json, bench.png and {summary}")
    return 0
