"""Statistics of censored times: KS, quantiles, bootstrap and exact rate bounds."""

import math

import numpy as np
import pytest

from rmini_drake.sweep import stats


def test_nc_is_censored_beyond_every_time():
    times = stats.times_with_censoring([3.0, None, 1.0])
    assert times[1] == math.inf
    assert stats.ecdf(times, np.array([0.5, 1.0, 3.0, 1e9])).tolist() == pytest.approx([0, 1 / 3, 2 / 3, 2 / 3])


def test_ks_statistic_of_identical_samples_is_zero_and_of_disjoint_ones_is_one():
    a = stats.times_with_censoring([1, 2, 3, None])
    assert stats.ks_statistic(a, a) == 0.0
    assert stats.ks_statistic(stats.times_with_censoring([1, 2]), stats.times_with_censoring([10, 20])) == 1.0


def test_ks_counts_the_nc_fraction():
    # Same collision times, but half of b never collided: the CDFs part by 0.5 at the end.
    a = stats.times_with_censoring([1, 2, 3, 4])
    b = stats.times_with_censoring([1, 2, None, None])
    assert stats.ks_statistic(a, b) == pytest.approx(0.5)


def test_permutation_p_is_small_for_different_samples_and_large_for_equal_ones():
    rng = np.random.default_rng(0)
    a, b = rng.uniform(0, 1, 20), rng.uniform(5, 6, 20)
    assert stats.ks_permutation_p(a, b, resamples=500) < 0.01
    assert stats.ks_permutation_p(a, a.copy(), resamples=500) > 0.9


def test_censored_median_is_nc_when_most_runs_did_not_collide():
    assert stats.quantile_censored(stats.times_with_censoring([1, None, None]), 0.5) == math.inf
    assert stats.quantile_censored(stats.times_with_censoring([1, 2, 3, None]), 0.5) == 2.0


def test_rate_interval_for_zero_of_twenty_is_the_exact_bound():
    lo, hi = stats.rate_ci(0, 20)
    assert lo == 0 and hi == pytest.approx(0.168, abs=0.001)


def test_bootstrap_interval_contains_the_estimate():
    values = np.arange(20.0)
    lo, hi = stats.bootstrap_ci(values, np.mean)
    assert lo < 9.5 < hi
