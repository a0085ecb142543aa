"""The floor under each planner's query: what its edges and its certificate cost at the least.

    .venv/bin/python -m rmini_drake.benchmarks.planner_floor scenarios/seed_benchmark.yaml

OMPL's Python bindings call one Python function per edge a planner looks at
(`DrakeMotionValidator.checkMotion`), and every edge needs at least one Drake query (its
new end). A returned path needs its certificate: samples at most 2 x margin of point
motion apart, each a Drake query. So a query costs at least

    (edges + states) x (one OMPL call into Python + one Drake check)
        + the certificate's samples beyond each edge's end x one Drake check

whatever the screening, probing or caching. This benchmark measures, in one run:

- per planner, over `--queries` plans of the scenario's query: the median time, the
  edges OMPL proposed (checkMotion calls), the states it asked about on their own
  (isValid calls: PRM samples its roadmap's states so), and the returned path's
  certificate samples;
- one Drake check (`CheckConfigCollisionFree` on configurations along the returned paths,
  all free: the cheapest kind);
- one OMPL edge with its Python call and no collision work: the same planner (RRT) over
  the same joint space, its validator a Python function that converts both states as
  ours does and answers from a slab in joint space (blocking the straight line from start
  to goal, so the tree must grow round it);

The two unit costs are measured after each planner's queries and the cheapest of each is
used (the machine's speed drifts within a run; a floor takes its fastest moment). It
prints each planner's floor beside its target (issue 10). A floor above the target
says the target cannot be met with per-edge Python callbacks and Drake's queries, however
the search is tuned. Writes planner_floor.json.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np
from ompl import base as ob
from ompl import geometric as og

from rmini_drake.atomic_files import atomic_write_text
from rmini_drake.planning import joint_space
from rmini_drake.planning.joint_space import JointSpacePlanner, PlannerSettings
from rmini_drake.planning.motion_planner import MotionPlanner, seed_ompl
from rmini_drake.scenario.loader import build_planning_problem, load_scenario

# Issue 10's median targets on the seed query (ms).
TARGET_MEDIAN_MS = {"RRTConnect": 2.0, "RRT": 15.0, "PRM": 5.0}


class _CountingCallbacks:
    """Counts OMPL's calls into the planner's Python validators (edges, and states sampled by
    PRM's roadmap), for one `with` block."""

    def __init__(self):
        self.edges = self.states = 0
        self._check_motion = joint_space.DrakeMotionValidator.checkMotion
        self._is_valid = joint_space.DrakeValidityChecker.isValid

    def __enter__(self):
        check_motion, is_valid, counter = self._check_motion, self._is_valid, self

        def counted_edge(validator, s1, s2):
            counter.edges += 1
            return check_motion(validator, s1, s2)

        def counted_state(checker, state):
            counter.states += 1
            return is_valid(checker, state)

        joint_space.DrakeMotionValidator.checkMotion = counted_edge
        joint_space.DrakeValidityChecker.isValid = counted_state
        return self

    def __exit__(self, *exc):
        joint_space.DrakeMotionValidator.checkMotion = self._check_motion
        joint_space.DrakeValidityChecker.isValid = self._is_valid


class _SlabValidator(ob.MotionValidator):
    """An edge is valid unless its end lies in a slab across joint 1 with one opening: no collision work."""

    def __init__(self, si, centre: float, opening_from: float):
        super().__init__(si)
        self.calls, self._centre, self._opening_from = 0, centre, opening_from

    def checkMotion(self, s1, s2) -> bool:
        self.calls += 1
        _, b = joint_space._to_array(s1, 6), joint_space._to_array(s2, 6)  # as DrakeMotionValidator does
        return not (abs(b[0] - self._centre) < 0.2 and b[1] < self._opening_from)


class _AlwaysValid(ob.StateValidityChecker):
    def isValid(self, state) -> bool:
        return True


def ompl_edge_cost_us(world, start, goal, *, queries: int = 10) -> tuple[float, float]:
    """(microseconds per edge, edges per query) for RRT with a Python validator doing no collision work,
    over the joint space our planners use (a JointSpacePlanner's, its validators swapped out)."""
    host = JointSpacePlanner(world, PlannerSettings(name="RRT"))
    si, lower, upper = host.si, host.lower, host.upper
    validator = _SlabValidator(si, 0.5 * (start[0] + goal[0]),
                               opening_from=0.5 * (lower[1] + upper[1]) + 0.3 * (upper[1] - lower[1]))
    always_valid = _AlwaysValid(si)  # (kept referenced while OMPL holds it)
    si.setStateValidityChecker(always_valid)
    si.setMotionValidator(validator)
    si.setup()

    total_s, calls = 0.0, 0
    for _ in range(queries):
        pdef = ob.ProblemDefinition(si)
        pdef.setStartAndGoalStates(host.state(start), host.state(goal))
        planner = og.RRT(si)
        planner.setProblemDefinition(pdef)
        planner.setup()
        before = validator.calls
        began = time.perf_counter()
        planner.solve(ob.plannerOrTerminationCondition(ob.timedPlannerTerminationCondition(10.0),
                                                       ob.exactSolnPlannerTerminationCondition(pdef)))
        total_s += time.perf_counter() - began
        calls += validator.calls - before
    return 1e6 * total_s / max(1, calls), calls / queries


def run(scenario_path: str, planners=("RRTConnect", "RRT", "PRM"), queries: int = 20, seed: int = 0) -> dict:
    scenario = load_scenario(scenario_path)
    seed_ompl(seed)
    problem = build_planning_problem(scenario, parallelism=False)
    world = problem.world
    checker = world.checker
    rows, along, unit_costs = {}, [], []

    def measure_unit_costs():
        configurations = along or [world.full_configuration(problem.start_q)] * 100  # (nothing solved yet)
        began = time.perf_counter()
        for q in configurations:
            checker.CheckConfigCollisionFree(q)
        check_us = 1e6 * (time.perf_counter() - began) / len(configurations)
        edge_us, synthetic_edges = ompl_edge_cost_us(world, problem.start_q, problem.goal_q, queries=5)
        unit_costs.append((check_us, edge_us, synthetic_edges))

    for name in planners:
        motion_planner = MotionPlanner(world, scenario.planner_settings(name), problem.ik)
        times, edges, states, certificate = [], [], [], []
        for _ in range(queries):
            with _CountingCallbacks() as counter:
                result = motion_planner.plan(problem.start_q, problem.goal)
            if not result.solved:
                continue
            times.append(1e3 * result.planning_time_s)
            edges.append(counter.edges)
            states.append(counter.states)
            path = result.path
            # Certified samples of the returned path beyond each edge's end (counted with the edge).
            certificate.append(sum(world.edge_samples(a, b) - 1 for a, b in zip(path[:-1], path[1:])))
            along += [world.full_configuration(a + (b - a) * s) for a, b in zip(path[:-1], path[1:])
                      for s in (0.25, 0.5, 0.75)]
        rows[name] = {"solved": len(times), "queries": queries, "median_ms": float(np.median(times)) if times else None,
                      "edges": np.asarray(edges), "states": np.asarray(states),
                      "certificate_samples": np.asarray(certificate)}
        # After each planner's queries: this shared machine's speed drifts within a run, and
        # the cheapest of the measurements is the one a floor may use.
        measure_unit_costs()
    check_us = min(c for c, _, _ in unit_costs)
    edge_us = min(e for _, e, _ in unit_costs)
    out = {"scenario": scenario.spec.name, "queries": queries, "one_check_us": check_us,
           "one_ompl_edge_with_python_call_us": edge_us,
           "synthetic_edges_per_query": float(np.median([n for _, _, n in unit_costs])),
           "unit_cost_measurements_us": [[c, e] for c, e, _ in unit_costs], "planners": {}}
    for name, row in rows.items():
        if not row["solved"]:
            out["planners"][name] = {"solved": 0, "queries": row["queries"], "median_ms": None, "floor_median_ms": None,
                                     "target_median_ms": TARGET_MEDIAN_MS.get(name), "floor_over_target": None}
            continue
        calls = row["edges"] + row["states"]
        floors = 1e-3 * (calls * (edge_us + check_us) + row["certificate_samples"] * check_us)
        target = TARGET_MEDIAN_MS.get(name)
        out["planners"][name] = {
            "solved": row["solved"], "queries": row["queries"], "median_ms": row["median_ms"],
            "median_edges": float(np.median(row["edges"])), "median_states": float(np.median(row["states"])),
            "median_certificate_samples": float(np.median(row["certificate_samples"])),
            "floor_median_ms": float(np.median(floors)), "target_median_ms": target,
            "floor_over_target": float(np.median(floors) / target) if target else None}
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario")
    parser.add_argument("--planners", default="RRTConnect,RRT,PRM")
    parser.add_argument("--queries", type=int, default=20)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--output", default="results/planner_floor")
    args = parser.parse_args(argv)
    out = run(args.scenario, tuple(args.planners.split(",")), args.queries, args.seed)
    print(f"{out['scenario']}, {out['queries']} queries per planner, this machine, one run")
    print(f"one Drake check {out['one_check_us']:.1f} us (free configurations on the returned paths); "
          f"one OMPL edge with its Python call and no collision work {out['one_ompl_edge_with_python_call_us']:.1f} us "
          f"(the cheapest of {len(out['unit_cost_measurements_us'])} measurements in the run: "
          + ", ".join(f"{c:.0f}/{e:.0f}" for c, e in out["unit_cost_measurements_us"]) + " us)")
    print("| planner | solved | median ms | median edges | median states | certificate samples | floor ms | "
          "target ms | floor / target |")
    print("|---|---|---|---|---|---|---|---|---|")
    for name, p in out["planners"].items():
        if not p["solved"]:
            print(f"| {name} | 0/{p['queries']} | - | - | - | - | - | - | - |")
            continue
        ratio = f"{p['floor_over_target']:.2f}" if p["floor_over_target"] is not None else "-"
        target = f"{p['target_median_ms']:.0f}" if p["target_median_ms"] is not None else "-"
        print(f"| {name} | {p['solved']}/{p['queries']} | {p['median_ms']:.2f} | {p['median_edges']:.0f} | "
              f"{p['median_states']:.0f} | "
              f"{p['median_certificate_samples']:.0f} | {p['floor_median_ms']:.2f} | {target} | {ratio} |")
    output = Path(args.output)
    output.mkdir(parents=True, exist_ok=True)
    atomic_write_text(output / "planner_floor.json", json.dumps(out, indent=2))
    print(f"wrote {output / 'planner_floor.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
