"""Turning a goal (joints, or a pose in the paper's form) into a goal joint state.

A pose goal is solved with the Newton IK from the start joints and from a fixed set of
quasi-random seeds, so every IK branch is found; of the converged, in-limit,
collision-free solutions the one nearest the start (Euclidean in joint space) is used.
The seeds are fixed, so the choice is deterministic.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.math import RigidTransform

from rmini_drake.errors import RminiUserError
from rmini_drake.newton_ik import NewtonIk
from rmini_drake.planning.results import GOAL_IN_COLLISION, GOAL_UNREACHABLE
from rmini_drake.planning.world import PlanningWorld
from rmini_drake.poses import as_rigid_transform

GOAL_IK_TOLERANCE = 1e-6
NUM_BRANCH_SEEDS = 48


def _halton(count: int, dims: int) -> np.ndarray:
    primes = [2, 3, 5, 7, 11, 13][:dims]
    points = np.zeros((count, dims))
    for d, base in enumerate(primes):
        for i in range(count):
            f, r, n = 1.0, 0.0, i + 1
            while n > 0:
                f /= base
                r += f * (n % base)
                n //= base
            points[i, d] = r
    return points


@dataclass(frozen=True)
class GoalResolution:
    q: np.ndarray | None  # None when no usable solution exists
    reason: str  # "" when q is set, else GOAL_UNREACHABLE or GOAL_IN_COLLISION
    solutions_found: int


def is_pose_goal(goal) -> bool:
    return isinstance(goal, RigidTransform) or np.asarray(goal, dtype=object).reshape(-1).shape == (7,)


class GoalResolver:
    """Resolves pose goals to joints (nearest collision-free IK branch to the start)."""

    def __init__(self, ik: NewtonIk, world: PlanningWorld):
        self.ik = ik
        self.world = world
        lower, upper = ik.lower, ik.upper
        self._seeds = lower + _halton(NUM_BRANCH_SEEDS, 6) * (upper - lower)
        self._branches: dict[tuple, list[np.ndarray]] = {}  # pose -> IK solutions from the fixed seeds

    def _fixed_seed_solutions(self, goal) -> list[np.ndarray]:
        """IK solutions from the fixed seeds; the scene does not matter, so they are cached per pose."""
        key = tuple(np.round(as_rigid_transform(goal).GetAsMatrix4().ravel(), 12))
        if key not in self._branches:
            self._branches[key] = [r.q for r in self.ik.solve_all(goal, self._seeds, tolerance=GOAL_IK_TOLERANCE)]
        return self._branches[key]

    def resolve(self, goal, start_q: np.ndarray, obstacle_positions=None) -> GoalResolution:
        if not is_pose_goal(goal):
            q = np.asarray(goal, dtype=float).reshape(-1)
            if q.shape != (6,) or not np.all(np.isfinite(q)):
                raise RminiUserError(f"goal: expected 6 finite joint values or a 7-number pose, got {goal!r}")
            free = self.world.config_free(q, obstacle_positions)
            return GoalResolution(q if free else None, "" if free else GOAL_IN_COLLISION, 1)
        solutions = list(self._fixed_seed_solutions(goal))
        from_start = self.ik.solve(goal, np.asarray(start_q, dtype=float), tolerance=GOAL_IK_TOLERANCE)
        if from_start.converged and not any(np.max(np.abs(from_start.q - q)) < 1e-3 for q in solutions):
            solutions.append(from_start.q)
        if not solutions:
            return GoalResolution(None, GOAL_UNREACHABLE, 0)
        free = [q for q in solutions if self.world.config_free(q, obstacle_positions)]
        if not free:
            return GoalResolution(None, GOAL_IN_COLLISION, len(solutions))
        nearest = min(free, key=lambda q: float(np.linalg.norm(q - start_q)))
        return GoalResolution(nearest, "", len(solutions))
