"""LcmObstacleMeasurements: an external tracker's obstacle positions, as the sensor port's MeasurementSet.

The tracker publishes `drake.lcmt_drake_signal` on `perception.channel` (RMINI_OBSTACLES;
the contract is in `rmini_drake/lcm_conventions.py`): `timestamp` the sample time [µs, the
diagram's clock], `coord` names `<obstacle>.x|y|z`, `val` the values. An LcmSubscriberSystem
on the station's LCM feeds this system its latest message; every `period_s` it takes a new
one (a larger `timestamp` than the last taken) and appends each obstacle it names to that
obstacle's latest `RECENT_MEASUREMENTS`, with the message's sample time and the diagram
time it was taken as arrival time: the same `MeasurementSet` the ObstacleSensor outputs,
so the estimator cannot tell the two apart.

Silence is not safety: no measurements make the estimator predict nothing. `tracker_ok`
is 0 until the first message, whenever the latest one was taken more than `timeout_s`
ago, and whenever an obstacle once measured has no sample younger than `timeout_s`; the
predictive planner starts no leg while it is 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from drake import lcmt_drake_signal
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from rmini_drake.lcm_conventions import OBSTACLE_AXES
from rmini_drake.predictive.measurements import RECENT_MEASUREMENTS, MeasurementSet, ObstacleMeasurement

POLL_PERIOD_S = 0.01  # 100 Hz: above any tracker rate the subscriber's single message can hold


@dataclass(frozen=True)
class _Received:
    per_obstacle: tuple[tuple[ObstacleMeasurement, ...], ...]
    last_timestamp_us: int = -1  # the last message taken (-1: none yet)
    last_arrival_s: float | None = None

    def __deepcopy__(self, memo):
        return self


def tracker_message(positions: dict, sample_time_s: float) -> lcmt_drake_signal:
    """The RMINI_OBSTACLES message of one sample: {obstacle name: xyz} (those in view) at sample_time_s."""
    message = lcmt_drake_signal()
    message.timestamp = int(round(sample_time_s * 1e6))
    message.coord = [f"{name}.{axis}" for name in positions for axis in OBSTACLE_AXES]
    message.val = [float(v) for xyz in positions.values() for v in xyz]
    message.dim = len(message.val)
    return message


def message_positions(message: lcmt_drake_signal, names: list[str]) -> dict[int, np.ndarray]:
    """{obstacle index: xyz} for each of `names` the message gives all three axes of (others ignored)."""
    values = dict(zip(message.coord, message.val))
    found = {}
    for k, name in enumerate(names):
        xyz = [values.get(f"{name}.{axis}") for axis in OBSTACLE_AXES]
        if all(v is not None for v in xyz) and np.all(np.isfinite(xyz)):
            found[k] = np.array(xyz, dtype=float)
    return found


class LcmObstacleMeasurements(LeafSystem):
    """Tracker messages (lcmt_drake_signal) to the MeasurementSet of the sensor port, and their freshness.

    .. pydrake_system::

        name: lcm_obstacle_measurements
        input_ports:
        - tracker_message  (abstract lcmt_drake_signal, from an LcmSubscriberSystem on perception.channel)
        output_ports:
        - measurements  (abstract MeasurementSet: each obstacle's latest taken samples)
        - tracker_ok  ([1.0: fresh; 0.0: no message yet, or the tracker or a seen obstacle silent > timeout_s])

    State: abstract, the taken samples and the last message's timestamp and arrival;
    updated every `period_s`. `tracker_ok` depends on time as well.
    """

    def __init__(self, obstacle_names: list[str], *, timeout_s: float, period_s: float = POLL_PERIOD_S):
        super().__init__()
        self.set_name("lcm_obstacle_measurements")
        self._names = list(obstacle_names)
        self._timeout = float(timeout_s)
        count = len(self._names)
        self._message = self.DeclareAbstractInputPort("tracker_message", AbstractValue.Make(lcmt_drake_signal()))
        self._state = self.DeclareAbstractState(AbstractValue.Make(_Received(tuple(() for _ in range(count)))))
        self.DeclareAbstractOutputPort("measurements", lambda: AbstractValue.Make(MeasurementSet.empty(count)),
                                       self._calc_measurements, prerequisites_of_calc={self.xa_ticket()})
        self.DeclareVectorOutputPort("tracker_ok", 1, self._calc_ok,
                                     prerequisites_of_calc={self.time_ticket(), self.xa_ticket()})
        self.DeclarePeriodicUnrestrictedUpdateEvent(period_s, 0.0, self._take)

    def received(self, context) -> _Received:
        return context.get_abstract_state(self._state).get_value()

    def _take(self, context, state):
        t = context.get_time()
        message = self._message.Eval(context)
        received = self.received(context)
        # The subscriber's value before any message is an empty default (timestamp 0, no values).
        if message.timestamp <= received.last_timestamp_us or (message.timestamp == 0 and not message.dim):
            return
        sample_time = min(message.timestamp * 1e-6, t)  # a tracker clock ahead of the diagram's: now
        found = message_positions(message, self._names)
        per_obstacle = tuple(
            (samples + (ObstacleMeasurement(k, sample_time, t, found[k]),))[-RECENT_MEASUREMENTS:]
            if k in found else samples
            for k, samples in enumerate(received.per_obstacle))
        state.get_mutable_abstract_state(self._state).set_value(
            _Received(per_obstacle, int(message.timestamp), t))

    def _calc_measurements(self, context, output):
        output.set_value(MeasurementSet(self.received(context).per_obstacle))

    def _calc_ok(self, context, output):
        output.SetAtIndex(0, 1.0 if self.stale_reason(context) is None else 0.0)

    def stale_reason(self, context) -> str | None:
        """Why `tracker_ok` is 0 (None: it is 1)."""
        t = context.get_time()
        received = self.received(context)
        if received.last_arrival_s is None:
            return "no tracker message yet"
        if t - received.last_arrival_s > self._timeout + 1e-9:
            return f"no tracker message for {t - received.last_arrival_s:.2f} s"
        for name, samples in zip(self._names, received.per_obstacle):
            if samples and t - samples[-1].sample_time_s > self._timeout + 1e-9:
                return f"no measurement of {name} for {t - samples[-1].sample_time_s:.2f} s"
        return None
