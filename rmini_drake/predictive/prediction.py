"""Predicted occupancy of each moving obstacle: a centre and an uncertainty radius over time.

The obstacle's shape (known from the scene) is placed at `centres(times)`; the prediction
claims the true obstacle lies within `radii(times)` of that placement. Two models, each a
bound under its own assumption, and at every time the tighter one is used:

* constant velocity (Kalman filter): radius = k sigma(tau) + min(max(a tau^2 / 2, j tau), 2 v tau),
  with a, j and v the learnt acceleration, velocity-jump and speed bounds (a smooth turn
  leaves the constant-velocity line as a tau^2 / 2, a sudden one such as a waypoint corner as
  j tau, and no path leaves it faster than 2 v tau), tau the lead time; where it is tighter,
  the reach ball instead: within k sigma + v tau of the estimated position (an erratic motion
  is not worth extrapolating);
* periodic (learnt from the measurement history when the motion repeats): the (smoothed)
  position one or more periods ago, with radius = confidence x the RMS error of replaying the
  last period from the one before, growing with each period extrapolated.

Both grow with the lead time, so far-future occupancy is wide and near-future occupancy
tight.

Apart from the occupancy, a best guess (`nominal_centres`: where the centre will most likely
be, no uncertainty) ranks options when none is predicted safe. It is the periodic model's
replay once one is learnt; else, when the obstacle has been in the state it is in now before
(about here, about this velocity: an `Analog`), what it did next that time; else, while it is
seen to accelerate, the recent motion's trend: position, velocity and acceleration fitted
to the last measurements, extrapolated as a parabola for up to TREND_HORIZON_S and straight
on from there; else the constant-velocity line. A constant-velocity guess says that an
obstacle at the end of a swing stays there; the trend says it comes back; only the analog
knows, on a swing's second pass and before a period is learnt, that the swing turns where it
turned the first time (the trend had a cylinder plunge on through the pose it stops short of).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

CV_PREFERENCE_FACTOR = 2.0  # constant velocity is preferred to a periodic model only when this many times tighter
MAX_RADIUS_M = 5.0  # beyond this a prediction says nothing useful: treat it as everywhere
TREND_HORIZON_S = 1.2  # the fitted acceleration is extrapolated this far ahead, the velocity then reached beyond


@dataclass(frozen=True)
class Trend:
    """The recent motion's least-squares quadratic at `made_at_s`: the best guess of where it goes next."""

    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray

    def centres(self, lead: np.ndarray) -> np.ndarray:
        tau = np.minimum(lead, TREND_HORIZON_S)[:, None]
        beyond = (lead - tau[:, 0])[:, None]
        return (self.position + self.velocity * tau + 0.5 * self.acceleration * tau ** 2
                + (self.velocity + self.acceleration * tau) * beyond)


@dataclass(frozen=True)
class Analog:
    """What the obstacle did after it was last in a state like the present one: the history
    from that moment on (`times` from 0, `positions`), moved by `offset` onto the present
    position, and replayed again from the match once it has run out (the present matched a
    state `times[-1]` ago: the motion repeats with that lag, at least locally)."""

    offset: np.ndarray
    times: np.ndarray
    positions: np.ndarray

    def centres(self, lead: np.ndarray) -> np.ndarray:
        lag = self.times[-1]
        u = np.mod(np.asarray(lead, dtype=float), lag)
        return self.offset + np.stack([np.interp(u, self.times, self.positions[:, k]) for k in range(3)], axis=1)


