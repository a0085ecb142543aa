"""Statistics for sweep reports: censored times, bootstrap intervals, two-sample KS.

A time to first collision is censored when the run ended without one ("NC"): it is
known only to exceed the run's duration. Every run of a group has the same horizon, so
the empirical CDF up to that horizon is the Kaplan-Meier estimate; NC runs sit beyond it
(represented as +inf here). The KS statistic compares two such CDFs over all times.
"""

from __future__ import annotations

import math

import numpy as np

BOOTSTRAP_RESAMPLES = 2000


def times_with_censoring(values) -> np.ndarray:
    """Times (s) with None (no collision) as +inf."""
    return np.array([math.inf if v is None else float(v) for v in values], dtype=float)


def ecdf(times: np.ndarray, at: np.ndarray) -> np.ndarray:
    times = np.sort(times)
    return np.searchsorted(times, at, side="right") / max(len(times), 1)


def ks_statistic(a, b) -> float:
    """sup_t |F_a(t) - F_b(t)| of two samples (inf = censored beyond every finite time)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    points = np.concatenate([a[np.isfinite(a)], b[np.isfinite(b)]])
    if len(a) == 0 or len(b) == 0:
        return math.nan
    if len(points) == 0:
        return 0.0
    return float(np.max(np.abs(ecdf(a, points) - ecdf(b, points))))


def ks_permutation_p(a, b, *, resamples: int = 2000, seed: int = 0) -> float:
    """Permutation p-value of the KS statistic (exact enough for 20 vs 20 and censoring-safe)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    if len(a) == 0 or len(b) == 0:
        return math.nan
    observed = ks_statistic(a, b)
    pooled = np.concatenate([a, b])
    rng = np.random.default_rng(seed)
    count = 0
    for _ in range(resamples):
        rng.shuffle(pooled)
        if ks_statistic(pooled[:len(a)], pooled[len(a):]) >= observed - 1e-12:
            count += 1
    return (count + 1) / (resamples + 1)


def quantile_censored(times: np.ndarray, q: float) -> float:
    """The q-quantile of censored times: +inf when it lies beyond the horizon (more than 1-q are NC)."""
    if len(times) == 0:
        return math.nan
    ordered = np.sort(times)
    k = int(math.ceil(q * len(ordered))) - 1  # the smallest t with F(t) >= q
    return float(ordered[max(k, 0)])


def bootstrap_ci(values, statistic, *, level: float = 0.95, seed: int = 0,
                 resamples: int = BOOTSTRAP_RESAMPLES) -> tuple[float, float]:
    """Percentile bootstrap interval of statistic(sample)."""
    values = np.asarray(values, float)
    if len(values) == 0:
        return (math.nan, math.nan)
    rng = np.random.default_rng(seed)
    stats = np.array([statistic(values[rng.integers(0, len(values), len(values))]) for _ in range(resamples)])
    lo, hi = np.quantile(stats, [(1 - level) / 2, 1 - (1 - level) / 2], method="lower")
    return float(lo), float(hi)


def rate_ci(successes: int, n: int, *, seed: int = 0) -> tuple[float, float]:
    """Bootstrap interval of a proportion; with 0 or n successes, the exact (Clopper-Pearson) bound."""
    if n == 0:
        return (math.nan, math.nan)
    if successes == 0:
        return (0.0, 1 - 0.025 ** (1 / n))
    if successes == n:
        return (0.025 ** (1 / n), 1.0)
    sample = np.array([1.0] * successes + [0.0] * (n - successes))
    return bootstrap_ci(sample, np.mean, seed=seed)
