"""True clearance of the straight crossing between the cycle poses, as a grid of (time ×
fraction along the crossing), for telling a contact no reaction could avoid from the mode's own.

    .venv/bin/python tools/crossing_grid.py SCENARIO T0 T1 [--step 0.05] [--fractions 21]

Each row is a time from T0 to T1 (s), each column a pose on the straight joint line from the
start pose (0) to the goal pose (1); each cell the least true distance (cm, the monitor's
Drake query) from the arm at that pose to any obstacle present at that time, 999 where none
is. A run's timeseries.csv gives where the arm was on the line (q_cmd against the two poses),
so the grid shows which way out, if any, the arm could still reach (r8_01: the box covers
40-75 % of the crossing from 3.9 s, the arm at 77 % and moving into it when it was first
measured). It is an analysis, not a test: nothing here asserts.
"""

from __future__ import annotations

import argparse

import numpy as np

from rmini_drake.scenario.loader import build_planning_problem, load_scenario
from rmini_drake.systems.collision_monitor import ObstacleDistances


def clearance_grid(scenario_path: str, t0: float, t1: float, *, step_s: float = 0.05,
                   fractions: int = 21) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(times, fractions, clearances in m: rows times, columns fractions; inf where no
    obstacle is present)."""
    loaded = load_scenario(scenario_path)
    problem = build_planning_problem(loaded, parallelism=False)
    distances = ObstacleDistances(problem.world, 0.5)
    times = np.arange(t0, t1 + 1e-9, step_s)
    along = np.linspace(0.0, 1.0, fractions)
    crossing = [problem.start_q + f * (problem.goal_q - problem.start_q) for f in along]
    grid = np.full((len(times), len(along)), np.inf)
    for i, t in enumerate(times):
        samples = [o.motion.sample(t) for o in loaded.moving_obstacles]
        present = np.array([s.present for s in samples])
        if not present.any():
            continue
        placed = [s.position if s.present else None for s in samples]
        for j, q in enumerate(crossing):
            grid[i, j] = float(np.min(distances.distances(q, placed)[present]))
    return times, along, grid


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario")
    parser.add_argument("t0", type=float)
    parser.add_argument("t1", type=float)
    parser.add_argument("--step", type=float, default=0.05, help="time step (s)")
    parser.add_argument("--fractions", type=int, default=21, help="poses along the crossing")
    args = parser.parse_args()
    times, along, grid = clearance_grid(args.scenario, args.t0, args.t1, step_s=args.step,
                                        fractions=args.fractions)
    print("t (s) \\ f " + " ".join(f"{f:5.2f}" for f in along))
    for t, row in zip(times, grid):
        print(f"{t:9.2f} " + " ".join("  999" if not np.isfinite(c) else f"{100 * c:5.1f}" for c in row))


if __name__ == "__main__":
    main()
