"""Newton-Raphson inverse kinematics (the paper's Algorithm 1), made robust.

Seeded with the current joint state, each iteration takes the pose error

    e = [w; p_goal - p],  w = axis-angle of R_goal R^T  (world frame)

and steps dq = J^+ e with MultibodyPlant's spatial Jacobian J of the tool frame. The
error norm is the plain Euclidean norm of that 6-vector, mixing radians and metres
(1 rad of orientation error weighs as much as 1 m of position error): the paper's
epsilon = 0.005 then means "within 5 mm and 0.005 rad (0.29 deg) combined".

What the paper's bare loop lacks and this adds:
- damped least squares near singularities (the damping rises as the smallest singular
  value of J falls below a threshold, so steps stay bounded at a wrist flip);
- step limiting (no joint moves more than `max_step` rad per iteration);
- joint limits: a joint leaving its range is first wrapped by 2 pi if that lands inside,
  otherwise clamped; a solve stuck against a limit is reported as such;
- an iteration cap, so an unreachable target returns `converged=False`, never hangs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rmini_drake.arm_model import ArmKinematics
from rmini_drake.errors import RminiUserError
from rmini_drake.poses import as_rigid_transform, rotation_error_vector

PAPER_EPSILON = 0.005
TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class IkResult:
    converged: bool
    q: np.ndarray  # the last iterate (the solution when converged)
    residual: float  # |e| in the combined (rad, m) norm
    position_error_m: float
    orientation_error_rad: float
    iterations: int
    reason: str  # "converged", "iteration limit", "stalled at a joint limit"


def wrap_into_limits(q: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """Shifts each joint by whole turns to land in [lower, upper] where possible, else clamps."""
    q = np.array(q, dtype=float)
    if (q >= lower).all() and (q <= upper).all():
        return q
    for i in np.flatnonzero((q < lower) | (q > upper)):
        shifted = q[i] - TWO_PI * math.floor((q[i] - lower[i]) / TWO_PI)
        q[i] = shifted if shifted <= upper[i] else min(max(q[i], lower[i]), upper[i])
    return q


def _solve3(m, b):
    """Solves the 3x3 system m x = b (nested lists) by Cramer's rule; None if singular."""
    (a, b_, c), (d, e, f), (g, h, i) = m
    co0, co1, co2 = e * i - f * h, f * g - d * i, d * h - e * g
    det = a * co0 + b_ * co1 + c * co2
    if abs(det) < 1e-12:
        return None
    x, y, z = b
    return [(x * co0 + y * (c * h - b_ * i) + z * (b_ * f - c * e)) / det,
            (x * co1 + y * (a * i - c * g) + z * (c * d - a * f)) / det,
            (x * co2 + y * (b_ * g - a * h) + z * (a * e - b_ * d)) / det]


def _pieper_newton_step(jacobian: np.ndarray, error: np.ndarray) -> np.ndarray | None:
    """The exact Newton step J^-1 e, using r_mini's block structure when it holds.

    The tool frame is at the wrist centre, where axes 4-6 meet (a Pieper wrist), so the
    wrist joints do not move it: J = [[A, B], [C, 0]] ([angular; translational] rows).
    Then C dq_arm = e_v and B dq_wrist = e_w - A dq_arm: two 3x3 solves instead of a 6x6
    one, which in Python is several times cheaper. Falls back to a 6x6 solve otherwise.
    None when J is singular.
    """
    if abs(jacobian[3:, 3:]).max() > 1e-12:
        try:
            return np.linalg.solve(jacobian, error)
        except np.linalg.LinAlgError:
            return None
    rows = jacobian.tolist()
    e = error.tolist()
    arm = _solve3([r[:3] for r in rows[3:]], e[3:])
    if arm is None:
        return None
    rhs = [e[k] - (rows[k][0] * arm[0] + rows[k][1] * arm[1] + rows[k][2] * arm[2]) for k in range(3)]
    wrist = _solve3([r[3:] for r in rows[:3]], rhs)
    return None if wrist is None else np.array(arm + wrist)


