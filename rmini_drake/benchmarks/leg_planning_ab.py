"""Leg planning before / after lazy certification, in one run, on a dynamic scenario's scene.

    .venv/bin/python -m rmini_drake.benchmarks.leg_planning_ab scenarios/seed_dynamic_50.yaml --legs 60

Plans the scenario's legs (initial -> goal and back, alternately) with each moving
obstacle frozen at a random snapshot along its x range (what paper mode's planner sees
at a leg start), twice per leg, one right after the other: with this branch's planner,
and as it was before lazy certification (every edge the planner looks at certified,
one edge's samples over all cores). Prints the medians, p95s and their ratios.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys

import numpy as np

from rmini_drake.planning.motion_planner import MotionPlanner, seed_ompl
from rmini_drake.planning.world import PlanningWorld
from rmini_drake.scenario.loader import build_planning_problem, load_scenario


def run(scenario_path: str, legs: int, seed: int = 0, x_range=(0.3, 1.7)) -> dict:
    scenario = load_scenario(scenario_path)
    seed_ompl(seed)
    problem = build_planning_problem(scenario)
    world = problem.world
    before_world = PlanningWorld(world.static_obstacles, world.moving_obstacles,
                                 settings=dataclasses.replace(world.settings, parallel_edges=True))
    settings = scenario.planner_settings()
    variants = {"after": MotionPlanner(world, settings, problem.ik),
                "before": MotionPlanner(before_world, dataclasses.replace(
                    settings, screen_coarseness=1.0, screened_attempts=0), problem.ik)}
    goal = variants["after"].resolve_goal(problem.goal, problem.start_q)[0].q
    rng = np.random.default_rng(seed)
    times = {k: [] for k in variants}
    solved = {k: 0 for k in variants}
    planned = 0
    while planned < legs:
        snapshot = [np.array([rng.uniform(*x_range), 0.0, o.shape.size[1] / 2 if o.shape.kind == "cylinder" else 0.5])
                    for o in world.moving_obstacles]
        a, b = (problem.start_q, goal) if planned % 2 == 0 else (goal, problem.start_q)
        if not (world.config_free(a, snapshot) and world.config_free(b, snapshot)):
            continue
        planned += 1
        for name, planner in variants.items():
            result = planner.plan(a, b, snapshot)
            times[name].append(result.planning_time_s)
            solved[name] += result.solved
    out = {"scenario": scenario.spec.name, "planner": settings.name, "legs": legs}
    for name in variants:
        t = np.array(times[name])
        out[name] = {"solved": solved[name], "median_s": float(np.median(t)), "p95_s": float(np.percentile(t, 95))}
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario")
    parser.add_argument("--legs", type=int, default=60)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    r = run(args.scenario, args.legs, args.seed)
    for name in ("after", "before"):
        f = r[name]
        print(f"{r['planner']} legs, {name}: {f['solved']}/{r['legs']} solved, median {1e3 * f['median_s']:.1f} ms, "
              f"p95 {1e3 * f['p95_s']:.1f} ms")
    print(f"ratio before/after: median {r['before']['median_s'] / r['after']['median_s']:.2f}x, "
          f"p95 {r['before']['p95_s'] / r['after']['p95_s']:.2f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
