"""ObstacleEstimator: each obstacle's state and predicted occupancy, learnt from measurements only.

Per obstacle, a constant-velocity Kalman filter (white-noise acceleration) runs on the
measurements in the order they were taken; its prediction is propagated from the newest
sample time, so measurement latency is charged as lead time. A measurement history (the
last `HISTORY_S` seconds) feeds a periodic model: every `REFIT_PERIOD_S` the history is
resampled on a uniform grid and compared with itself shifted by each candidate period;
the shortest shift whose mismatch is small against the motion's own spread is the period
(the history is smoothed first, Savitzky-Golay over 0.35 s)
(so a harmonic, a looping waypoint track, any repeating motion is learnt, and a motion
that does not repeat gets none). A measurement that the periodic model did not foresee
(farther from its prediction than its radius) discards the model until a refit over the
new motion finds it again: a script that changes is not "foreseen".

The speed and acceleration bounds of the constant-velocity radius are learnt too: 1.25 x
the fastest speed and 1.5 x the hardest mean acceleration (over 1 s) seen in the last
`BOUND_WINDOW_S`, never below a floor, and the acceleration at least v^2 / 0.7 m (what is
fast can turn fast); a fast or jerky obstacle widens its own prediction, one that has
been calm for a while narrows it again, and an obstacle that starts moving is caught by
the filter's velocity within a few samples.

Two constant-velocity filters run side by side: a manoeuvre filter (process noise
`accel_spectral_density`: it follows turns with little lag, but its velocity averages few
samples) and a smooth filter (`smooth_accel_spectral_density`: a velocity known ~3x
better while the motion is steady). The prediction uses the smooth one while its
innovations stay consistent with its own covariance (their normalised squares, averaged
over ~6 samples, below `SMOOTH_NIS_LIMIT`); once they are not (a turn, a start, a stop) it
is re-seeded from the manoeuvre filter and the manoeuvre filter is used until the smooth
one has been consistent again for `SMOOTH_SETTLE_SAMPLES` samples. A parked post's
velocity is then known to ~5 cm/s instead of ~14 cm/s, which is what lets an arm work
next to it.

Besides the occupancy, two best guesses of where the obstacle goes next (they only rank
options none of which is predicted safe; see prediction.py): the trend (`fit_trend`, a
parabola through the last 0.8 s) and, before a period is learnt, the analog (`fit_analog`:
the past moment whose position and velocity were nearest the present ones, and what
followed it), so a swing's second pass is known to turn where its first one did.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from rmini_drake.bounded_cache import NewestFirstMemo
from rmini_drake.predictive.measurements import MeasurementSet
from rmini_drake.predictive.prediction import (
    Analog,
    ObstaclePrediction,
    PeriodicModel,
    ScenePrediction,
    Trend,
    cubic_on_grid,
)

HISTORY_S = 40.0
GRID_S = 0.05
REFIT_PERIOD_S = 0.5
MIN_PERIOD_S = 0.5
MIN_COMPARE_S = 2.0
# A shift is a period when its RMS mismatch is below this fraction of the motion's spread
# (RMS distance from the window's mean) and above the noise floor.
PERIOD_MATCH_FRACTION = 0.12
REGION_S = 20.0  # the "where it has been" region covers this much recent history
REGION_POINTS = 12  # ghosts per obstacle in the region planner's world
SWEEP_POINTS = 32  # a denser cover of the same cells (where a parked arm may wait: the planner's sweep distance)
REGION_VOXEL_M = 0.05  # the region is made of the cells of this size the obstacle visited
REGION_CACHE_SIZE = 16  # cell sets whose farthest points are kept (a few per obstacle)
MAX_PERIOD_COPIES = 8  # whole periods averaged into the replayed one (at most)
RAW_TEMPLATE_COPIES = 3  # from this many copies on, the raw history is averaged (not the smoothed one)
PERIODIC_MISSES = 3  # this many consecutive unforeseen measurements discard the periodic model
SAVITZKY_GOLAY_7 = np.array([-2.0, 3.0, 6.0, 7.0, 6.0, 3.0, -2.0]) / 21.0
MIN_MOTION_SPREAD_M = 0.03
# Learnt bounds come from differences of measured positions over these windows (long
# enough that the sensor noise averages out: 5 mm noise gives ~3 cm/s and ~5 cm/s^2).
SPEED_WINDOW_S = 0.25
# An obstacle seen at speed v is assumed able to turn around within this distance: its
# acceleration bound is at least v^2 / TURN_LENGTH_M (until it has shown its own, larger one).
TURN_LENGTH_M = 0.7
ACCEL_WINDOW_S = 1.0
# Velocity jumps: the change between the mean velocities of two consecutive windows this
# long (a waypoint corner reverses an obstacle within one sample, which no mean acceleration
# bounds: a deviation of up to jump x lead time from the constant-velocity line). 0.5 s
# keeps 5 mm noise to ~4 cm/s of apparent jump.
JUMP_WINDOW_S = 0.5
BOUND_WINDOW_S = 10.0  # the learnt speed and acceleration bounds forget what is older than this
# Smooth filter consistency: exponentially weighted mean of the per-axis normalised
# innovation squared (weight 1/6 per sample); above this the motion is manoeuvring.
SMOOTH_NIS_WEIGHT = 1.0 / 6.0
SMOOTH_NIS_LIMIT = 2.5
SMOOTH_SETTLE_SAMPLES = 10
# The trend (the best guess's parabola): fitted to the measurements of the last TREND_WINDOW_S,
# given at least TREND_MIN_SAMPLES spanning TREND_MIN_SPAN_S, and used only when its acceleration
# is TREND_SIGNIFICANCE standard errors from zero (5 mm noise, 24 samples over 0.8 s: ~0.1 m/s^2).
TREND_WINDOW_S = 0.8
TREND_WINDOWS_S = (TREND_WINDOW_S, 0.6, 0.45)  # the longest whose parabola foresees the newest samples
TREND_MIN_SAMPLES = 8
TREND_MIN_SPAN_S = 0.4
TREND_SIGNIFICANCE = 3.0
# The parabola must foresee the measurements of the last TREND_HOLDOUT_S from the ones before
# them to within TREND_FORECAST_TOLERANCE_M (+ their mean's noise): a corner of 1.5 m/s leaves it
# by ~5 cm 0.07 s later. Harmonics, 5 mm noise at 30 Hz, first period: the trend is kept at 89 %
# of samples for 0.2 m at 0.6 Hz, 86 % for 0.36 m at 0.46 Hz (95-96 % without the test), half
# for the violent 0.75 m at 0.6 Hz and 0.2 m at 1.07 Hz (98 %), where a parabola is > 2 cm off
# within 0.1 s and so no guess for the next second either.
TREND_HOLDOUT_S = 0.1
TREND_FORECAST_TOLERANCE_M = 0.02
# The analog (the best guess from what followed a past state like the present one): searched
# for over the last ANALOG_WINDOW_S, at least ANALOG_MIN_LAG_S back (what is just behind the
# present is the present); a match is within ANALOG_POSITION_M of the present position and
# ANALOG_VELOCITY_MPS + ANALOG_VELOCITY_FRACTION x its speed of its velocity. Not for an
# obstacle slower than ANALOG_MIN_SPEED_MPS: when a still one moves its past does not say.
ANALOG_WINDOW_S = 20.0
ANALOG_MIN_LAG_S = 0.6
ANALOG_POSITION_M = 0.06
ANALOG_VELOCITY_MPS = 0.15
ANALOG_VELOCITY_FRACTION = 0.15
ANALOG_MIN_SPEED_MPS = 0.15


@dataclass(frozen=True)
class EstimatorSpec:
    noise_std_m: float = 0.0  # the sensor's per-axis noise (the cell knows its tracker)
    accel_spectral_density: float = 0.5  # manoeuvre filter's process noise, (m/s^2)^2 / Hz
    smooth_accel_spectral_density: float = 0.02  # smooth filter's (used while its innovations are consistent)
    # Floors of the learnt speed and acceleration bounds (the bounds are 1.25 x the fastest
    # speed and 1.5 x the hardest acceleration seen in the last BOUND_WINDOW_S, never less).
    min_speed_bound_mps: float = 0.2
    min_accel_bound_mps2: float = 0.2
    confidence: float = 3.0  # sigma multiplier of the radii
    max_speed_mps: float = 3.0  # no obstacle in the cell is faster: bounds a still-unknown velocity
    periodic: bool = True  # learn a periodic model when the motion repeats


@dataclass(frozen=True)
class Track:
    """One obstacle's filter state and history (never mutated: updates build a new Track)."""

    seen: bool = False
    t: float = 0.0  # sample time of the newest measurement used
    x: np.ndarray = field(default_factory=lambda: np.zeros(6))  # [p, v]
    P: np.ndarray = field(default_factory=lambda: np.eye(6))
    history_t: np.ndarray = field(default_factory=lambda: np.zeros(0))
    history_z: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    # Per history sample: the speed and the mean acceleration measured at it (nan: too
    # early); the bounds are the largest of these within BOUND_WINDOW_S.
    history_speed: np.ndarray = field(default_factory=lambda: np.zeros(0))
    history_accel: np.ndarray = field(default_factory=lambda: np.zeros(0))
    history_jump: np.ndarray = field(default_factory=lambda: np.zeros(0))
    fastest_mps: float = 0.0  # within BOUND_WINDOW_S
    hardest_mps2: float = 0.0  # within BOUND_WINDOW_S (second difference over ACCEL_WINDOW_S)
    largest_jump_mps: float = 0.0  # within BOUND_WINDOW_S (velocity change between JUMP_WINDOW_S windows)
    # The smooth filter, its consistency (EW mean of NIS per axis) and how many samples in a row it has been consistent.
    xs: np.ndarray = field(default_factory=lambda: np.zeros(6))
    Ps: np.ndarray = field(default_factory=lambda: np.eye(6))
    smooth_nis: float = 1.0
    smooth_consistent: int = 0
    periodic: PeriodicModel | None = None
    periodic_misses: int = 0  # consecutive measurements outside the periodic model's bound
    last_fit_s: float = -np.inf

    def __deepcopy__(self, memo):
        return self