@dataclass(frozen=True)
class PeriodicModel:
    period_s: float
    times: np.ndarray  # uniform grid, oldest first
    positions: np.ndarray  # (n, 3) on that grid
    mismatch_m: float  # RMS error of the replayed period (what the copies before the last foresaw of it, less noise)

    smoothing_error_m: float = 0.0  # the most the history's smoothing moved a sample (beyond noise)
    copies: int = 1  # whole periods of history averaged into the last one (what `centres` replays)

    def radius(self, confidence: float, periods) -> np.ndarray:
        """confidence x RMS error, growing by a quarter for each further period replayed, plus
        what smoothing may have taken off a sharp turn."""
        return confidence * self.mismatch_m * (1.0 + 0.25 * (np.asarray(periods) - 1)) + self.smoothing_error_m

    def centres(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Positions one or more whole periods back in the history, and how many periods."""
        end = self.times[-1]
        periods = np.maximum(1, np.ceil((times - end) / self.period_s - 1e-9)).astype(int)
        back = times - periods * self.period_s
        back = np.minimum(np.maximum(back, self.times[0]), end)
        return cubic_on_grid(self.times, self.positions, back), periods


def cubic_on_grid(grid: np.ndarray, values: np.ndarray, times: np.ndarray) -> np.ndarray:
    """values (n, 3) on the uniform grid, interpolated at times (clipped to the grid) with
    Catmull-Rom cubics: a 0.6 Hz swing read between 0.05 s samples is off 0.1 mm (3 mm linearly)."""
    n = len(grid)
    if n < 4:
        return np.stack([np.interp(times, grid, values[:, k]) for k in range(values.shape[1])], axis=1)
    step = (grid[-1] - grid[0]) / (n - 1)
    # (np.minimum / np.maximum: np.clip's overhead was a third of this on the planner's short arrays.)
    u = np.minimum(np.maximum((np.asarray(times, dtype=float) - grid[0]) / step, 0.0), n - 1.0)
    i = np.minimum(u.astype(int), n - 2)
    f = (u - i)[:, None]
    p0, p1, p2, p3 = values[np.maximum(i - 1, 0)], values[i], values[i + 1], values[np.minimum(i + 2, n - 1)]
    return 0.5 * ((2.0 * p1) + (p2 - p0) * f + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * f ** 2
                  + (3.0 * p1 - p0 - 3.0 * p2 + p3) * f ** 3)


@dataclass(frozen=True)
class ObstaclePrediction:
    """One obstacle's predicted occupancy, made from measurements up to `made_at_s`."""

    obstacle: int
    present: bool  # measured at least once
    made_at_s: float  # sample time of the newest measurement used
    position: np.ndarray
    velocity: np.ndarray
    position_std_m: float
    velocity_std_mps: float
    speed_bound_mps: float
    accel_bound_mps2: float
    base_radius_m: float  # measurement and estimation uncertainty at zero lead time
    confidence: float  # sigma multiplier
    max_speed_mps: float = 3.0  # no obstacle in the cell moves faster (caps an unknown velocity's spread)
    jump_bound_mps: float = 0.0  # the largest sudden velocity change to expect (a corner)
    periodic: PeriodicModel | None = None
    # Where it has been lately: representative positions (farthest-point samples of the
    # recent history), for planning routes around its whole sweep. None: not enough history.
    region: np.ndarray | None = None
    sweep: np.ndarray | None = None  # the same cells covered more densely (SWEEP_POINTS): where not to wait
    tracked_s: float = 0.0  # how long it has been measured (up to the estimator's history, 40 s)
    trend: Trend | None = None  # the recent motion's fit (nominal_centres); None: too few measurements
    analog: Analog | None = None  # what followed the last state like the present one (nominal_centres)

    def __deepcopy__(self, memo):
        return self

    lead_cap_s: float = np.inf  # radii stop growing at this lead time (see ScenePrediction.capped)

    def _line_radii(self, tau: np.ndarray) -> np.ndarray:
        """Radius of the constant-velocity line's bound at lead times tau."""
        turn = np.maximum(0.5 * np.minimum(self.accel_bound_mps2, 1e6) * tau ** 2, self.jump_bound_mps * tau)
        drift = np.minimum(turn, 2.0 * self.speed_bound_mps * tau)
        # An unknown velocity is still bounded: no obstacle moves faster than max_speed_mps.
        velocity_error = min(self.confidence * self.velocity_std_mps,
                             self.max_speed_mps + float(np.linalg.norm(self.velocity)))
        return self.base_radius_m + velocity_error * tau + drift

    def _reach_radii(self, tau: np.ndarray) -> np.ndarray:
        """Radius of the ball round the estimated position that the top speed cannot leave."""
        top_speed = min(self.max_speed_mps, max(self.speed_bound_mps, float(np.linalg.norm(self.velocity))
                                                + self.confidence * self.velocity_std_mps))
        return self.base_radius_m + top_speed * tau

    def centres_and_radii(self, times) -> tuple[np.ndarray, np.ndarray]:
        times = np.atleast_1d(np.asarray(times, dtype=float))
        if not self.present:
            return np.zeros((len(times), 3)), np.full(len(times), -np.inf)
        lead = np.maximum(times - self.made_at_s, 0.0)
        centres = self.position + np.outer(lead, self.velocity)
        # Whatever its velocity does, it stays within its top speed x lead time of where it is
        # (the speed bound, or more while the velocity itself is uncertain): where that ball is
        # the smaller one (a motion too erratic to extrapolate) it is used. Chosen at the full
        # lead time, so a capped prediction keeps the same centres.
        reach, line = self._reach_radii(lead), self._line_radii(lead)
        use_reach = reach < line
        if np.isfinite(self.lead_cap_s):
            tau = np.minimum(lead, self.lead_cap_s)
            reach, line = self._reach_radii(tau), self._line_radii(tau)
        centres = np.where(use_reach[:, None], self.position, centres)
        radii = np.where(use_reach, reach, line)
        if self.periodic is not None:
            p_centres, periods = self.periodic.centres(times)
            periods = np.minimum(periods, np.maximum(1, np.ceil(self.lead_cap_s / self.periodic.period_s)))
            p_radii = self.periodic.radius(self.confidence, periods)
            # The constant-velocity bound holds only while the acceleration stays within its
            # learnt bound (over 1 s windows), which a sharp turn can outrun: next to a periodic
            # model it is used only where it is much the tighter one (a loose periodic fit).
            better = p_radii < CV_PREFERENCE_FACTOR * radii
            centres = np.where(better[:, None], p_centres, centres)
            radii = np.where(better, p_radii, radii)
        return centres, np.minimum(radii, MAX_RADIUS_M)

    def nominal_centres(self, times) -> np.ndarray:
        """The best guess of its centre at `times` (no uncertainty): the occupancy's centres
        while a periodic model is learnt, else the analog's, else the trend's, else the
        occupancy's (the constant-velocity line)."""
        guess = self.analog or self.trend
        if self.periodic is not None or guess is None or not self.present:
            return self.centres_and_radii(times)[0]
        lead = np.maximum(np.atleast_1d(np.asarray(times, dtype=float)) - self.made_at_s, 0.0)
        return guess.centres(lead)


@dataclass(frozen=True)
class ScenePrediction:
    """Every moving obstacle's prediction, as the estimator's output port carries it."""

    obstacles: tuple[ObstaclePrediction, ...]

    def __deepcopy__(self, memo):
        return self

    @classmethod
    def nothing_seen(cls, count: int) -> ScenePrediction:
        z = np.zeros(3)
        return cls(tuple(ObstaclePrediction(k, False, 0.0, z, z, 0.0, 0.0, 0.0, 0.0, 0.0, 3.0)
                         for k in range(count)))

    def capped(self, lead_cap_s: float) -> ScenePrediction:
        """The same centres, with radii that stop growing at `lead_cap_s`: what a leg is accepted
        against beyond the reaction horizon, where the re-check will look again with fresher
        measurements (and the full radii) before the arm gets there."""
        return ScenePrediction(tuple(dataclasses.replace(p, lead_cap_s=lead_cap_s) for p in self.obstacles))

    def at(self, times) -> tuple[list, np.ndarray]:
        """Per time: one centre (or None: not seen yet) per obstacle, and radii (n_times, n_obstacles)."""
        centres, radii = self.at_arrays(times)
        present = [p.present for p in self.obstacles]
        per_time = [[c if seen else None for c, seen in zip(row, present)] for row in centres]
        return per_time, radii

    def nominal_at_arrays(self, times) -> np.ndarray:
        """Best-guess centres (n_times, n_obstacles, 3; NaN for an obstacle not seen yet)."""
        times = np.atleast_1d(np.asarray(times, dtype=float))
        centres = np.full((len(times), len(self.obstacles), 3), np.nan)
        for j, p in enumerate(self.obstacles):
            if p.present:
                centres[:, j] = p.nominal_centres(times)
        return centres

    def at_arrays(self, times) -> tuple[np.ndarray, np.ndarray]:
        """Centres (n_times, n_obstacles, 3; NaN for an obstacle not seen yet) and radii (n_times, n_obstacles)."""
        times = np.atleast_1d(np.asarray(times, dtype=float))
        centres = np.full((len(times), len(self.obstacles), 3), np.nan)
        radii = np.zeros((len(times), len(self.obstacles)))
        for j, p in enumerate(self.obstacles):
            c, radii[:, j] = p.centres_and_radii(times)
            if p.present:
                centres[:, j] = c
        return centres, radii
