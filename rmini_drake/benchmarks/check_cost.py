"""The floor under a certified query: what one Drake check costs, and what certifying a path takes.

    .venv/bin/python -m rmini_drake.benchmarks.check_cost scenarios/seed_benchmark.yaml

Plans the scenario's query `--queries` times (RRTConnect by default) and, on the returned
paths and on random configurations, measures (one run, this machine):

- one configuration check (`CheckConfigCollisionFree`: signed distances within the 2.5 cm
  margin) on configurations along the returned paths (free) and on random ones (colliding
  and free apart), and the part of it every query pays before any geometry is compared
  (setting the positions and evaluating the geometry poses);
- the certificate of each returned path as planned (samples at most 2 x margin of point
  motion apart, each keeping the margin: `verify_path`), in samples and milliseconds;
- the alternative certificate, by clearance balls: each sample's distance to everything it
  may touch (`CalcRobotClearance`) certifies the configurations whose points cannot have
  moved that far, with per-pair motion bounds (a link relative to another moves only with
  the joints between them; `link_displacement_bounds`); an edge is bisected until its ends'
  balls meet (Schwarzer, Saha and Latombe's adaptive check). Same guarantee as the sampled
  one: every configuration on the path is collision-free, every sample keeps the margin.

The point: how many milliseconds of a query are spent before the planner's own work, and
whether fewer, dearer queries (distances instead of yes/no) would pay. Writes check_cost.json.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from rmini_drake.planning.displacement_bound import link_displacement_bounds
from rmini_drake.planning.motion_planner import MotionPlanner, seed_ompl
from rmini_drake.planning.verification import verify_path
from rmini_drake.planning.world import PlanningWorld
from rmini_drake.robot_description import load_robot_description
from rmini_drake.scenario.loader import build_planning_problem, load_scenario


def _per_call_us(function, items) -> float:
    began = time.perf_counter()
    for item in items:
        function(item)
    return 1e6 * (time.perf_counter() - began) / max(1, len(items))


class ClearanceCertifier:
    """Certifies straight joint-space edges with clearance balls (see the module docstring)."""

    def __init__(self, world: PlanningWorld, influence_m: float = 0.3):
        self.world, self.influence_m = world, influence_m
        self.queries = 0
        description = load_robot_description()
        plant = world.plant
        n = plant.num_bodies()
        link_of = -np.ones(n, dtype=int)  # 0 the base, 1..6 the links, -1 not the arm
        for number, link in enumerate(description.links):
            link_of[int(plant.GetBodyByName(link.name, world.arm).index())] = number
        bounds = link_displacement_bounds(description)  # joint k + 1 -> link l + 1
        # pair_bounds[a * n + b] . |dq| bounds how far body b's points move relative to body a.
        pair = np.zeros((n, n, 6))
        for a in range(n):
            for b in range(n):
                la, lb = link_of[a], link_of[b]
                if la < 0 and lb < 0:
                    continue
                link = max(la, lb)
                # Against the environment an arm link's own motion counts (joints 1..link); between
                # two links only the joints between them move one relative to the other.
                first = 1 if min(la, lb) < 0 else min(la, lb) + 1
                for k in range(first, link + 1):
                    pair[a, b, k - 1] = bounds[k - 1, link - 1]
        self._pairs, self._bodies = pair.reshape(n * n, 6), n

    def _clearance(self, q_arm):
        """(pair keys, distance beyond each pair's padding) at q, nearest per pair."""
        self.queries += 1
        clearance = self.world.checker.CalcRobotClearance(self.world.full_configuration(q_arm), self.influence_m)
        distances = np.asarray(clearance.distances()).ravel()
        keys = np.array([int(r) * self._bodies + int(o) for r, o in
                         zip(clearance.robot_indices(), clearance.other_indices())], dtype=int)
        return keys, distances

    def edge_free(self, qa, qb) -> bool:
        qa, qb = np.asarray(qa, dtype=float), np.asarray(qb, dtype=float)
        margin = self.world.settings.margin
        far = self.influence_m - margin  # what a pair beyond the influence distance keeps at least
        ends = [self._clearance(qa), self._clearance(qb)]
        if any(len(d) and d.min() < 0 for _, d in ends):
            return False
        motion = self._pairs @ np.abs(qb - qa)  # per pair, over the whole edge
        stack = [(0.0, 1.0, ends[0], ends[1])]
        while stack:
            s0, s1, (k0, d0), (k1, d1) = stack.pop()
            # Ball radius per pair: its distance (padding subtracted) plus the margin, so that
            # everything between two samples keeps what the sampled certificate proves (>= 0).
            keys = np.union1d(k0, k1)
            r0, r1 = np.full(len(keys), far), np.full(len(keys), far)
            np.minimum.at(r0, np.searchsorted(keys, k0), d0)
            np.minimum.at(r1, np.searchsorted(keys, k1), d1)
            span = (s1 - s0) * motion
            if np.all(span[keys] <= r0 + r1 + 2 * margin) and span.max() <= 2 * (far + margin):
                continue
            middle = 0.5 * (s0 + s1)
            at_middle = self._clearance(qa + (qb - qa) * middle)
            if len(at_middle[1]) and at_middle[1].min() < 0:
                return False
            stack += [(s0, middle, (k0, d0), at_middle), (middle, s1, at_middle, (k1, d1))]
        return True

    def path_free(self, path) -> bool:
        return all(self.edge_free(a, b) for a, b in zip(path[:-1], path[1:]))


def run(scenario_path: str, planner: str = "RRTConnect", queries: int = 20, seed: int = 0,
        random_configurations: int = 1000) -> dict:
    scenario = load_scenario(scenario_path)
    seed_ompl(seed)
    problem = build_planning_problem(scenario, parallelism=False)
    world = problem.world
    motion_planner = MotionPlanner(world, scenario.planner_settings(planner), problem.ik)
    results = [motion_planner.plan(problem.start_q, problem.goal) for _ in range(queries)]
    paths = [r.path for r in results if r.solved]
    checker = world.checker
    along = [world.full_configuration(a + (b - a) * s) for p in paths for a, b in zip(p[:-1], p[1:])
             for s in np.linspace(0.0, 1.0, 20)]
    rng = np.random.default_rng(seed)
    lower = world.plant.GetPositionLowerLimits()[world.arm_indices]
    upper = world.plant.GetPositionUpperLimits()[world.arm_indices]
    random = [world.full_configuration(rng.uniform(lower, upper)) for _ in range(random_configurations)]
    verdicts = checker.CheckConfigsCollisionFree(random, parallelize=False)
    free = [q for q, ok in zip(random, verdicts) if ok]
    colliding = [q for q, ok in zip(random, verdicts) if not ok]
    port, context = world.plant.get_geometry_query_input_port(), checker.plant_context()

    def positions_only(q):
        checker.UpdatePositions(q)
        port.Eval(context)

    costs = {"check_along_paths_us": _per_call_us(checker.CheckConfigCollisionFree, along),
             "check_random_free_us": _per_call_us(checker.CheckConfigCollisionFree, free),
             "check_random_colliding_us": _per_call_us(checker.CheckConfigCollisionFree, colliding),
             "positions_and_poses_only_us": _per_call_us(positions_only, along)}
    sampled, sampled_ms = [], []
    for path in paths:
        began = time.perf_counter()
        ok, samples = verify_path(world, path)
        sampled_ms.append(1e3 * (time.perf_counter() - began))
        sampled.append(samples)
        assert ok
    certifier = ClearanceCertifier(world)
    balls, balls_ms, agreed = [], [], 0
    for path in paths:
        before, began = certifier.queries, time.perf_counter()
        agreed += certifier.path_free(path)
        balls_ms.append(1e3 * (time.perf_counter() - began))
        balls.append(certifier.queries - before)
    return {"scenario": scenario.spec.name, "planner": planner, "queries": queries, "solved": len(paths),
            "query_median_ms": float(1e3 * np.median([r.planning_time_s for r in results])),
            "random_free_share": len(free) / max(1, len(random)), **costs,
            "sampled_certificate": {"median_samples": float(np.median(sampled)),
                                    "median_ms": float(np.median(sampled_ms))},
            "clearance_ball_certificate": {"influence_m": certifier.influence_m,
                                           "median_queries": float(np.median(balls)),
                                           "median_ms": float(np.median(balls_ms)),
                                           "paths_certified": agreed}}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario")
    parser.add_argument("--planner", default="RRTConnect")
    parser.add_argument("--queries", type=int, default=20)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--output", default="results/check_cost")
    args = parser.parse_args(argv)
    out = run(args.scenario, args.planner, args.queries, args.seed)
    sampled, balls = out["sampled_certificate"], out["clearance_ball_certificate"]
    print(f"{out['scenario']}, {out['planner']}: {out['solved']}/{out['queries']} solved, "
          f"query median {out['query_median_ms']:.2f} ms")
    print(f"one check: {out['check_along_paths_us']:.1f} us on the returned paths (free), "
          f"{out['check_random_free_us']:.1f} us free / {out['check_random_colliding_us']:.1f} us colliding "
          f"at random ({100 * out['random_free_share']:.0f} % free); positions and geometry poses alone "
          f"{out['positions_and_poses_only_us']:.1f} us")
    print(f"certifying a returned path: sampled {sampled['median_samples']:.0f} samples, "
          f"{sampled['median_ms']:.2f} ms; clearance balls {balls['median_queries']:.0f} distance queries, "
          f"{balls['median_ms']:.2f} ms ({balls['paths_certified']}/{out['solved']} certified)")
    output = Path(args.output)
    output.mkdir(parents=True, exist_ok=True)
    (output / "check_cost.json").write_text(json.dumps(out, indent=2))
    print(f"wrote {output / 'check_cost.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
