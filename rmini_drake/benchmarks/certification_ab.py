"""Where the seed query's speed-up comes from: lazy certification vs serial vs parallel edges, one run.

    .venv/bin/python -m rmini_drake.benchmarks.certification_ab scenarios/seed_benchmark.yaml --planner RRTConnect

Plans the scenario's query with three variants taking turns query by query in one
process: this branch (screened edges, certified returned path, serial edges); every
edge certified with serial edge checks; every edge certified with one edge's samples
over all cores (the behaviour before this branch). `rmini bench --before` compares
the first and the last; this separates the two changes.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys

import numpy as np

from rmini_drake.planning.motion_planner import MotionPlanner, seed_ompl
from rmini_drake.planning.world import PlanningWorld
from rmini_drake.scenario.loader import build_planning_problem, load_scenario


def run(scenario_path: str, planner: str, queries: int, seed: int = 0) -> dict:
    scenario = load_scenario(scenario_path)
    seed_ompl(seed)
    problem = build_planning_problem(scenario)
    world = problem.world
    parallel = PlanningWorld(world.static_obstacles, world.moving_obstacles,
                             settings=dataclasses.replace(world.settings, parallel_edges=True))
    settings = scenario.planner_settings(planner)
    certified = dataclasses.replace(settings, screen_coarseness=1.0, screened_attempts=0)
    variants = {"lazy (this branch)": MotionPlanner(world, settings, problem.ik),
                "every edge certified, serial edges": MotionPlanner(world, certified, problem.ik),
                "every edge certified, parallel edges (before)": MotionPlanner(parallel, certified, problem.ik)}
    rows = {k: [] for k in variants}
    for _ in range(queries):
        for name, p in variants.items():
            rows[name].append(p.plan(problem.start_q, problem.goal))
    out = {}
    for name, results in rows.items():
        t = np.array([r.planning_time_s for r in results])
        out[name] = {"solved": sum(r.solved for r in results), "median_s": float(np.median(t)),
                     "p95_s": float(np.percentile(t, 95)),
                     "median_checks": float(np.median([r.collision_checks for r in results]))}
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario")
    parser.add_argument("--planner", default="RRTConnect")
    parser.add_argument("--queries", type=int, default=50)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    out = run(args.scenario, args.planner, args.queries, args.seed)
    lazy = out["lazy (this branch)"]
    for name, f in out.items():
        print(f"{args.planner} {name}: {f['solved']}/{args.queries} solved, median {1e3 * f['median_s']:.2f} ms "
              f"({f['median_s'] / lazy['median_s']:.2f}x lazy), p95 {1e3 * f['p95_s']:.2f} ms "
              f"({f['p95_s'] / lazy['p95_s']:.2f}x), median checks {f['median_checks']:.0f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
