"""Helpers of the branch tracker (hgchan.analysis.oscillators.branches): bisection in Q
(geometric above 0), runs of a mask, and the merging of a fold reported by both of its
branches."""

import math

import pytest

from hgchan.analysis.oscillators.branches import (
    Threshold,
    bisect,
    geometric_mid,
    merge_folds,
    true_intervals,
)
from hgchan.errors import InputError


def test_bisect_brackets_the_switch_to_its_tolerance():
    """The predicate switches at Q = 3.7: the final bracket holds it, is at most
    rtol * hi wide, and geometric halving from (0.01, 100) needs about
    log2(ln(1e4) / ln(1 + 1e-4)) ~ 17 steps."""
    lo, hi, n = bisect(lambda q: q < 3.7, 0.01, 100.0, rtol=1e-4)
    assert lo < 3.7 <= hi and hi - lo <= 1e-4 * hi
    assert 15 <= n <= 20
    lo, hi, n2 = bisect(lambda q: q < 3.7, 0.01, 100.0, rtol=1e-4, p_lo=True)
    assert n2 == n - 1                              # the lower end was known


def test_bisect_from_zero_halves_arithmetically():
    assert geometric_mid(0.0, 8.0) == 4.0 and geometric_mid(2.0, 8.0) == 4.0
    lo, hi, _ = bisect(lambda q: q < 0.25, 0.0, 1.0, rtol=1e-3)
    assert lo < 0.25 <= hi


@pytest.mark.parametrize("lo,hi", [(-1.0, 1.0), (2.0, 2.0), (3.0, 1.0)])
def test_bisect_refuses_a_bad_bracket(lo, hi):
    with pytest.raises(InputError) as info:
        bisect(lambda q: True, lo, hi)
    assert info.value.field == "bisect"


def test_true_intervals():
    assert true_intervals([1, 2, 3, 4, 5, 6], [False, True, True, False, False, True]) == [
        (2, 3), (6, 6)]
    assert true_intervals([1, 2], [False, False]) == []
    assert true_intervals([1, 2], [True, True]) == [(1, 2)]


def test_a_fold_seen_from_both_branches_is_reported_once():
    q_tol = 1e-3
    a = Threshold("fold", 10.0, 9.99, 10.01, (1,), None)
    b = Threshold("fold", 10.002, 9.995, 10.02, (2,), "above")   # within 4 q_tol Q
    far = Threshold("fold", 12.0, 11.99, 12.01, (4,), None)
    folds = merge_folds([far, b, a], q_tol)
    assert len(folds) == 2
    merged = folds[0]
    assert merged.branches == (1, 2) and merged.stable_side == "above"
    assert (merged.Q_lo, merged.Q_hi) == (9.99, 10.02) and merged.Q == 10.0
    assert math.isclose(folds[1].Q, 12.0)


def test_bisect_brackets_a_step_within_tolerance():
    lo, hi, n = bisect(lambda q: q >= math.pi, 1.0, 10.0, rtol=1e-6)
    assert lo < math.pi <= hi and hi - lo <= 1e-6 * hi
    lo, hi, _ = bisect(lambda q: q >= 0.25, 0.0, 1.0, rtol=1e-9, p_lo=False)
    assert lo < 0.25 <= hi
