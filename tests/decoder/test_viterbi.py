"""The ``viterbi`` decoder (hgchan.decoder.viterbi): the minimum-cost path and the
forward-backward symbol posteriors, against brute force over every symbol sequence, and
the termination rule (a tail slot only when a window can hold no crossing)."""

import itertools

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from hgchan.decoder import make_decoder
from hgchan.decoder.formula import FormulaDecoder
from hgchan.decoder.viterbi import ViterbiDecoder, symbol_posteriors, viterbi_path
from hgchan.protocols import load_protocol
from hgchan.scenes import load_scene


def path_cost(cost, start, path):
    """sum_k cost[k, b_{k-1}, b_k] with b_{-1} = start (the module docstring's objective)."""
    prev, total = start, 0.0
    for k, b in enumerate(path):
        total += cost[k, prev, b]
        prev = b
    return total


costs = st.integers(1, 5).flatmap(lambda n: st.integers(2, 3).flatmap(
    lambda r: st.tuples(st.just(n), st.just(r), st.lists(
        st.floats(-5, 5, allow_nan=False), min_size=n * r * r, max_size=n * r * r),
        st.integers(0, r - 1))))


@settings(max_examples=80, deadline=None)
@given(costs)
def test_viterbi_path_is_the_brute_force_minimum(case):
    n, r, values, start = case
    cost = np.array(values).reshape(n, r, r)
    best = min(path_cost(cost, start, p) for p in itertools.product(range(r), repeat=n))
    got = viterbi_path(cost, start)
    assert got.shape == (n,)
    assert path_cost(cost, start, got) == pytest.approx(best, abs=1e-9)


@settings(max_examples=60, deadline=None)
@given(costs)
def test_symbol_posteriors_are_the_brute_force_marginals(case):
    """P(b_k = b) proportional to the sum of exp(-path cost) over the paths with b_k = b."""
    n, r, values, start = case
    cost = np.array(values).reshape(n, r, r)
    marg = np.zeros((n, r))
    for p in itertools.product(range(r), repeat=n):
        w = np.exp(-path_cost(cost, start, p))
        for k, b in enumerate(p):
            marg[k, b] += w
    marg /= marg.sum(axis=1, keepdims=True)
    lp = symbol_posteriors(cost, start)
    got = np.exp(lp - lp.max(axis=1, keepdims=True))
    got /= got.sum(axis=1, keepdims=True)
    assert np.allclose(got, marg, atol=1e-9)


def test_empty_trellis():
    assert viterbi_path(np.zeros((0, 3, 3)), 0).size == 0
    assert symbol_posteriors(np.zeros((0, 3, 3)), 0).shape == (0, 3)


def test_informative_windows():
    """Window 0's cost depends on b: decided. Window 1's does not, but window 2's depends
    on its previous symbol a = b_1 (the interval that began in window 1): decided. Window 2
    depends on a only, not on b_2, and has no window after it: undecided."""
    cost = np.zeros((3, 2, 2))
    cost[0, :, 1] = 1.0          # depends on b_0
    cost[2, 1, :] = 1.0          # depends on a = b_1 only
    assert ViterbiDecoder.informative(cost).tolist() == [True, True, False]
    assert ViterbiDecoder.informative(np.zeros((0, 2, 2))).size == 0


@pytest.mark.parametrize("factor,tail", [(1.0, [2]), (2.5, [])])
def test_a_tail_slot_only_below_two_periods_of_the_slowest_level(factor, tail):
    """dtau below 2 T(E_0) (the slowest level's strong-coupling period): one slot at the
    highest level (2 in ternary); at 2.5 T(E_0) none."""
    scene = load_scene("paper-send-signal")
    slowest = FormulaDecoder(scene, load_protocol("paper-ternary")).period_of_strain(0.0)
    proto = load_protocol("paper-ternary", {"dtau": factor * slowest})
    assert make_decoder("viterbi", scene, proto).tail_symbols() == tail