def farthest_points(points: np.ndarray, count: int) -> np.ndarray:
    """`count` of the points, each the farthest from those chosen before (deterministic: starts
    at the newest): a cover of the set whose gaps shrink as count grows."""
    chosen = [len(points) - 1]
    distance = np.linalg.norm(points - points[-1], axis=1)
    while len(chosen) < min(count, len(points)):
        k = int(np.argmax(distance))
        if distance[k] < 1e-6:
            break
        chosen.append(k)
        distance = np.minimum(distance, np.linalg.norm(points - points[k], axis=1))
    return points[chosen]


_CELL_OFFSET = 1 << 20  # cells are indexed within +-2^20 voxels of the origin (+-52 km at 5 cm)


def _packed_cells(points: np.ndarray, voxel_m: float) -> np.ndarray:
    """The distinct voxel cells the points fall in, each packed into one int64, ascending (a
    1-D unique is several times cheaper than np.unique(..., axis=0), and this runs for every
    prediction)."""
    cells = np.floor(points / voxel_m).astype(np.int64) + _CELL_OFFSET
    span = np.int64(2 * _CELL_OFFSET)
    return np.unique((cells[:, 0] * span + cells[:, 1]) * span + cells[:, 2])


def _unpacked_cells(packed: np.ndarray) -> np.ndarray:
    """The cells (integer indices, n x 3) of _packed_cells, in lexicographic order."""
    span = np.int64(2 * _CELL_OFFSET)
    return np.stack([packed // (span * span), (packed // span) % span, packed % span], axis=1) - _CELL_OFFSET


def _position_at(times, positions, t):
    return np.array([np.interp(t, times, positions[:, k]) for k in range(3)])


def _motion_sample(times, positions) -> tuple[float, float, float]:
    """The speed, mean acceleration and velocity jump at the newest sample, from position
    differences over windows (nan while the history is shorter than the window)."""
    t = times[-1]
    speed = accel = jump = np.nan
    if t - times[0] >= SPEED_WINDOW_S:
        speed = float(np.linalg.norm(positions[-1] - _position_at(times, positions, t - SPEED_WINDOW_S))
                      / SPEED_WINDOW_S)
    if t - times[0] >= 2 * ACCEL_WINDOW_S:
        a = (positions[-1] - 2 * _position_at(times, positions, t - ACCEL_WINDOW_S)
             + _position_at(times, positions, t - 2 * ACCEL_WINDOW_S)) / ACCEL_WINDOW_S ** 2
        accel = float(np.linalg.norm(a))
    if t - times[0] >= 2 * JUMP_WINDOW_S:
        middle = _position_at(times, positions, t - JUMP_WINDOW_S)
        dv = (positions[-1] - 2 * middle + _position_at(times, positions, t - 2 * JUMP_WINDOW_S)) / JUMP_WINDOW_S
        jump = float(np.linalg.norm(dv))
    return speed, accel, jump


def _recent_max(times, values, t) -> float:
    recent = values[(times > t - BOUND_WINDOW_S) & np.isfinite(values)]
    return float(np.max(recent)) if len(recent) else 0.0


def fit_trend(times: np.ndarray, positions: np.ndarray, t_now: float, noise_std_m: float,
              accel_bound_mps2: float) -> Trend | None:
    """Least-squares position, velocity and acceleration at t_now from the measurements of the
    last TREND_WINDOW_S, the acceleration capped at the obstacle's learnt bound. None when there
    are too few, or when the acceleration is not significant against the sensor noise: the
    filter's constant-velocity line is the better guess then (its velocity averages more).

    None too when the parabola does not foresee the newest measurements: fitted without those
    of the last TREND_HOLDOUT_S, it must predict them to within TREND_FORECAST_TOLERANCE_M (plus
    the noise of their mean). A window straddling a sudden turn (a waypoint corner) fails: its
    parabola extrapolates the motion from before the turn (a sphere that had turned down onto a
    parked arm was guessed to fly on past it for 0.2 s, and the arm stayed until too late),
    while a smooth motion's parabola is off a few millimetres over that span."""
    longest = times > t_now - max(TREND_WINDOWS_S)
    moments = _SuffixMoments(times[longest], positions[longest], t_now)
    for window in TREND_WINDOWS_S:
        first = moments.first_after(t_now - window)
        if moments.count - first < TREND_MIN_SAMPLES or moments.span_from(first) < TREND_MIN_SPAN_S:
            return None
        if _foresees_newest(moments, first, noise_std_m):
            break
    else:
        return None
    coefficients, normal_inverse = moments.parabola(first, moments.count)
    position, velocity, acceleration = coefficients
    accel_std = max(noise_std_m, 1e-3) * np.sqrt(normal_inverse[2, 2])
    norm = float(np.linalg.norm(acceleration))
    if norm < TREND_SIGNIFICANCE * accel_std * np.sqrt(3.0):
        return None
    if norm > accel_bound_mps2:
        acceleration = acceleration * (accel_bound_mps2 / norm)
    return Trend(position, velocity, acceleration)


class _SuffixMoments:
    """The sums a least-squares parabola through positions(tau) needs (design A = [1, tau,
    tau^2/2]: A^T A, A^T Y, and the sums of A's rows and of Y), accumulated from the newest
    sample back, so that the fit over any run of consecutive samples is two subtractions and a
    3 x 3 inverse. The trend fits up to seven such runs per prediction (three windows, each
    with and without its newest samples), all suffixes or near-suffixes of the longest window:
    one pass over the samples serves them all. Three columns over 0.35-0.8 s of samples keep
    cond(A^T A) within 2e3-4e4: the normal equations lose a few digits of sixteen (the fits
    agree with lstsq's to 1e-12 m on recorded tracks)."""

    def __init__(self, times: np.ndarray, positions: np.ndarray, t_now: float):
        self.times = times
        self.count = len(times)
        tau = times - t_now
        self.tau = tau
        A = np.stack([np.ones_like(tau), tau, 0.5 * tau ** 2], axis=1)
        rows = np.concatenate([(A[:, :, None] * A[:, None, :]).reshape(-1, 9),  # A^T A terms
                               (A[:, :, None] * positions[:, None, :]).reshape(-1, 9),  # A^T Y terms
                               A, positions], axis=1)
        # suffix[i] = sum of rows i..end; suffix[count] = 0.
        self._suffix = np.zeros((self.count + 1, rows.shape[1]))
        self._suffix[:-1] = np.cumsum(rows[::-1], axis=0)[::-1]

    def first_after(self, t: float) -> int:
        """The first sample later than t (samples are in time order; compared in absolute
        time, as a mask `times > t` would)."""
        return int(np.searchsorted(self.times, t, side="right"))

    def span_from(self, first: int) -> float:
        return float(self.tau[-1] - self.tau[first]) if first < self.count else 0.0

    def _sums(self, first: int, stop: int) -> np.ndarray:
        return self._suffix[first] - self._suffix[stop]

    def parabola(self, first: int, stop: int) -> tuple[np.ndarray, np.ndarray]:
        """The coefficients (3 x 3: rows position, velocity, acceleration) through samples
        first..stop-1, and the inverse of their normal matrix."""
        sums = self._sums(first, stop)
        normal_inverse = np.linalg.inv(sums[:9].reshape(3, 3))
        return normal_inverse @ sums[9:18].reshape(3, 3), normal_inverse

    def mean_miss(self, coefficients: np.ndarray, first: int) -> np.ndarray:
        """The mean of (position - parabola) over samples first..end."""
        sums = self._sums(first, self.count)
        return (sums[21:24] - sums[18:21] @ coefficients) / (self.count - first)


def _foresees_newest(moments: _SuffixMoments, first: int, noise_std_m: float) -> bool:
    """Whether the parabola fitted to samples first.. without those of the last TREND_HOLDOUT_S
    predicts their mean to within TREND_FORECAST_TOLERANCE_M plus that mean's noise (true when
    too few to say)."""
    held_out = max(int(np.searchsorted(moments.tau, -TREND_HOLDOUT_S, side="right")), first)
    k = moments.count - held_out
    if k < 2 or held_out - first < TREND_MIN_SAMPLES:
        return True
    early, _ = moments.parabola(first, held_out)
    miss = moments.mean_miss(early, held_out)
    return bool(np.linalg.norm(miss) <= TREND_FORECAST_TOLERANCE_M + 3.0 * noise_std_m * np.sqrt(3.0 / k))


def _grid_back_from(end: float, start: float) -> np.ndarray:
    """The uniform GRID_S grid the history is compared on: from `end` (the newest sample) back
    to no earlier than `start`, oldest first."""
    return np.arange(end, start - 1e-9, -GRID_S)[::-1]


def _resampled(grid: np.ndarray, times: np.ndarray, positions: np.ndarray) -> np.ndarray:
    """The measured positions (n, 3), linearly interpolated onto grid."""
    return np.stack([np.interp(grid, times, positions[:, k]) for k in range(3)], axis=1)


def fit_analog(times: np.ndarray, positions: np.ndarray, t_now: float, position: np.ndarray,
               velocity: np.ndarray) -> Analog | None:
    """The past moment (ANALOG_* above) whose smoothed position and velocity are nearest the
    present estimate, and the history after it; None when none is near enough, the history
    is too short, or the obstacle is (nearly) still."""
    speed = float(np.linalg.norm(velocity))
    if speed < ANALOG_MIN_SPEED_MPS or not len(times):
        return None
    grid = _grid_back_from(t_now, max(times[0], t_now - ANALOG_WINDOW_S))
    lag = int(round(ANALOG_MIN_LAG_S / GRID_S))
    if len(grid) < lag + len(SAVITZKY_GOLAY_7):
        return None
    X = _smoothed(_resampled(grid, times, positions))
    V = np.gradient(X, GRID_S, axis=0)
    last = len(grid) - lag
    velocity_tolerance = ANALOG_VELOCITY_MPS + ANALOG_VELOCITY_FRACTION * speed
    dp = np.linalg.norm(X[:last] - position, axis=1) / ANALOG_POSITION_M
    dv = np.linalg.norm(V[:last] - velocity, axis=1) / velocity_tolerance
    score = np.where((dp <= 1.0) & (dv <= 1.0), dp ** 2 + dv ** 2, np.inf)
    i = int(np.argmin(score))
    if not np.isfinite(score[i]):
        return None
    return Analog(offset=np.asarray(position, dtype=float) - X[i], times=grid[i:] - grid[i], positions=X[i:])


def _kalman_predict(x, P, dt, q):
    F = np.eye(6)
    F[:3, 3:] = dt * np.eye(3)
    G = np.block([[dt ** 3 / 3 * np.eye(3), dt ** 2 / 2 * np.eye(3)],
                  [dt ** 2 / 2 * np.eye(3), dt * np.eye(3)]])
    return F @ x, F @ P @ F.T + q * G


def _kalman_update(x, P, z, r):
    """The updated state and covariance, and the innovation's normalised square per axis."""
    H = np.hstack([np.eye(3), np.zeros((3, 3))])
    S = H @ P @ H.T + r * np.eye(3)
    S_inv = np.linalg.inv(S)
    K = P @ H.T @ S_inv
    innovation = z - H @ x
    x = x + K @ innovation
    P = (np.eye(6) - K @ H) @ P
    return x, 0.5 * (P + P.T), float(innovation @ S_inv @ innovation) / 3.0


def fit_period(times: np.ndarray, positions: np.ndarray, noise_std_m: float) -> PeriodicModel | None:
    """The shortest shift under which the history repeats itself, or None when it does not."""
    if len(times) < 4:
        return None
    grid = _grid_back_from(times[-1], times[0])
    if len(grid) < int((MIN_PERIOD_S + MIN_COMPARE_S) / GRID_S):
        return None
    raw = _resampled(grid, times, positions)
    X = _smoothed(raw)
    # What smoothing takes off the motion's sharp turns repeats every period, so comparing
    # periods cannot see it: it is measured against the raw history (less the noise) instead.
    smoothing_error = max(0.0, float(np.max(np.linalg.norm(X - raw, axis=1))) - 3.0 * np.sqrt(3.0) * noise_std_m)
    n = len(grid)
    floor = 3.0 * np.sqrt(2.0) * noise_std_m
    best = None
    for s in range(int(MIN_PERIOD_S / GRID_S), n):
        m = max(int(MIN_COMPARE_S / GRID_S), s)  # compare over a whole period at least
        if s + m > n:
            break
        window = X[n - m:]
        spread = np.sqrt(np.mean(np.sum((window - window.mean(axis=0)) ** 2, axis=1)))
        if spread < MIN_MOTION_SPREAD_M:
            return None  # (nearly) still: the constant-velocity model says it all
        diff = np.linalg.norm(window - X[n - m - s:n - s], axis=1)
        rms = float(np.sqrt(np.mean(diff ** 2)))
        if best is None and rms <= max(PERIOD_MATCH_FRACTION * spread, floor):
            best = (s, rms, float(np.max(diff)))
        elif best is not None:
            if rms < best[1]:
                best = (s, rms, float(np.max(diff)))
            else:
                break  # past the first local minimum: the fundamental period
    if best is None:
        return None
    s1 = best[0]
    # The averaged window reaches a little more than one period back: a replay reads the
    # template from end - period on, with its cubic's neighbours.
    m = max(int(MIN_COMPARE_S / GRID_S), s1 + 3)
    # Every whole period the history holds is averaged into the replayed one (the noise of K
    # copies is 1/sqrt(K) of one), and the period is refined over all of them (K times finer).
    single = _refined_period(X, s1, n)
    copies = min(MAX_PERIOD_COPIES, (n - m - 1) // s1)
    while copies > 0 and int(round(copies * single / GRID_S)) + 1 + m > n:
        copies -= 1
    if copies < 1:
        return None  # not yet a whole period and the window before it
    period = _refined_period(X, int(round(copies * single / GRID_S)), n, m) / copies
    window_t = grid[n - m:]
    # With enough copies their average needs no smoothing (which rounds a sharp turn alike in
    # every copy, where no comparison of periods can see it): the raw history is averaged.
    smooth = copies + 1 < RAW_TEMPLATE_COPIES
    Y = X if smooth else raw
    # How well the copies before the last one foresee it (leave one out): noise of both, and
    # whatever does not repeat. The part that is not noise stays in the replay's error; the
    # noise of the K averaged copies is 1/K of one copy's (computed from the sample times).
    before = np.mean([cubic_on_grid(grid, Y, window_t - k * period) for k in range(1, copies + 1)], axis=0)
    observed = float(np.mean(np.sum((Y[n - m:] - before) ** 2, axis=1)))
    noise = 3.0 * noise_std_m ** 2 * _grid_noise_factor(times, window_t, smooth)
    systematic = max(0.0, observed - noise * (1.0 + 1.0 / copies))
    replay_rms = float(np.sqrt(systematic + noise / (copies + 1)))
    averaged = Y.copy()
    averaged[n - m:] = (Y[n - m:] + copies * before) / (copies + 1)
    return PeriodicModel(period_s=period, times=grid, positions=averaged, mismatch_m=replay_rms,
                         smoothing_error_m=smoothing_error if smooth else 0.0, copies=copies + 1)


def _grid_noise_factor(times: np.ndarray, grid: np.ndarray, smoothed: bool) -> float:
    """The variance of one grid sample's noise over one measurement's (mean over `grid`):
    linear interpolation of the measurements onto the grid, then (smoothed) Savitzky-Golay
    (the three newest samples are not smoothed: _smoothed leaves the ends as they are)."""
    n = len(grid)
    taps, weights = (np.arange(-3, 4) * GRID_S, SAVITZKY_GOLAY_7) if smoothed else (np.zeros(1), np.ones(1))
    at = grid[:, None] + taps[None, :]
    w = np.broadcast_to(weights, at.shape).copy()
    if smoothed:
        at[-3:], w[-3:] = grid[-3:, None], np.eye(1, len(taps), 3)  # the unsmoothed ends: the sample itself
    i = np.clip(np.searchsorted(times, at), 1, len(times) - 1)
    span = times[i] - times[i - 1]
    alpha = np.where(span > 0, np.clip((at - times[i - 1]) / np.where(span > 0, span, 1.0), 0.0, 1.0), 0.0)
    first = int(i.min()) - 1
    matrix = np.zeros((n, int(i.max()) - first + 1))
    rows = np.repeat(np.arange(n), at.shape[1])
    np.add.at(matrix, (rows, (i - 1 - first).ravel()), (w * (1.0 - alpha)).ravel())
    np.add.at(matrix, (rows, (i - first).ravel()), (w * alpha).ravel())
    return float(np.mean(np.sum(matrix ** 2, axis=1)))


def _smoothed(X: np.ndarray) -> np.ndarray:
    """Savitzky-Golay (7 points, quadratic) smoothing: noise x 0.58 and, unlike a moving
    average, no flattening of the motion's turns (a bias that comparing periods cannot see,
    since every period carries it alike). The three samples at each end stay as they are."""
    if len(X) < len(SAVITZKY_GOLAY_7):
        return X
    smooth = X.copy()
    for k in range(3):
        smooth[3:-3, k] = np.convolve(X[:, k], SAVITZKY_GOLAY_7[::-1], mode="valid")
    return smooth


def _rms_at(X, s, n, m=None):
    """RMS mismatch of the last m samples (default: MIN_COMPARE_S or one shift) against s samples earlier."""
    m = max(int(MIN_COMPARE_S / GRID_S), s) if m is None else m
    if s + m > n or s < 1:
        return np.inf
    return float(np.sqrt(np.mean(np.sum((X[n - m:] - X[n - m - s:n - s]) ** 2, axis=1))))


def _refined_period(X, s, n, m=None) -> float:
    """Sub-grid shift: the vertex of a parabola through the mismatch at s - 1, s, s + 1."""
    a, b, c = (_rms_at(X, s + d, n, m) ** 2 for d in (-1, 0, 1))
    denominator = a - 2 * b + c
    if not np.isfinite(denominator) or denominator <= 0:
        return s * GRID_S
    return (s + float(np.clip(0.5 * (a - c) / denominator, -0.5, 0.5))) * GRID_S


def _region_and_sweep(packed: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The SWEEP_POINTS farthest points of the packed cells, and their first REGION_POINTS
    (the region's: the greedy choice is the same up to there); read-only, as every
    prediction made from these cells shares them."""
    sweep = farthest_points((_unpacked_cells(packed) + 0.5) * REGION_VOXEL_M, SWEEP_POINTS)
    points = (sweep[:REGION_POINTS], sweep)
    for a in points:
        a.setflags(write=False)
    return points


class TrackEstimator:
    """The per-obstacle estimation steps (pure: each returns a new Track)."""

    def __init__(self, spec: EstimatorSpec):
        self.spec = spec
        self._r = max(spec.noise_std_m, 1e-3) ** 2
        self._regions = NewestFirstMemo(REGION_CACHE_SIZE)  # packed cell set -> its farthest points

    def ingest(self, track: Track, sample_time_s: float, z: np.ndarray) -> Track:
        z = np.asarray(z, dtype=float)
        if not track.seen:
            P = np.diag([self._r] * 3 + [4.0] * 3)
            x = np.concatenate([z, np.zeros(3)])
            xs, Ps, nis, consistent = x, P, 1.0, 0
        else:
            dt = max(sample_time_s - track.t, 0.0)
            x, P = _kalman_predict(track.x, track.P, dt, self.spec.accel_spectral_density)
            x, P, _ = _kalman_update(x, P, z, self._r)
            xs, Ps = _kalman_predict(track.xs, track.Ps, dt, self.spec.smooth_accel_spectral_density)
            xs, Ps, sample_nis = _kalman_update(xs, Ps, z, self._r)
            nis = (1.0 - SMOOTH_NIS_WEIGHT) * track.smooth_nis + SMOOTH_NIS_WEIGHT * sample_nis
            consistent = track.smooth_consistent + 1
            if nis > SMOOTH_NIS_LIMIT:  # manoeuvring: the smooth filter lags; re-seed it from the other
                xs, Ps, nis, consistent = x, P, 1.0, 0
        periodic, misses = track.periodic, 0
        if periodic is not None:
            centre, radius = self._periodic_bound(periodic, sample_time_s)
            noise = self.spec.confidence * np.sqrt(3.0 * self._r)
            misses = track.periodic_misses + 1 if np.linalg.norm(z - centre) > radius + noise else 0
            if misses >= PERIODIC_MISSES:
                periodic, misses = None, 0  # not foreseen: the motion changed
        keep = track.history_t > sample_time_s - HISTORY_S
        history_t = np.append(track.history_t[keep], sample_time_s)
        history_z = np.vstack([track.history_z[keep], z])
        speed, accel, jump = _motion_sample(history_t, history_z)
        history_speed = np.append(track.history_speed[keep], speed)
        history_accel = np.append(track.history_accel[keep], accel)
        history_jump = np.append(track.history_jump[keep], jump)
        track = replace(track, seen=True, t=sample_time_s, x=x, P=P, history_t=history_t, history_z=history_z,
                        history_speed=history_speed, history_accel=history_accel, history_jump=history_jump,
                        fastest_mps=_recent_max(history_t, history_speed, sample_time_s),
                        hardest_mps2=_recent_max(history_t, history_accel, sample_time_s),
                        largest_jump_mps=_recent_max(history_t, history_jump, sample_time_s),
                        periodic=periodic, periodic_misses=misses,
                        xs=xs, Ps=Ps, smooth_nis=nis, smooth_consistent=consistent)
        if self.spec.periodic and sample_time_s - track.last_fit_s >= REFIT_PERIOD_S:
            # A refit that finds no period keeps the model it had: near a turning point the
            # last two seconds barely move and the fit says "still" (a 0.06 Hz swing lost its
            # model for a second at each end, the CV radius 1 s ahead went from 1 to 30 cm,
            # and an arm working beside the near end was hit). Only measurements it did not
            # foresee (above) discard a model; one not refitted grows a quarter per period.
            model = fit_period(history_t, history_z, self.spec.noise_std_m)
            track = replace(track, periodic=model if model is not None else periodic, last_fit_s=sample_time_s)
        return track

    def _region(self, track: Track) -> tuple[np.ndarray, np.ndarray] | None:
        """Where it has been lately: REGION_POINTS of the REGION_VOXEL_M cells its recent history
        visited (their centres, farthest-point samples), and SWEEP_POINTS of them. Cells, not the samples themselves, so
        the region (and the route cached for it) stays the same while the sweep does; the
        farthest points of a cell set seen before are looked up, not remade (a sweep visits the
        same cells for seconds, and this runs at every measurement)."""
        recent = track.history_z[track.history_t > track.t - REGION_S]
        if len(recent) < 2:
            return None
        packed = _packed_cells(recent, REGION_VOXEL_M)
        return self._regions.get(packed.tobytes(), lambda: _region_and_sweep(packed))

    def _periodic_bound(self, model: PeriodicModel, t: float):
        centres, periods = model.centres(np.array([t]))
        return centres[0], model.radius(self.spec.confidence, periods[0])

    def predict(self, index: int, track: Track) -> ObstaclePrediction:
        spec = self.spec
        if not track.seen:
            return ScenePrediction.nothing_seen(index + 1).obstacles[index]
        x, P = (track.xs, track.Ps) if track.smooth_consistent >= SMOOTH_SETTLE_SAMPLES else (track.x, track.P)
        position_std = float(np.sqrt(np.max(np.diag(P)[:3])))
        # The filter's own speed counts from the first samples on (the windowed one needs 0.25 s).
        speed_bound = 1.25 * max(track.fastest_mps, float(np.linalg.norm(x[3:])), spec.min_speed_bound_mps / 1.25)
        velocity_std = float(np.sqrt(np.max(np.diag(P)[3:])))
        accel_bound = max(spec.min_accel_bound_mps2, 1.5 * track.hardest_mps2, speed_bound ** 2 / TURN_LENGTH_M)
        region = self._region(track)
        return ObstaclePrediction(
            obstacle=index, present=True, made_at_s=track.t, position=x[:3].copy(),
            velocity=x[3:].copy(), position_std_m=position_std, velocity_std_mps=velocity_std,
            speed_bound_mps=speed_bound,
            accel_bound_mps2=accel_bound,
            jump_bound_mps=1.25 * track.largest_jump_mps,
            base_radius_m=spec.confidence * position_std, confidence=spec.confidence,
            max_speed_mps=spec.max_speed_mps, region=None if region is None else region[0],
            sweep=None if region is None else region[1], tracked_s=float(track.t - track.history_t[0]),
            periodic=track.periodic,
            trend=fit_trend(track.history_t, track.history_z, track.t, spec.noise_std_m, accel_bound),
            analog=None if track.periodic is not None else fit_analog(track.history_t, track.history_z, track.t,
                                                                      x[:3], x[3:]))


@dataclass(frozen=True)
class _Tracks:
    tracks: tuple[Track, ...]

    def __deepcopy__(self, memo):
        return self


class ObstacleEstimator(LeafSystem):
    """Estimates and predicts every moving obstacle from the sensor's measurements alone.

    .. pydrake_system::

        name: obstacle_estimator
        input_ports:
        - measurements   (abstract MeasurementSet, from ObstacleSensor or the LCM tracker receiver)
        output_ports:
        - prediction     (abstract ScenePrediction: centre and uncertainty radius over time)

    State: abstract, one Track per obstacle (Kalman filter, history, periodic model),
    updated every `period_s` with the measurements that arrived since the last update.
    """

    def __init__(self, obstacle_count: int, spec: EstimatorSpec, *, period_s: float):
        super().__init__()
        self.set_name("obstacle_estimator")
        self._estimator = TrackEstimator(spec)
        self._count = obstacle_count
        self._measurements = self.DeclareAbstractInputPort("measurements",
                                                           AbstractValue.Make(MeasurementSet.empty(obstacle_count)))
        self._last_prediction: tuple[tuple[Track, ...], ScenePrediction | None] = ((), None)
        tracks = _Tracks(tuple(Track() for _ in range(obstacle_count)))
        self._state = self.DeclareAbstractState(AbstractValue.Make(tracks))
        self.DeclareAbstractOutputPort("prediction",
                                       lambda: AbstractValue.Make(ScenePrediction.nothing_seen(obstacle_count)),
                                       self._calc_prediction, prerequisites_of_calc={self.xa_ticket()})
        self.DeclarePeriodicUnrestrictedUpdateEvent(period_s, 0.0, self._update)

    def tracks(self, context) -> tuple[Track, ...]:
        return context.get_abstract_state(self._state).get_value().tracks

    def _update(self, context, state):
        measurements = self._measurements.Eval(context)
        tracks = list(self.tracks(context))
        for k in range(self._count):
            last = tracks[k].t if tracks[k].seen else -np.inf
            for m in measurements.newer_than(k, last):
                tracks[k] = self._estimator.ingest(tracks[k], m.sample_time_s, m.position)
        state.get_mutable_abstract_state(self._state).set_value(_Tracks(tuple(tracks)))

    def _calc_prediction(self, context, output):
        # The state is rewritten at every update, which makes Drake recompute this output even
        # when no measurement arrived (about 2 updates in 5 at 30 Hz measurements, 50 Hz updates).
        # The prediction is a pure function of the (immutable) tracks: the last one is kept with
        # the very Track objects it was made from and handed out again while they are the same,
        # so consumers also see the same prediction object (the planner's re-check uses that).
        tracks = self.tracks(context)
        made_from, prediction = self._last_prediction
        if len(made_from) != len(tracks) or any(a is not b for a, b in zip(made_from, tracks)):
            prediction = ScenePrediction(tuple(self._estimator.predict(k, track) for k, track in enumerate(tracks)))
            self._last_prediction = (tuple(tracks), prediction)
        output.set_value(prediction)
