"""Blahut-Arimoto and mutual information against channels with known capacities."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hgchan.analysis.capacity import blahut_arimoto, mutual_information, transition_matrix
from hgchan.errors import InputError


def h2(p: float) -> float:
    return 0.0 if p in (0, 1) else -p * math.log2(p) - (1 - p) * math.log2(1 - p)


@pytest.mark.parametrize("p", [0.0, 0.01, 0.11, 0.3, 0.5])
def test_binary_symmetric_channel(p):
    W = [[1 - p, p], [p, 1 - p]]
    cap = blahut_arimoto(W)
    assert cap.capacity == pytest.approx(1 - h2(p), abs=1e-8)
    assert cap.input_distribution == pytest.approx([0.5, 0.5], abs=1e-6)
    assert mutual_information(W) == pytest.approx(1 - h2(p), abs=1e-12)


@pytest.mark.parametrize("M", [2, 3, 4, 8])
def test_noiseless_m_ary(M):
    assert blahut_arimoto(np.eye(M)).capacity == pytest.approx(math.log2(M), abs=1e-9)
    assert mutual_information(np.eye(M)) == pytest.approx(math.log2(M), abs=1e-12)


@pytest.mark.parametrize("p", [0.1, 0.5, 0.9])
def test_z_channel(p):
    """Z channel (1 always arrives as 0 with probability p): C = log2(1 + (1-p) p^(p/(1-p)));
    at p = 1/2, log2(5/4) = 0.32193 bits with P(X=1) = 2/5."""
    W = [[1.0, 0.0], [p, 1 - p]]
    cap = blahut_arimoto(W)
    assert cap.capacity == pytest.approx(math.log2(1 + (1 - p) * p ** (p / (1 - p))), abs=1e-8)
    if p == 0.5:
        assert cap.capacity == pytest.approx(math.log2(1.25), abs=1e-9)
        assert cap.input_distribution[1] == pytest.approx(0.4, abs=1e-5)
    # the uniform input is not optimal for the Z channel
    assert mutual_information(W) < cap.capacity


@pytest.mark.parametrize("eps", [0.0, 0.2, 0.7])
def test_binary_erasure_channel(eps):
    W = [[1 - eps, 0, eps], [0, 1 - eps, eps]]   # outputs 0, 1, erasure
    assert blahut_arimoto(W).capacity == pytest.approx(1 - eps, abs=1e-9)


def test_useless_channel_has_zero_capacity():
    W = [[0.2, 0.8], [0.2, 0.8], [0.2, 0.8]]
    assert blahut_arimoto(W).capacity == pytest.approx(0.0, abs=1e-12)


def test_transition_matrix_from_counts():
    counts = [[8, 2, 0], [0, 0, 0], [1, 1, 2]]
    W = transition_matrix(counts)
    assert W.tolist() == [[0.8, 0.2, 0.0], [0.25, 0.25, 0.5]]   # the empty row is dropped
    with pytest.raises(InputError):
        transition_matrix([[0, 0]])
    with pytest.raises(InputError):
        blahut_arimoto([[0.5, 0.4]])


# --------------------------------------------------------------------------- soft output


def _gaussian_binary_mi(d: float) -> float:
    """I(X;Y) in bits for equiprobable X = +-d/2 and Y = X + N(0, 1), by quadrature of
    the definition (independent of the quantiser)."""
    y = np.linspace(-12 - d, 12 + d, 200_001)
    f0 = np.exp(-0.5 * (y + d / 2) ** 2) / math.sqrt(2 * math.pi)
    f1 = np.exp(-0.5 * (y - d / 2) ** 2) / math.sqrt(2 * math.pi)
    mix = 0.5 * (f0 + f1)
    with np.errstate(divide="ignore", invalid="ignore"):
        integrand = 0.5 * (np.where(f0 > 0, f0 * np.log2(f0 / mix), 0)
                           + np.where(f1 > 0, f1 * np.log2(f1 / mix), 0))
    return float(np.trapezoid(integrand, y))


def test_soft_capacity_of_a_gaussian_binary_channel():
    """Quantised with 40 cells of 20 000 samples the estimate lies between the true MI
    less the quantisation loss (below 0.02 bit here) and the true MI plus the stated bias
    plus three bootstrap deviations."""
    from hgchan.analysis.capacity import soft_capacity

    rng = np.random.default_rng(1)
    d = 2.0
    sent = rng.integers(0, 2, 20_000)
    y = sent * d - d / 2 + rng.normal(size=sent.size)
    out = soft_capacity(np.exp(y), sent, 2, bins=40, bootstrap=20)
    true = _gaussian_binary_mi(d)  # 0.486 bit
    assert true - 0.02 <= out.mutual_information <= true + out.bias + 3 * out.std
    assert out.capacity == pytest.approx(out.mutual_information, abs=1e-3)  # symmetric


def test_soft_capacity_limits():
    from hgchan.analysis.capacity import soft_capacity

    rng = np.random.default_rng(2)
    sent = rng.integers(0, 3, 3000)
    # disjoint outputs per level: equal-width cells never straddle the gaps (a decade
    # apart, 1 % wide), so the quantised channel is the identity: log2(3)
    apart = soft_capacity(10.0 ** sent * (1 + 0.01 * rng.random(sent.size)), sent, 3)
    assert apart.capacity == pytest.approx(math.log2(3), abs=1e-6)
    assert apart.bins == 54  # sqrt(3000)
    same = soft_capacity(np.exp(rng.normal(size=sent.size)), sent, 3)
    assert same.capacity <= 2 * same.bias + 3 * same.std
    # windows without a period are one more output: all-erased carries nothing
    none = soft_capacity(np.full(sent.size, np.nan), sent, 3)
    assert none.capacity == pytest.approx(0.0, abs=1e-9)
    with pytest.raises(InputError):
        soft_capacity([1.0, 2.0], [0, 3], 3)


def test_soft_histogram_gives_the_gaussian_binary_information():
    """The fixed-cell histogram (what a sweep cell stores) of the same channel as
    test_soft_capacity_of_a_gaussian_binary_channel, filled in two halves and merged:
    its estimate lies in the same band around the quadrature value, and counts add."""
    from hgchan.analysis.capacity import SoftHistogram

    rng = np.random.default_rng(1)
    d = 2.0
    sent = rng.integers(0, 2, 20_000)
    y = sent * d - d / 2 + rng.normal(size=sent.size)
    T = np.exp(y)
    a = SoftHistogram.around([math.exp(-d / 2), math.exp(d / 2)], 2, cells=400)
    b = SoftHistogram.around([math.exp(-d / 2), math.exp(d / 2)], 2, cells=400)
    a.add(sent[:7000], T[:7000])
    b.add(sent[7000:], T[7000:])
    a.merge(b)
    assert a.symbols == sent.size
    assert a.counts.sum(axis=1).tolist() == np.bincount(sent).tolist()
    out = SoftHistogram.from_record(a.to_record()).capacity(bootstrap=20)
    true = _gaussian_binary_mi(d)
    # the histogram spans e^{-1.5}..e^{1.5}: the outer cells take the tails (as the
    # percentile cells of soft_capacity do), a loss below 0.02 bit
    assert true - 0.02 <= out.mutual_information <= true + out.bias + 3 * out.std
    with pytest.raises(InputError):
        a.merge(SoftHistogram.around([1.0, 2.0], 2, cells=400))


def test_soft_histogram_limits():
    from hgchan.analysis.capacity import SoftHistogram

    rng = np.random.default_rng(2)
    sent = rng.integers(0, 3, 3000)
    h = SoftHistogram.around([30.0, 40.0, 50.0], 3)
    # each level within 0.5 % of its period: far apart on cells 0.25 % wide in log T
    h.add(sent, np.array([30.0, 40.0, 50.0])[sent] * (1 + 0.005 * rng.random(sent.size)))
    assert h.capacity().capacity == pytest.approx(math.log2(3), abs=1e-6)
    none = SoftHistogram.around([30.0, 40.0, 50.0], 3)
    none.add(sent, np.full(sent.size, np.nan))  # no period at all: nothing carried
    assert none.capacity().capacity == pytest.approx(0.0, abs=1e-9)
