"""The model facts of docs/DESIGN.md §2, computed on the generated model (not asserted from data).

- the Jacobian has rank 6 at random configurations (the standard-DH reading has rank 5);
- joint axes 4, 5 and 6 meet in one point (a Pieper wrist);
- both eq. 4.1 poses are reachable, with the tool frame = DH frame 6.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rmini_drake.arm_model import ArmKinematics
from rmini_drake.newton_ik import IkResult, NewtonIk
from rmini_drake.paper import EQ41_GOAL_POSE, EQ41_INITIAL_POSE

WRIST_LINKS = ("r_mini_link4", "r_mini_link5", "r_mini_link6")


@dataclass(frozen=True)
class RankReport:
    samples: int
    min_rank: int
    smallest_singular_value: float  # the smallest over all samples


def jacobian_rank_report(kinematics: ArmKinematics, samples: int = 200, seed: int = 0) -> RankReport:
    """Jacobian rank at random configurations inside the joint limits."""
    rng = np.random.default_rng(seed)
    ranks, smallest = [], np.inf
    for _ in range(samples):
        jacobian = kinematics.tool_jacobian(rng.uniform(kinematics.lower, kinematics.upper))
        singular_values = np.linalg.svd(jacobian, compute_uv=False)
        ranks.append(int(np.sum(singular_values > 1e-9)))
        smallest = min(smallest, float(singular_values[-1]))
    return RankReport(samples, min(ranks), smallest)


def wrist_axes_miss_distance(kinematics: ArmKinematics, q) -> tuple[np.ndarray, float]:
    """The point closest to joint axes 4, 5, 6 (least squares) and the largest axis-to-point distance."""
    plant, context = kinematics.plant, kinematics.context
    plant.SetPositions(context, np.asarray(q, dtype=float))
    lines = []
    for name in WRIST_LINKS:
        pose = plant.GetBodyByName(name, kinematics.instance).EvalPoseInWorld(context)
        lines.append((pose.translation(), pose.rotation().matrix()[:, 2]))
    # Minimise the sum of squared distances to the lines: sum (I - u u^T)(x - p) = 0.
    a = sum(np.eye(3) - np.outer(u, u) for _, u in lines)
    b = sum((np.eye(3) - np.outer(u, u)) @ p for p, u in lines)
    point = np.linalg.solve(a, b)
    miss = max(float(np.linalg.norm((np.eye(3) - np.outer(u, u)) @ (point - p))) for p, u in lines)
    return point, miss


def solve_eq41_poses(ik: NewtonIk, seed_q, tolerance: float = 1e-10) -> dict[str, IkResult]:
    """Newton IK of both eq. 4.1 poses from `seed_q` (e.g. home), to a tight tolerance."""
    return {name: ik.solve(pose, seed_q, tolerance=tolerance)
            for name, pose in (("initial", EQ41_INITIAL_POSE), ("goal", EQ41_GOAL_POSE))}
