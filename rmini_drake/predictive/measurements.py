"""What crosses the sensor port: timestamped obstacle position measurements.

The same type is produced by the synthetic `ObstacleSensor` (simulation) and by the LCM
tracker receiver (hardware path), so the estimator cannot tell them apart.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# How many of each obstacle's latest measurements the port carries: enough that an
# estimator polling at >= a third of the sensor rate never misses one.
RECENT_MEASUREMENTS = 8


@dataclass(frozen=True)
class ObstacleMeasurement:
    """One measured obstacle position (m, world frame) and the time it was true (sample time)."""

    obstacle: int  # index into the scenario's moving obstacles
    sample_time_s: float
    arrival_time_s: float
    position: np.ndarray


@dataclass(frozen=True)
class MeasurementSet:
    """The latest delivered measurements of each obstacle, oldest first (an empty tuple: none yet)."""

    per_obstacle: tuple[tuple[ObstacleMeasurement, ...], ...]

    @classmethod
    def empty(cls, count: int) -> MeasurementSet:
        return cls(tuple(() for _ in range(count)))

    def __deepcopy__(self, memo):
        return self  # immutable; Drake copies abstract values freely

    def newer_than(self, obstacle: int, sample_time_s: float) -> list[ObstacleMeasurement]:
        return [m for m in self.per_obstacle[obstacle] if m.sample_time_s > sample_time_s + 1e-12]
