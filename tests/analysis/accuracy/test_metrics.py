"""Distances between accuracy rungs (hgchan.analysis.accuracy.metrics) and the Pareto
front of time against error, on values worked out by hand."""

import math

import numpy as np
import pytest
from hypothesis import given, strategies as st

from hgchan.analysis import accuracy as acc
from hgchan.analysis.accuracy.metrics import (
    crossing_error,
    pareto_front,
    steady_error,
    window_error,
)


def test_window_error_compares_where_both_are_finite():
    # |99/100 - 1| = 0.01, |52/50 - 1| = 0.04; the nan window is not compared
    assert window_error([99.0, 52.0, math.nan], [100.0, 50.0, 70.0]) == (
        pytest.approx(0.04), 2)
    assert math.isnan(window_error([1.0, 2.0], [1.0])[0])               # shapes differ
    assert window_error([math.nan], [1.0])[1] == 0


def test_crossing_error_in_units_of_the_median_period():
    # reference crossings 0, 50, 100, 160: median spacing 50; the worst shift is 2 -> 0.04
    assert crossing_error([1.0, 50.0, 102.0, 159.0], [0.0, 50.0, 100.0, 160.0]) == \
        pytest.approx(0.04)
    assert math.isnan(crossing_error([1.0, 2.0], [1.0, 2.0, 3.0]))
    assert math.isnan(crossing_error([1.0], [1.0]))


def test_steady_error_needs_both():
    assert math.isnan(steady_error(None, np.ones(2)))
    assert steady_error(np.array([2.0]), np.array([1.0])) == pytest.approx(1.0)


def test_pareto_front_by_hand():
    """(time, error): a (1, 5), b (2, 3), c (3, 4) beaten by b, d (4, 1), e (2, 3) ties b,
    f with a nan error. Front: a, b, e, d, by time."""
    times = [1.0, 2.0, 3.0, 4.0, 2.0, 0.5]
    errors = [5.0, 3.0, 4.0, 1.0, 3.0, math.nan]
    assert pareto_front(times, errors) == [0, 1, 4, 3]


@given(st.lists(st.tuples(st.floats(0, 10), st.floats(0, 10)), min_size=1, max_size=20))
def test_no_point_off_the_front_beats_a_point_on_it(points):
    times, errors = [p[0] for p in points], [p[1] for p in points]
    front = set(pareto_front(times, errors))
    assert front
    for i in front:
        for j in range(len(points)):
            better = times[j] <= times[i] and errors[j] <= errors[i]
            assert not (better and (times[j] < times[i] or errors[j] < errors[i]))
    for j in set(range(len(points))) - front:      # each point off it is beaten by some
        assert any(times[i] <= times[j] and errors[i] <= errors[j] for i in front)


def test_pareto_front_keeps_only_undominated_points():
    times = [1.0, 2.0, 3.0, 0.5, 4.0, float("nan")]
    errors = [1e-2, 1e-3, 5e-3, 1e-1, 1e-4, 1e-9]
    assert acc.pareto_front(times, errors) == [3, 0, 1, 4]


def test_window_and_crossing_errors():
    ref = np.array([10.0, np.nan, 20.0])
    err, n = acc.window_error(np.array([10.1, 5.0, 19.0]), ref)
    assert n == 2 and err == pytest.approx(0.05)
    assert math.isnan(acc.window_error(np.array([np.nan] * 3), ref)[0])
    c_ref = np.array([0.0, 10.0, 20.0])
    assert acc.crossing_error(c_ref + [0, 0.5, 1.0], c_ref) == pytest.approx(0.1)
    assert math.isnan(acc.crossing_error(c_ref[:2], c_ref))  # counts differ
