"""Error-rate estimators and their intervals against binomial cases with known answers."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.stats import binom, binomtest

from hgchan.analysis.statistics import (StoppingRule, SymbolTally, binomial_interval,
                                        bit_labels, clopper_pearson_interval,
                                        wilson_interval)
from hgchan.errors import InputError

Z95 = 1.959963984540054


# --------------------------------------------------------------------------- Clopper-Pearson

@pytest.mark.parametrize("n", [1, 7, 50, 200, 1000])
def test_clopper_pearson_zero_and_all_errors(n):
    zero = clopper_pearson_interval(0, n)
    assert zero.estimate == 0 and zero.low == 0
    assert zero.high == pytest.approx(1 - 0.025 ** (1 / n), rel=1e-10)
    full = clopper_pearson_interval(n, n)
    assert full.high == 1
    assert full.low == pytest.approx(0.025 ** (1 / n), rel=1e-10)


@pytest.mark.parametrize("k,n", [(1, 10), (3, 20), (17, 50), (99, 200)])
def test_clopper_pearson_tails_are_alpha_over_two(k, n):
    """The defining property: P(X >= k | p_low) = P(X <= k | p_high) = 0.025."""
    iv = clopper_pearson_interval(k, n)
    assert binom.sf(k - 1, n, iv.low) == pytest.approx(0.025, rel=1e-8)
    assert binom.cdf(k, n, iv.high) == pytest.approx(0.025, rel=1e-8)
    ref = binomtest(k, n).proportion_ci(0.95, method="exact")
    assert (iv.low, iv.high) == pytest.approx((ref.low, ref.high), rel=1e-9)


# --------------------------------------------------------------------------- Wilson

def test_wilson_zero_errors_closed_form():
    # k = 0: the upper end is z^2 / (n + z^2)
    for n in (5, 10, 200):
        iv = wilson_interval(0, n)
        assert iv.low == 0
        assert iv.high == pytest.approx(Z95**2 / (n + Z95**2), rel=1e-12)


@pytest.mark.parametrize("k,n", [(1, 10), (3, 20), (50, 100), (199, 200)])
def test_wilson_ends_solve_the_score_equation(k, n):
    """Both ends are roots of (p_hat - p)^2 = z^2 p (1 - p) / n."""
    iv = wilson_interval(k, n)
    p_hat = k / n
    for p in (iv.low, iv.high):
        assert (p_hat - p) ** 2 == pytest.approx(Z95**2 * p * (1 - p) / n, rel=1e-9)
    ref = binomtest(k, n).proportion_ci(0.95, method="wilson")
    assert (iv.low, iv.high) == pytest.approx((ref.low, ref.high), rel=1e-9)


def _coverage(method: str, p: float, n: int) -> float:
    ks = np.arange(n + 1)
    inside = [(iv := binomial_interval(int(k), n, method)).low <= p <= iv.high for k in ks]
    return float(binom.pmf(ks, n, p)[np.asarray(inside)].sum())


@pytest.mark.parametrize("p,n", [(0.02, 200), (0.1, 50), (0.3, 100), (0.5, 40)])
def test_coverage(p, n):
    """Exact coverage: Clopper-Pearson never below 95 %; Wilson close to it."""
    assert _coverage("clopper-pearson", p, n) >= 0.95
    assert 0.92 <= _coverage("wilson", p, n) <= 0.99


def test_interval_input_errors():
    with pytest.raises(InputError, match="k"):
        wilson_interval(5, 3)
    with pytest.raises(InputError, match="ci"):
        binomial_interval(1, 3, "bayes")
    empty = binomial_interval(0, 0)
    assert math.isnan(empty.estimate) and (empty.low, empty.high) == (0, 1)


# --------------------------------------------------------------------------- tallies

def test_bit_labels_natural_and_mapped():
    assert bit_labels(4).tolist() == [[0, 0], [0, 1], [1, 0], [1, 1]]
    assert bit_labels(3).tolist() == [[0, 0], [0, 1], [1, 0]]  # ceil(log2 3) = 2 bits
    assert bit_labels(2).tolist() == [[0], [1]]
    assert bit_labels(4, [0, 1, 3, 2]).tolist() == [[0, 0], [0, 1], [1, 1], [1, 0]]
    with pytest.raises(InputError):
        bit_labels(4, [0, 1, 2])


def test_tally_counts_errors_erasures_bits_and_strain():
    t = SymbolTally(4)
    sent = [0, 1, 2, 3, 1, 2]
    got = [0, 2, 2, -1, 1, 1]          # 1 -> 2 (2 bits), erasure (2 bits), 2 -> 1 (2 bits)
    t.add(sent, got, strain_sent=[0, 0.1, 0.2, 0.3, 0.1, 0.2],
          strain_estimate=[0.01, 0.16, 0.2, np.nan, 0.1, 0.12], periods=[50, 40, np.nan])
    assert (t.symbols, t.errors, t.erasures) == (6, 3, 1)
    assert t.bit_errors == 6 and t.bits == 12
    assert t.confusion[3, 4] == 1 and t.confusion[1, 2] == 1
    diffs = np.array([0.01, 0.06, 0.0, 0.0, 0.08])
    assert t.strain_n == 5
    assert t.strain_error_mean == pytest.approx(diffs.mean())
    assert t.strain_error_std == pytest.approx(diffs.std())
    assert t.mean_period == pytest.approx(45.0)
    assert t.ser().estimate == pytest.approx(0.5)
    rec = t.to_record()
    assert rec["confusion"][3][4] == 1 and rec["errors"] == 3


def test_tally_gray_labels_make_adjacent_errors_one_bit():
    from hgchan.encoding.layers.gray import gray_inverse

    natural, gray = SymbolTally(4), SymbolTally(4, labels=bit_labels(4, gray_inverse(
        np.arange(4))))
    sent, got = [0, 1, 2, 1, 2, 3], [1, 2, 3, 0, 1, 2]   # every error to an adjacent level
    natural.add(sent, got)
    gray.add(sent, got)
    assert gray.bit_errors == 6                 # one bit per adjacent-level error
    assert natural.bit_errors == 8              # 1 <-> 2 flips both bits


def test_stopping_rule():
    rule = StoppingRule(target_errors=10, max_symbols=120)
    assert not rule.done(100, 9)
    assert rule.done(100, 10)
    assert rule.done(120, 0)
    assert rule.next_batch(100, 50) == 20
    assert rule.next_batch(0, 50) == 50
    with pytest.raises(InputError):
        StoppingRule(0, 10)


def test_a_cells_symbol_budget_is_capped():
    """``sweep(..., max_symbols=10**12)`` was accepted (the cap was 2**62): an error-free
    cell then never ended. The cap MAX_CELL_SYMBOLS = 10**8 holds, at both its ends."""
    from hgchan.analysis.statistics import MAX_CELL_SYMBOLS

    assert MAX_CELL_SYMBOLS == 10**8
    assert StoppingRule(MAX_CELL_SYMBOLS, MAX_CELL_SYMBOLS).max_symbols == MAX_CELL_SYMBOLS
    for target, budget, field in [(10, MAX_CELL_SYMBOLS + 1, "max_symbols"),
                                  (10, 10**12, "max_symbols"),
                                  (MAX_CELL_SYMBOLS + 1, 10, "target_errors")]:
        with pytest.raises(InputError) as err:
            StoppingRule(target, budget)
        assert err.value.field == field and "1e+08" in err.value.message
