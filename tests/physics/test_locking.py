"""hgchan.physics.locking: the supplement's asymptotic T2 and locking ratio, against their
own closed forms and limits (the comparison with simulation is in
tests/analysis/oscillators/test_locking.py)."""

import math

import numpy as np
import pytest

from hgchan.errors import InputError
from hgchan.physics.locking import (
    fast_period,
    fast_period_conditions,
    locking_ratio,
    locking_threshold,
    slow_branch,
    strong_coupling_conditions,
    y_hat,
    y_hat_recursive,
    y_max,
)

A, K, EPS = 1.0, 10.0, 1.0 / 50.0


@pytest.mark.parametrize("Q", [0.0, 1e-12, 1e-9])
def test_slow_branch_reduces_to_the_uncoupled_lines_as_q_vanishes(Q):
    # supplement: "in the limit Q -> 0 these expressions reduce to exactly Y10(0) + At and
    # Y20(0) + Akt". The first correction is Q times the integral of Y2 - Y1, i.e.
    # Q ((k-1) A t^2/2 + (Y20(0) - Y10(0)) t): the deviation must stay within it
    t = np.linspace(0.0, 300.0, 31)
    y1, y2 = slow_branch(t, Q, K, A, 3.0, 7.0)
    first = Q * ((K - 1) * A * t ** 2 / 2 + 4.0 * t)
    assert np.all(np.abs(y1 - (3.0 + A * t)) <= 1.01 * first + 1e-12)
    assert np.all(np.abs(y2 - (7.0 + A * K * t)) <= 1.01 * first + 1e-12)
    if Q == 0.0:
        assert np.array_equal(y1, 3.0 + A * t) and np.array_equal(y2, 7.0 + A * K * t)


@pytest.mark.parametrize("Q", [1e-3, 0.05, 2.0])
def test_slow_branch_solves_its_ode(Q):
    # dY1/dt = A + Q (Y2 - Y1), dY2/dt = kA + Q (Y1 - Y2), with the initial values
    t = np.linspace(0.0, 20.0, 20001)
    y1, y2 = slow_branch(t, Q, K, A, 14.0, 2.0)
    assert (y1[0], y2[0]) == pytest.approx((14.0, 2.0), abs=1e-12)
    d1, d2 = np.gradient(y1, t), np.gradient(y2, t)
    inner = slice(5, -5)
    assert np.allclose(d1[inner], (A + Q * (y2 - y1))[inner], rtol=1e-4, atol=1e-4)
    assert np.allclose(d2[inner], (A * K + Q * (y1 - y2))[inner], rtol=1e-4, atol=1e-4)


def test_fast_period_solves_the_implicit_equation():
    start = 2.0 / math.sqrt(EPS)
    for Q in (1e-4, 3e-3, 0.05, 0.5):
        T2 = fast_period(Q, K, A, EPS)
        _, y2 = slow_branch(T2, Q, K, A, start, start)
        assert float(y2) == pytest.approx(y_max(A, EPS), rel=1e-12)
    # Q = 0: the fast gel climbs at rate A k from 2 eps^(-1/2) to Y_max
    assert fast_period(0.0, K, A, EPS) == pytest.approx((y_max(A, EPS) - start) / (A * K))
    # strong coupling: the shared rate (1+k)/2
    T_inf = fast_period(1e6, K, A, EPS)
    assert T_inf == pytest.approx((y_max(A, EPS) - start) / (A * (1 + K) / 2), rel=1e-4)


def test_fast_period_grows_monotonically_with_q():
    T = [fast_period(Q, K, A, EPS) for Q in np.geomspace(1e-5, 10, 40)]
    assert np.all(np.diff(T) > 0)