class NewtonIk:
    """Newton-Raphson IK for r_mini's tool frame on a MultibodyPlant."""

    def __init__(self, kinematics: ArmKinematics | None = None, *, tolerance: float = PAPER_EPSILON,
                 max_iterations: int = 100, max_step: float = 0.5,
                 singular_threshold: float = 0.04, max_damping: float = 0.04):
        if not tolerance > 0:
            raise RminiUserError(f"IK tolerance must be positive, got {tolerance!r}")
        self.kinematics = kinematics or ArmKinematics.create()
        self.tolerance = tolerance
        self.max_iterations = max_iterations
        self.max_step = max_step
        self.singular_threshold = singular_threshold
        self.max_damping = max_damping
        # A plain step this large (rad) means J is close to singular: damp it instead.
        self.plain_step_limit = 4.0 * max_step
        self.lower = self.kinematics.lower
        self.upper = self.kinematics.upper

    def _check_seed(self, seed) -> np.ndarray:
        if isinstance(seed, np.ndarray) and seed.shape == (6,) and np.isfinite(seed).all():
            return wrap_into_limits(seed, self.lower, self.upper)
        try:
            q = np.asarray(seed, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise RminiUserError(f"IK seed: expected 6 joint values, got {seed!r}") from None
        if q.shape != (6,) or not np.all(np.isfinite(q)):
            raise RminiUserError(f"IK seed: expected 6 finite joint values, got {q.tolist()}")
        return wrap_into_limits(q, self.lower, self.upper)

    def _error(self, q, rotation_goal, position_goal) -> np.ndarray:
        """Pose error [w; dp] at q; leaves q in the kinematics context for the Jacobian."""
        pose = self.kinematics.set_positions_and_get_tool_pose_matrix(q)
        error = np.empty(6)
        error[:3] = rotation_error_vector(rotation_goal, pose[:3, :3])
        error[3:] = position_goal - pose[:3, 3]
        return error

    def _step(self, jacobian: np.ndarray, error: np.ndarray) -> np.ndarray:
        # Fast path: a plain Newton step when J is well conditioned (the usual case);
        # damped least squares when it is near singular, detected by a huge or failed step.
        step = _pieper_newton_step(jacobian, error)
        largest = abs(step).max() if step is not None else np.inf
        if largest > self.plain_step_limit:
            step = self._damped_step(jacobian, error)
            largest = abs(step).max()
        return step * (self.max_step / largest) if largest > self.max_step else step

    def _damped_step(self, jacobian: np.ndarray, error: np.ndarray) -> np.ndarray:
        u, s, vt = np.linalg.svd(jacobian)
        damping_sq = 0.0
        if s[-1] < self.singular_threshold:
            damping_sq = (1.0 - (s[-1] / self.singular_threshold) ** 2) * self.max_damping**2
        return vt.T @ ((s / (s * s + damping_sq)) * (u.T @ error))

    def solve(self, target, seed, tolerance: float | None = None) -> IkResult:
        """Solves for the tool pose `target` (RigidTransform or [qx,qy,qz,qw,x,y,z]) from `seed`."""
        goal = as_rigid_transform(target, "IK target")
        rotation_goal, position_goal = goal.rotation().matrix(), goal.translation()
        tolerance = self.tolerance if tolerance is None else tolerance
        q = self._check_seed(seed)
        reason = "iteration limit"
        error = self._error(q, rotation_goal, position_goal)
        iterations = 0
        while math.sqrt(error @ error) >= tolerance:
            if iterations == self.max_iterations:
                break
            jacobian = self.kinematics.jacobian_at_current()  # at q, set by _error
            q_next = wrap_into_limits(q + self._step(jacobian, error), self.lower, self.upper)
            iterations += 1
            if abs(q_next - q).max() < 1e-12:
                reason = "stalled at a joint limit"
                break
            q = q_next
            error = self._error(q, rotation_goal, position_goal)
        orientation_sq, position_sq = float(error[:3] @ error[:3]), float(error[3:] @ error[3:])
        residual = math.sqrt(orientation_sq + position_sq)
        converged = residual < tolerance
        return IkResult(converged=converged, q=q, residual=residual,
                        position_error_m=math.sqrt(position_sq),
                        orientation_error_rad=math.sqrt(orientation_sq),
                        iterations=iterations, reason="converged" if converged else reason)

    def solve_all(self, target, seeds, tolerance: float | None = None) -> list[IkResult]:
        """Solves from each seed; returns the converged results with distinct solutions."""
        solutions: list[IkResult] = []
        for seed in seeds:
            result = self.solve(target, seed, tolerance)
            if result.converged and not any(np.max(np.abs(result.q - s.q)) < 1e-3 for s in solutions):
                solutions.append(result)
        return solutions
