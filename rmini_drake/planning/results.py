"""What a planning query returns, and why it failed when it did."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

# Failure reasons (PlanResult.reason when solved is False).
START_IN_COLLISION = "start in collision"
GOAL_IN_COLLISION = "goal in collision"
GOAL_UNREACHABLE = "goal unreachable"
START_OUTSIDE_LIMITS = "start outside joint limits"
TIMEOUT = "timeout"
VERIFICATION_FAILED = "path failed dense re-verification"
SOLVED = "solved"


@dataclass
class PlanResult:
    """The outcome of one query.

    path: joint waypoints (k x 6), start first and goal last, every segment re-verified
    at the verification resolution; empty when not solved.
    planning_time_s: wall time of the whole query (goal IK, planning, simplification,
    dense re-verification).
    collision_checks: configurations checked (edge checks count their samples).
    """

    solved: bool
    reason: str
    planner: str
    path: np.ndarray = field(default_factory=lambda: np.zeros((0, 6)))
    planning_time_s: float = 0.0
    collision_checks: int = 0
    verification_time_s: float = 0.0
    simplified: bool = False
    attempts: int = 1

    @property
    def path_length_rad(self) -> float:
        """Euclidean joint-space length of the path."""
        if len(self.path) < 2:
            return 0.0
        return float(np.sum(np.linalg.norm(np.diff(self.path, axis=0), axis=1)))

    @property
    def waypoints(self) -> int:
        return len(self.path)
