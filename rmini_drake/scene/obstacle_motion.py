"""How a moving obstacle moves: pure functions of time, shared by the systems, the planner and tests.

Time is simulation time; each motion starts at the obstacle's appear time. Before it
the obstacle is absent: not drawn where the arm could touch it, not in any snapshot.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ObstacleSample:
    present: bool
    position: np.ndarray  # m; meaningful only when present
    velocity: np.ndarray  # m/s


class HarmonicMotion:
    """centre + axis * amplitude * sin(2 pi f (t - t0) + phase): the paper's x(t) = 1 + 0.7 sin(...)."""

    def __init__(self, center, axis, amplitude_m: float, frequency_hz: float, phase_rad: float,
                 appear_time_s: float):
        self.center = np.asarray(center, dtype=float)
        axis = np.asarray(axis, dtype=float)
        self.axis = axis / np.linalg.norm(axis)
        self.amplitude = float(amplitude_m)
        self.omega = 2.0 * math.pi * float(frequency_hz)
        self.phase = float(phase_rad)
        self.appear_time = float(appear_time_s)

    def sample(self, t: float) -> ObstacleSample:
        tau = t - self.appear_time
        angle = self.omega * tau + self.phase
        position = self.center + self.axis * self.amplitude * math.sin(angle)
        velocity = self.axis * self.amplitude * self.omega * math.cos(angle)
        return ObstacleSample(tau >= 0.0, position, velocity)

    def max_speed(self) -> float:
        return self.amplitude * self.omega

    def last_sudden_change(self, t: float) -> float | None:
        """The latest time <= t at which the motion changed in a way no measurement before it
        could show: for a harmonic, its appearance (None: not there yet)."""
        return self.appear_time if t >= self.appear_time else None


class WaypointMotion:
    """Piecewise-linear through points at times (from appearance), optionally looping."""

    def __init__(self, points, times_s, loop: bool, appear_time_s: float):
        self.points = np.asarray(points, dtype=float)
        self.times = np.asarray(times_s, dtype=float)
        self.loop = bool(loop)
        self.appear_time = float(appear_time_s)

    def sample(self, t: float) -> ObstacleSample:
        tau = t - self.appear_time
        if tau < 0:
            return ObstacleSample(False, self.points[0].copy(), np.zeros(3))
        period = self.times[-1]
        if self.loop and period > 0:
            tau = math.fmod(tau, period)
        if tau >= self.times[-1]:
            return ObstacleSample(True, self.points[-1].copy(), np.zeros(3))
        k = int(np.searchsorted(self.times, tau, side="right")) - 1
        k = min(max(k, 0), len(self.times) - 2)
        span = self.times[k + 1] - self.times[k]
        s = (tau - self.times[k]) / span
        velocity = (self.points[k + 1] - self.points[k]) / span
        return ObstacleSample(True, self.points[k] + s * (self.points[k + 1] - self.points[k]), velocity)

    def max_speed(self) -> float:
        return float(np.max(np.linalg.norm(np.diff(self.points, axis=0), axis=1) / np.diff(self.times)))

    def last_sudden_change(self, t: float) -> float | None:
        """The latest time <= t at which the motion changed in a way no measurement before it
        could show: its appearance, or a corner (a waypoint where the velocity jumps: a turn, a
        stop, a start; for a loop also the wrap to the first point). None: not there yet."""
        tau = t - self.appear_time
        if tau < 0:
            return None
        velocities = np.diff(self.points, axis=0) / np.diff(self.times)[:, None]
        jumps = ~np.all(np.isclose(velocities[1:], velocities[:-1], atol=1e-9), axis=1)
        corners = list(self.times[1:-1][jumps])
        ends_moving = not np.allclose(velocities[-1], 0.0, atol=1e-9)
        if not self.loop or self.times[-1] <= 0:
            corners += [self.times[-1]] if ends_moving else []  # it stops at the last point
            earlier = [c for c in corners if c <= tau]
            return self.appear_time + (max(earlier) if earlier else 0.0)
        period = float(self.times[-1])
        cycle = math.floor(tau / period)
        earlier = [c for c in corners if c <= tau - cycle * period]
        if earlier:
            return self.appear_time + cycle * period + max(earlier)
        wraps = not np.allclose(velocities[-1], velocities[0], atol=1e-9)
        if cycle == 0 or wraps or not corners:
            return self.appear_time + cycle * period
        return self.appear_time + (cycle - 1) * period + max(corners)
