"""The phase and period receivers on records whose old grid was coarser than they need.

The uniform grid of :mod:`hgchan.receiver._signal` has min(2^18, max(2^13, 4 N)) cells;
on a long record (or a sparse one: the reduced model's jump pairs, four samples a period)
its step grew past what the receivers assume. A 1008-letter message (7.6e5 tau, step 2.9)
had 1008 of 3024 symbols wrong under ``autocorrelation``, 757 in windows called "ok". The
grid is now refined to at most the step each receiver states (``grid_step``) and built a
window or a piece at a time.

Signal: jump pairs (``tests/helpers/_signals.py``'s kind of record), a 5 %-duty pulse
train whose period is 35 or 50 tau in each 250-tau window (random levels, seed 1), the
phase continuing across switches. 200 windows are 4826 samples over 5e4 tau: the old grid
had 19 304 cells, a step of 2.6 tau = T_lo/13 against T_lo/256 that ``autocorrelation``
assumes (and T_lo/32, T_lo/64 for ``hilbert``, ``pll``).
"""

import numpy as np
import pytest

from hgchan.receiver import make_receiver
from hgchan.receiver import _signal
from hgchan.receiver.autocorrelation import correlation

DTAU, PERIODS = 250.0, (35.0, 50.0)


def pulse_record(n_windows, duty=0.05, lo=2 / 3, hi=1.0):
    """``(t, w, windows, true period per window)`` of the module docstring's signal."""
    levels = np.random.default_rng(1).integers(0, 2, n_windows)
    t, w, up = [0.0], [lo], 3.1
    for k, lv in enumerate(levels):
        T = PERIODS[lv]
        while up < (k + 1) * DTAU:
            t += [up, up, up + duty * T, up + duty * T]
            w += [lo, hi, hi, lo]
            up += T
    end = n_windows * DTAU
    t, w = np.array(t), np.array(w)
    keep = t < end
    t, w = np.r_[t[keep], end], np.r_[w[keep], lo]
    windows = np.array([[k * DTAU, (k + 1) * DTAU] for k in range(n_windows)])
    return t, w, windows, np.array(PERIODS)[levels]


def test_the_grid_is_refined_only_where_it_was_too_coarse():
    """grid_step splits each old cell into m = ceil(h0 / h_max): the step is at most
    h_max, and more than h_max / 2 (m is the least such integer); a record whose old step
    is fine enough keeps its grid (m = 1: the short messages' decisions are unchanged)."""
    t, w, _, _ = pulse_record(200)
    n, m = _signal.grid_step(t, 35.0 / 256)
    h0 = (t[-1] - t[0]) / n
    assert n == 4 * t.size and h0 > 2.5  # the old grid: 4 N cells, a step of 2.6 tau
    h = h0 / m
    assert 35.0 / 512 < h <= 35.0 / 256
    assert _signal.grid_step(t, 1.01 * h0) == (n, 1)
    assert _signal.grid_step(t[:1], 1.0) == (0, 1)


def test_cells_are_the_whole_grids_cells():
    """A run of cells built alone equals the same cells of the whole grid (uniform())."""
    t, w, _, _ = pulse_record(20)
    grid, x = _signal.uniform(t, w)
    lo, hi = _signal.cells_between(t, grid.size, 1234.5, 2345.6)
    assert grid[lo] >= 1234.5 > grid[lo - 1] and grid[hi - 1] < 2345.6 <= grid[hi]
    g, y = _signal.cells(t, w, grid.size, lo, hi)
    np.testing.assert_allclose(g, grid[lo:hi], rtol=0, atol=1e-9)
    np.testing.assert_allclose(y, x[lo:hi], rtol=0, atol=1e-9)


def test_the_pieces_join_where_one_transform_would_be():
    """analytic_pieces cuts the record into pieces, each with margins of 12 T_hi: cut
    into pieces of 2^12 or of 2^13 cells, the signal is the same to 1e-4 of the envelope
    (measured 2.4e-5; 3e-3 without the taper of the margins), and its whole-cycle
    passages are one whole analytic()'s (which has its own FFT wrap at the record's
    ends) to 0.03 tau, its periods to 0.01 tau (measured 0.020 and 0.004; a period is
    35 or 50)."""
    t, w, _, _ = pulse_record(60)
    t_hat, t_lo, t_hi, _ = _signal.typical_period(t, w)
    size = 2 ** 15  # 0.46 tau
    g, x = _signal.cells(t, w, size, 0, size)
    whole = _signal.analytic(g, x, t_lo, t_hi, t_hat)
    grid, z = _signal.analytic_pieces(t, w, size, t_lo, t_hi, t_hat, piece=2 ** 12)
    _, z2 = _signal.analytic_pieces(t, w, size, t_lo, t_hi, t_hat, piece=2 ** 13)
    assert grid.size == size and z.size == size
    np.testing.assert_allclose(grid, g, rtol=0, atol=1e-9)
    inner = slice(int(60 * t_hi / 0.46), size - int(60 * t_hi / 0.46))  # the ends: pads
    assert np.abs(z - z2)[inner].max() < 1e-4 * np.median(np.abs(whole))
    c1 = _signal.cycle_times(g, np.unwrap(np.angle(whole)))
    c2 = _signal.cycle_times(grid, np.unwrap(np.angle(z)))
    assert c1.size == c2.size > 300
    assert np.abs(c1 - c2).max() < 0.03
    assert np.abs(np.diff(c1) - np.diff(c2)).max() < 0.01


def test_the_correlation_is_the_sums_lag_by_lag():
    """correlation() (prefix sums and one FFT) against the correlation coefficient of the
    two overlapping parts computed directly, lag by lag (the receiver's docstring)."""
    rng = np.random.default_rng(3)
    x = 5.0 + np.sin(np.arange(700) / 13.0) + 0.3 * rng.standard_normal(700)
    x[:50] = 7.0  # a constant stretch does not disturb the other lags
    r = correlation(x, 20, 600)
    for j, ell in enumerate(range(20, 601)):
        a, b = x[:x.size - ell], x[ell:]
        a, b = a - a.mean(), b - b.mean()
        assert r[j] == pytest.approx(np.dot(a, b) / np.sqrt(np.dot(a, a) * np.dot(b, b)),
                                     abs=1e-10)
    assert np.all(correlation(np.full(100, 2.0), 10, 50) == -np.inf)  # nothing to correlate


@pytest.mark.parametrize("name,rtol", [("autocorrelation", 2e-3), ("hilbert", 5e-3),
                                       ("pll", 5e-3)])
def test_a_sparse_long_record_is_measured_at_each_windows_period(name, rtol):
    """Every window "ok" and within rtol of its true period. autocorrelation: its contract
    (2e-3, parabolic refinement on T/256; measured 3e-4); before, 96 of 200 windows were
    wrong by up to 100 %, all "ok". hilbert, pll: measured 6e-4 and 1.1e-3; on the old
    grid (T_lo/13) 1.8e-2 and 2.1e-2."""
    t, w, windows, truth = pulse_record(200)
    got = make_receiver(name).receive(t, w, windows)
    assert got.ok.all()
    np.testing.assert_allclose(got.periods, truth, rtol=rtol)
