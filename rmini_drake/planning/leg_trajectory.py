"""From a leg's sparse joint waypoints to a timed joint trajectory the arm can follow.

The waypoints are joined by a shape-preserving cubic spline (no overshoot between
waypoints, zero velocity at both ends, so consecutive legs join without jumps) and
time-parameterised with Drake's Toppra under the model's joint velocity and acceleration
limits times the speed scaling. The spline leaves the certified straight segments, so it
is checked again against the same obstacle snapshot (consecutive samples no more than
0.02 rad apart, each chord certified); if it fails, the leg falls back to the straight
segments, each time-parameterised from rest to rest (slower, but exactly the verified path).
Waypoints within 1e-5 rad of the one before are merged first: Toppra fails on knots that close.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.multibody.optimization import CalcGridPointsOptions, Toppra
from pydrake.trajectories import PathParameterizedTrajectory, PiecewisePolynomial

from rmini_drake.planning.world import PlanningWorld

SPLINE_CHECK_STEP_RAD = 0.02
# Toppra enforces the limits at its grid points only. The spline's curvature jumps at its
# knots, so a knot between two grid points let the acceleration overshoot by up to ~9 %:
# the grid therefore also holds each knot (just before and just after it), and Toppra is
# given 10 % less than the limit as headroom for what remains between grid points.
TOPPRA_MIN_GRID_POINTS = 200
TOPPRA_ACCELERATION_MARGIN = 0.9
_KNOT_SIDE_S = 1e-6  # path parameter offset of the grid points on either side of a knot
# Waypoints closer than this to the one kept before them are merged into it. Two knots a few
# nanoradians apart (a planner's path can repeat a state) put their side grid points out of
# order, and Drake's Toppra then failed building its trajectory by raising SystemExit: not a
# RuntimeError, so the whole run ended at once with no result (a 0.6 Hz demo run at 19 s).
# Below a hundred-thousandth of a radian the path is the same to every check.
MIN_WAYPOINT_SPACING_RAD = 1e-5
MIN_GRID_SPACING = 1e-9  # grid points closer than this (path parameter) are one


@dataclass
class TimedSegment:
    t0: float
    t1: float
    trajectory: object | None  # a Drake trajectory over [0, t1 - t0], or None: hold `q_hold`
    q_hold: np.ndarray


class JointCommandTrajectory:
    """Piecewise in time: holds and Toppra-timed legs; holds its last value forever after.

    value(t) and velocity(t) clamp to the covered interval, so a follower can evaluate it
    at any time.
    """

    def __init__(self, segments: list[TimedSegment]):
        assert segments, "a command trajectory needs at least one segment"
        self.segments = segments

    def __deepcopy__(self, memo):
        return self  # immutable once built; Drake copies abstract values freely

    @classmethod
    def hold(cls, q, t0: float) -> JointCommandTrajectory:
        q = np.asarray(q, dtype=float).copy()
        return cls([TimedSegment(t0, t0, None, q)])

    @property
    def start_time(self) -> float:
        return self.segments[0].t0

    @property
    def end_time(self) -> float:
        return self.segments[-1].t1

    @property
    def final_position(self) -> np.ndarray:
        last = self.segments[-1]
        if last.trajectory is None:
            return last.q_hold
        return last.trajectory.value(last.t1 - last.t0).ravel()

    def _segment(self, t: float) -> TimedSegment:
        for segment in self.segments:
            if t < segment.t1:
                return segment
        return self.segments[-1]

    def value(self, t: float) -> np.ndarray:
        segment = self._segment(t)
        if segment.trajectory is None:
            return segment.q_hold
        tau = min(max(t - segment.t0, 0.0), segment.t1 - segment.t0)
        return segment.trajectory.value(tau).ravel()

    def velocity(self, t: float) -> np.ndarray:
        segment = self._segment(t)
        if segment.trajectory is None or not (segment.t0 <= t < segment.t1):
            return np.zeros(len(segment.q_hold))
        return segment.trajectory.EvalDerivative(t - segment.t0, 1).ravel()


def _toppra(path, plant, velocity_limit, acceleration_limit):
    options = CalcGridPointsOptions()
    options.min_points = TOPPRA_MIN_GRID_POINTS
    knots = np.asarray(path.get_segment_times())
    grid = np.concatenate([Toppra.CalcGridPoints(path, options), knots, knots - _KNOT_SIDE_S, knots + _KNOT_SIDE_S])
    toppra = Toppra(path, plant, _distinct_grid(np.unique(np.clip(grid, path.start_time(), path.end_time()))))
    toppra.AddJointVelocityLimit(-velocity_limit, velocity_limit)
    headroom = TOPPRA_ACCELERATION_MARGIN * np.asarray(acceleration_limit)
    toppra.AddJointAccelerationLimit(-headroom, headroom)
    try:
        s = toppra.SolvePathParameterization()
    except SystemExit as failure:
        # Drake's Toppra reports a failed internal check (breaks of its time scaling closer
        # than machine precision) as SystemExit. It is a path this cannot time, not a request
        # to end the program: said as the RuntimeError the callers fall back on.
        raise RuntimeError(f"Toppra could not time this path: {failure}") from None
    if s is None:
        return None
    return PathParameterizedTrajectory(path, s)


def _thinned(points: list, min_spacing: float, distance) -> list:
    """points, the first and the last kept, without those between that lie within min_spacing
    (by `distance`) of the one kept before them or of the last. First and last that close are
    one point: the last."""
    first, last = points[0], points[-1]
    if distance(last, first) <= min_spacing:
        return [last]
    kept = [first]
    for p in points[1:-1]:
        if distance(p, kept[-1]) > min_spacing and distance(last, p) > min_spacing:
            kept.append(p)
    return kept + [last]


def _distinct_grid(grid: np.ndarray) -> np.ndarray:
    """Sorted grid points, both ends kept, without those between within MIN_GRID_SPACING of
    the one kept before them or of the end."""
    return np.array(_thinned(np.asarray(grid, dtype=float).tolist(), MIN_GRID_SPACING, lambda a, b: abs(a - b)))


def distinct_waypoints(waypoints: np.ndarray) -> np.ndarray:
    """The waypoints, the first and the last kept, without those between that lie within
    MIN_WAYPOINT_SPACING_RAD (joint-space norm) of the one kept before them or of the last.
    Start and end that close are one point: the last."""
    rows = list(np.asarray(waypoints, dtype=float))
    return np.array(_thinned(rows, MIN_WAYPOINT_SPACING_RAD, lambda a, b: float(np.linalg.norm(a - b))))


def _spline(waypoints: np.ndarray):
    lengths = np.linalg.norm(np.diff(waypoints, axis=0), axis=1)
    breaks = np.concatenate([[0.0], np.cumsum(np.maximum(lengths, 1e-9))])
    return PiecewisePolynomial.CubicShapePreserving(breaks, waypoints.T, True)


def _spline_is_free(world: PlanningWorld, path, obstacles) -> bool:
    end = path.end_time()
    samples = max(2, int(np.ceil(end / SPLINE_CHECK_STEP_RAD)) + 1)
    qs = [path.value(s).ravel() for s in np.linspace(0.0, end, samples)]
    return all(world.edge_free(a, b, obstacles, obstacles) for a, b in zip(qs[:-1], qs[1:]))


@dataclass
class LegTiming:
    trajectory: list[TimedSegment]
    duration_s: float
    splined: bool


def time_leg(waypoints: np.ndarray, t0: float, *, plant, velocity_limit: np.ndarray,
             acceleration_limit: np.ndarray, world: PlanningWorld, obstacles=None) -> LegTiming:
    """Timed segments for a leg starting (at rest) at time t0."""
    waypoints = distinct_waypoints(waypoints)
    if len(waypoints) < 2 or np.allclose(waypoints[0], waypoints[-1]) and len(waypoints) == 2:
        return LegTiming([TimedSegment(t0, t0, None, waypoints[-1])], 0.0, False)
    path = _spline(waypoints)
    if len(waypoints) == 2 or _spline_is_free(world, path, obstacles):
        timed = _toppra(path, plant, velocity_limit, acceleration_limit)
        if timed is not None:
            return LegTiming([TimedSegment(t0, t0 + timed.end_time(), timed, waypoints[-1])], timed.end_time(), True)
    segments, t = [], t0
    for a, b in zip(waypoints[:-1], waypoints[1:]):
        timed = _toppra(_spline(np.array([a, b])), plant, velocity_limit, acceleration_limit)
        if timed is None:
            raise RuntimeError("Toppra found no time parameterisation of a straight segment")
        segments.append(TimedSegment(t, t + timed.end_time(), timed, b))
        t += timed.end_time()
    return LegTiming(segments, t - t0, False)