@pytest.mark.parametrize("Q", [0.0, 1e-4, 2e-3, 0.02, 0.3])
@pytest.mark.parametrize("a", [1.0, 2.0])
def test_closed_form_y_hat_equals_the_recursion(Q, a):
    # the supplement's recursion Y10^(n)(T2) iterated with the slow-branch solution; A = 2
    # distinguishes A (k-1)/(2Q) (recursion) from the supplement's printed A^2 (k-1)/(2Q)
    rec = y_hat_recursive(12, Q, K, a, EPS)
    closed = y_hat(np.arange(13), Q, K, a, EPS)
    assert np.allclose(closed, rec, rtol=1e-11, atol=1e-9)


def test_locking_threshold_formula():
    Q = 3e-3
    expected = A * (1 + 2 * (1 + K) * EPS + (K * K - 4 * K + 1) * EPS ** 2) / (
        Q + 4 * A * A * EPS ** 2)
    assert locking_threshold(Q, K, A, EPS) == pytest.approx(expected, rel=1e-14)


def test_locking_ratio_limits_and_definition():
    # no coupling: gel 1 fires on its own, n = k
    p0 = locking_ratio(0.0, K, A, EPS)
    assert p0.uncoupled and p0.n == K and p0.T1 == pytest.approx(K * p0.T2)
    # strong coupling (below the death of the oscillation): 1:1
    p1 = locking_ratio(0.05, K, A, EPS)
    assert p1.n == 1 and not p1.uncoupled
    # in between: an integer, the lowest n whose Y_hat passes the threshold
    seen = set()
    for Q in np.geomspace(8e-4, 6e-3, 25):
        p = locking_ratio(float(Q), K, A, EPS)
        assert float(p.n).is_integer() and 1 <= p.n <= K
        y = y_hat(np.arange(1, int(p.n) + 1), Q, K, A, EPS, p.T2)
        if not p.uncoupled:
            assert y[-1] > p.threshold and np.all(y[:-1] <= p.threshold)
        seen.add(int(p.n))
    assert len(seen) >= 6  # a staircase of integer plateaus
    # n never increases with Q
    ns = [locking_ratio(float(Q), K, A, EPS).n for Q in np.geomspace(1e-5, 0.1, 80)]
    assert np.all(np.diff(ns) <= 0)


def test_validity_conditions_are_reported_not_raised():
    assert locking_ratio(1e-3, K, A, EPS).warnings == []
    bad = locking_ratio(1e-3, K, A, 1.0 / 3.0)  # B = 3: eps not small
    assert any(w.startswith("eps-small") for w in bad.warnings)
    slow = fast_period_conditions(1e-3, 0.5, A, EPS)  # k < 1: gel 2 is not the fast one
    assert [c.name for c in slow if not c.holds] == ["k-greater-than-1"]
    strong = fast_period_conditions(5.0, K, A, EPS)
    assert [c.name for c in strong if not c.holds] == ["weak-coupling"]
    # no relaxation branch: Y_max < 2 eps^(-1/2); T2 is nan, not an exception
    p = locking_ratio(1e-3, K, 50.0, 0.5)
    assert math.isnan(p.T2) and "relaxation-branch" in " ".join(p.warnings)


def test_strong_coupling_conditions():
    names = lambda cs: [c.name for c in cs if not c.holds]  # noqa: E731
    # the paper's send-signal scene: B = 15, Y* = 5: the branch start sqrt(B) ~ 3.9 is not
    # << Y* = 5, which the derivation assumes
    assert names(strong_coupling_conditions(1.0, 15.0, 5.0, Q=40.0)) == [
        "branch-start-below-threshold"]
    assert names(strong_coupling_conditions(1.0, 50.0, 60.0, Q=40.0)) == []
    # (1+B)^2/(4A) <= Y*: the slow branch never reaches the threshold
    assert "threshold-reached" in names(strong_coupling_conditions(1.0, 3.0, 5.0))
    assert "strong-coupling" in names(strong_coupling_conditions(1.0, 50.0, 60.0, Q=1e-4))


def test_bad_input_is_an_input_error():
    with pytest.raises(InputError):
        fast_period(-1.0, K, A, EPS)
    with pytest.raises(InputError):
        locking_ratio(1e-3, K, A, 0.0)
