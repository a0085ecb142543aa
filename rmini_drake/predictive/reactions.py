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

from rmini_drake.planning.leg_trajectory import TimedSegment, straight_segments

__all__ = ["Brake", "brake", "refuge_candidates", "straight_segments"]  # straight_segments: the leg timing's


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
