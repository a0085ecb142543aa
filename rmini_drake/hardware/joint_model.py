"""First-order, velocity-limited joint dynamics for the emulated arm.

Each joint moves toward its target as dq/dt = clip((target - q) / tau, -v_max, v_max),
integrated in sub-steps of at most 1 ms. With encoders the reported position is
quantised to the encoder's resolution; encoderless, the firmware reports its own
estimate, which in this emulation is the integrated model itself.
"""

from __future__ import annotations

import math

import numpy as np

MAX_SUBSTEP = 1e-3


class JointModel:
    """Positions [rad] and velocities [rad/s] of six joints chasing a target."""

    def __init__(self, initial_position, velocity_limits, tau: float = 0.05, encoder_counts: int = 0):
        self.q = np.array(initial_position, dtype=float)
        self.v = np.zeros_like(self.q)
        self.velocity_limits = np.array(velocity_limits, dtype=float)
        self.tau = float(tau)
        self.resolution = 2 * math.pi / encoder_counts if encoder_counts else 0.0

    def step(self, target, dt: float) -> None:
        """Advances by dt seconds toward `target` [rad]."""
        target = np.asarray(target, dtype=float)
        remaining = max(0.0, float(dt))
        while remaining > 0.0:
            h = min(remaining, MAX_SUBSTEP)
            error = target - self.q
            v = np.clip(error / self.tau, -self.velocity_limits, self.velocity_limits)
            step = v * h
            overshoot = np.abs(step) > np.abs(error)  # never step past the target
            step[overshoot] = error[overshoot]
            self.q += step
            self.v = v
            remaining -= h

    def measured_position(self) -> np.ndarray:
        """What the firmware reports: encoder-quantised, or the exact estimate when encoderless."""
        if not self.resolution:
            return self.q.copy()
        return np.round(self.q / self.resolution) * self.resolution
