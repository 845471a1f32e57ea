"""hgchan.numeric: every expected value below is worked out by hand in the comment beside it."""

import math

import numpy as np
import pytest

from hgchan.numeric import finite_or_none, steady_period


@pytest.mark.parametrize("x, expected", [
    (3, 3.0),                      # an int becomes a float
    (np.float32(0.5), 0.5),        # 0.5 is exact in float32
    (-0.0, -0.0),
    ("2.5", 2.5),                  # float("2.5")
    (1e308, 1e308),                # large but finite
])
def test_finite_or_none_keeps_finite_values(x, expected):
    v = finite_or_none(x)
    assert type(v) is float and v == expected


@pytest.mark.parametrize("x", [None, math.nan, math.inf, -math.inf, np.nan, "abc", [1.0],
                               1e308 * 10])  # 1e309 overflows to inf
def test_finite_or_none_rejects_missing_and_non_finite(x):
    assert finite_or_none(x) is None


def test_steady_period_is_the_median_interval_after_the_settle_time():
    # crossings 0, 1, 3, 6, 8, 10 -> intervals after 0.5 (from 1): 2, 3, 2, 2 -> median 2
    T, n = steady_period(np.array([0.0, 1.0, 3.0, 6.0, 8.0, 10.0]), after=0.5)
    assert (T, n) == (2.0, 4)


def test_steady_period_ignores_one_outlier_interval():
    # intervals 10, 10, 30 (a missed crossing), 10 -> median 10, not the mean 15
    assert steady_period(np.array([0.0, 10.0, 20.0, 50.0, 60.0])) == (10.0, 4)


def test_steady_period_even_count_takes_the_mean_of_the_middle_two():
    # intervals 1, 2, 4, 8 -> median (2 + 4) / 2 = 3
    assert steady_period(np.array([0.0, 1.0, 3.0, 7.0, 15.0])) == (3.0, 4)


def test_steady_period_after_is_strict():
    # a crossing exactly at `after` is left out: 2 and 5 remain -> one interval of 3
    assert steady_period(np.array([1.0, 2.0, 5.0]), after=1.0) == (3.0, 1)


@pytest.mark.parametrize("crossings", [[], [4.0], [1.0, 2.0]])
def test_steady_period_needs_two_crossings_after_the_settle_time(crossings):
    # [1, 2] with after = 1.5 leaves only the crossing at 2
    T, n = steady_period(np.array(crossings), after=1.5 if len(crossings) == 2 else -math.inf)
    assert math.isnan(T) and n == 0


def test_steady_period_of_evenly_spaced_crossings():
    # crossings at 7 k, k = 0..9 (the upward zero crossings of sin(2 pi t / 7)); after 3:
    # 7, 14, ..., 63 -> 8 intervals of 7
    c = 7.0 * np.arange(10)
    assert steady_period(c, after=3.0) == (pytest.approx(7.0), 8)
