"""Reactions of the predictive mode that leave the planned path: braking and refuge poses.

`brake` stops the arm along its current direction of motion with one constant deceleration
for all joints (so the motion stays on a straight joint-space line), chosen so that no joint
exceeds its acceleration limit: position and velocity stay continuous and the stop takes
max_i |v_i| / a_i.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.trajectories import PiecewisePolynomial

from rmini_drake.planning.leg_trajectory import TimedSegment


@dataclass(frozen=True)
class Brake:
    segment: TimedSegment | None  # None: already at rest
    stop_q: np.ndarray
    stop_time_s: float


def brake(q, v, t0: float, acceleration_limit) -> Brake:
    q, v = np.asarray(q, dtype=float), np.asarray(v, dtype=float)
    duration = float(np.max(np.abs(v) / np.asarray(acceleration_limit, dtype=float)))
    if duration < 1e-6:
        return Brake(None, q.copy(), t0)
    stop = q + 0.5 * v * duration  # constant deceleration v / duration
    # The cubic Hermite with these end conditions is exactly that quadratic.
    path = PiecewisePolynomial.CubicHermite([0.0, duration], np.column_stack([q, stop]),
                                            np.column_stack([v, np.zeros_like(v)]))
    return Brake(TimedSegment(t0, t0 + duration, path, stop), stop, t0 + duration)


def refuge_candidates(world, lower, upper, named: list, *, count: int, seed: int) -> list[np.ndarray]:
    """Poses to retreat to: the named ones (cycle targets, home) and seeded random free ones."""
    rng = np.random.default_rng(seed)
    refuges = [np.asarray(q, dtype=float) for q in named]
    tries = 0
    while len(refuges) < len(named) + count and tries < 50 * count:
        tries += 1
        q = rng.uniform(lower, upper)
        if world.config_free(q):
            refuges.append(q)
    return refuges


def poses_around(q, radii, samples: int, lower, upper, rng: np.random.Generator):
    """Poses at each joint-space distance in `radii` from q (nearest first), `samples` random
    directions from `rng` each, those outside the joint limits skipped (their draws still made:
    the sequence depends on the seed alone)."""
    q = np.asarray(q, dtype=float)
    for radius in radii:
        for _ in range(samples):
            direction = rng.normal(size=len(q))
            candidate = q + direction * (radius / np.linalg.norm(direction))
            if not (np.any(candidate < lower) or np.any(candidate > upper)):
                yield candidate


def straight_segments(waypoints, t0: float, velocity_limit, acceleration_limit) -> list[TimedSegment]:
    """Rest-to-rest motion along straight joint-space segments, each with a synchronised
    trapezoidal (or triangular) velocity profile within the limits: exact, and far cheaper
    than Toppra for the short reactive motions (refuges, replans) that need it at once."""
    v_max, a_max = np.asarray(velocity_limit, dtype=float), np.asarray(acceleration_limit, dtype=float)
    segments, t = [], t0
    points = [np.asarray(q, dtype=float) for q in waypoints]
    for a, b in zip(points[:-1], points[1:]):
        delta = b - a
        if np.max(np.abs(delta)) < 1e-9:
            continue
        # Path coordinate s in [0, 1]: s-velocity and s-acceleration bounded by every joint.
        sv = float(np.min(v_max / np.maximum(np.abs(delta), 1e-12)))
        sa = float(np.min(a_max / np.maximum(np.abs(delta), 1e-12)))
        t_acc = sv / sa
        if sa * t_acc ** 2 >= 1.0:  # triangular: never reaches the velocity limit
            t_acc = float(np.sqrt(1.0 / sa))
            sv = sa * t_acc
            t_cruise = 0.0
        else:
            t_cruise = (1.0 - sa * t_acc ** 2) / sv
        s1 = 0.5 * sa * t_acc ** 2
        breaks = [0.0, t_acc, t_acc + t_cruise, 2 * t_acc + t_cruise] if t_cruise > 1e-9 else [0.0, t_acc, 2 * t_acc]
        s_values = [0.0, s1, 1.0 - s1, 1.0] if t_cruise > 1e-9 else [0.0, 0.5, 1.0]
        s_rates = [0.0, sv, sv, 0.0] if t_cruise > 1e-9 else [0.0, sv, 0.0]
        samples = np.column_stack([a + s * delta for s in s_values])
        rates = np.column_stack([r * delta for r in s_rates])
        # Cubic Hermite pieces through these knots reproduce the quadratic/linear pieces exactly.
        path = PiecewisePolynomial.CubicHermite(breaks, samples, rates)
        segments.append(TimedSegment(t, t + breaks[-1], path, b))
        t += breaks[-1]
    return segments or [TimedSegment(t0, t0, None, points[-1])]
