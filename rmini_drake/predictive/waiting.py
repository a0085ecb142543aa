"""Where a parked arm waits among obstacles that roam: out of their sweep.

A motion learnt periodic is waited through at a pose it is predicted to miss (the planner's
park_through_period). One that has been tracked for ROAMING_AFTER_S without repeating (a
random waypoint track, a wandering box) can turn at any moment, and an arm parked where it
passes has a few tenths of a second of warning after the turn: less than the arm needs to
move out of the way (from rest at 3 rad/s^2 a link moves ~2 cm in 0.2 s). The one defence
is not to wait where it goes. Its sweep (SWEEP_POINTS cells it visited lately, from the
estimator's measurements only) and the box between them (sweep_cover) tell where that is: a
pose whose arm keeps far from all of it is where a waiting arm is least likely to be run into.
"""

from __future__ import annotations

import numpy as np

from rmini_drake.bounded_cache import NewestFirstMemo
from rmini_drake.predictive.prediction import ScenePrediction

COVER_SPACING_M = 0.2  # sweep_cover's grid
ROAMING_AFTER_S = 8.0  # tracked this long without a learnt period: roaming (periods up to ~6 s are learnt by then)


def roaming(prediction: ScenePrediction, *, after_s: float = ROAMING_AFTER_S) -> list[int]:
    """Indices of the obstacles seen, with a sweep, tracked at least after_s and not learnt periodic."""
    return [o.obstacle for o in prediction.obstacles
            if o.present and o.periodic is None and o.sweep is not None and o.tracked_s >= after_s]


def sweep_cover(sweep: np.ndarray, spacing_m: float = COVER_SPACING_M) -> np.ndarray:
    """The sweep's points and a grid filling their oriented bounding box (principal axes of
    the points; at most spacing_m apart): a roaming obstacle goes between the places it has
    been, not only to them (a random waypoint track ran into a parked arm on its first pass
    within 10 cm of it; the sampled cells had all kept 15 cm or more)."""
    centre = sweep.mean(axis=0)
    _, _, axes = np.linalg.svd(sweep - centre, full_matrices=False)
    local = (sweep - centre) @ axes.T
    low, high = local.min(axis=0), local.max(axis=0)
    ticks = [np.linspace(lo, hi, max(1, int(np.ceil((hi - lo) / spacing_m)) + 1)) for lo, hi in zip(low, high)]
    grid = np.stack(np.meshgrid(*ticks, indexing="ij"), axis=-1).reshape(-1, 3)
    return np.vstack([sweep, centre + grid @ axes])


class SweepDistances:
    """The arm's clearance at a pose from the obstacle geometry placed at each of the given
    points of obstacle j (the smallest), cached per pose and points."""

    def __init__(self, checker, *, cache_size: int = 512):
        self._checker = checker
        self._memo = NewestFirstMemo(cache_size)

    def __call__(self, q, j: int, n: int, points: np.ndarray) -> float:
        q = np.asarray(q, dtype=float)
        return self._memo.get((j, q.tobytes(), points.tobytes()), lambda: self._nearest(q, j, n, points))

    def _nearest(self, q: np.ndarray, j: int, n: int, points: np.ndarray) -> float:
        nearest = np.inf
        for p in points:
            centres = [None] * n
            centres[j] = p
            nearest = min(nearest, float(self._checker.distances(q, centres)[j]))
        return nearest


def sweep_clearance(distances: SweepDistances, q, prediction: ScenePrediction, obstacles: list[int], *,
                    covered: bool) -> float:
    """The smallest clearance at pose q from the sweeps of the given obstacles (their sweep
    points; with `covered`, their sweep_cover)."""
    n = len(prediction.obstacles)
    return min(distances(q, j, n, sweep_cover(prediction.obstacles[j].sweep) if covered
                         else prediction.obstacles[j].sweep) for j in obstacles)
