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
