"""ObstacleSensor: what a real cell's tracker would deliver about each moving obstacle.

At `rate_hz` it samples each present obstacle's true position, adds Gaussian noise
(`noise_std_m` per axis), drops a fraction `dropout` of the samples and delivers each one
`latency_s` after it was taken. Noise and dropout are drawn from a generator seeded with
(seed, obstacle, sample index), so a run is reproducible and needs no RNG in the state.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from rmini_drake.predictive.measurements import RECENT_MEASUREMENTS, MeasurementSet, ObstacleMeasurement

STATE_SIZE = 7  # an obstacle state port: [x, y, z, vx, vy, vz, present]


@dataclass(frozen=True)
class SensorSpec:
    rate_hz: float = 30.0
    noise_std_m: float = 0.0
    latency_s: float = 0.0
    dropout: float = 0.0


@dataclass(frozen=True)
class _Taken:
    """Samples taken and not yet superseded: the delivered ones and those still in flight."""

    samples: tuple[tuple[ObstacleMeasurement, ...], ...]

    def __deepcopy__(self, memo):
        return self


class ObstacleSensor(LeafSystem):
    """Samples obstacle positions with the perception block's rate, noise, latency and dropout.

    .. pydrake_system::

        name: obstacle_sensor
        input_ports:
        - <name>.state   (one per moving obstacle: [x, y, z, vx, vy, vz, present])
        output_ports:
        - measurements   (abstract MeasurementSet: each obstacle's latest delivered samples)

    State: abstract, the samples taken so far that are still in flight or among the
    latest `RECENT_MEASUREMENTS` delivered; updated every 1 / rate_hz. The output depends
    on time as well, so a sample arrives exactly `latency_s` after it was taken.
    """

    def __init__(self, obstacle_names: list[str], spec: SensorSpec, *, seed: int):
        super().__init__()
        self.set_name("obstacle_sensor")
        self._spec = spec
        self._seed = int(seed)
        self._period = 1.0 / spec.rate_hz
        self._ports = [self.DeclareVectorInputPort(f"{name}.state", STATE_SIZE) for name in obstacle_names]
        count = len(obstacle_names)
        self._state = self.DeclareAbstractState(AbstractValue.Make(_Taken(tuple(() for _ in range(count)))))
        self.DeclareAbstractOutputPort("measurements", lambda: AbstractValue.Make(MeasurementSet.empty(count)),
                                       self._calc_measurements,
                                       prerequisites_of_calc={self.time_ticket(), self.xa_ticket()})
        self.DeclarePeriodicUnrestrictedUpdateEvent(self._period, 0.0, self._sample)

    def _draw(self, obstacle: int, index: int) -> tuple[bool, np.ndarray]:
        rng = np.random.default_rng([self._seed, obstacle, index])
        dropped = rng.random() < self._spec.dropout
        return dropped, rng.normal(0.0, self._spec.noise_std_m, 3) if self._spec.noise_std_m > 0 else np.zeros(3)

    def _sample(self, context, state):
        t = context.get_time()
        index = int(round(t / self._period))
        taken = context.get_abstract_state(self._state).get_value()
        updated = []
        for k, port in enumerate(self._ports):
            samples = list(taken.samples[k])
            value = port.Eval(context)
            if value[6] > 0.5:
                dropped, noise = self._draw(k, index)
                if not dropped:
                    samples.append(ObstacleMeasurement(k, t, t + self._spec.latency_s, value[:3] + noise))
            # Keep what is in flight plus the latest RECENT_MEASUREMENTS delivered by now.
            delivered = [m for m in samples if m.arrival_time_s <= t + 1e-12]
            in_flight = [m for m in samples if m.arrival_time_s > t + 1e-12]
            updated.append(tuple(delivered[-RECENT_MEASUREMENTS:] + in_flight))
        state.get_mutable_abstract_state(self._state).set_value(_Taken(tuple(updated)))

    def _calc_measurements(self, context, output):
        t = context.get_time()
        taken = context.get_abstract_state(self._state).get_value()
        output.set_value(MeasurementSet(tuple(
            tuple(m for m in samples if m.arrival_time_s <= t + 1e-12)[-RECENT_MEASUREMENTS:]
            for samples in taken.samples)))
