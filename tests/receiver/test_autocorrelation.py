"""The ``autocorrelation`` receiver measures a window that holds fewer than two upward
crossings (its docstring: "a window that holds the tail of one pulse and the same tail of
the next is measured although it holds fewer than two upward crossings").

Signal: a smooth relaxation-like pulse train of known period T = 47.3 (swollen ~30 % of
each cycle), w(t) = 1 - 0.3 s(t), s = (1 + tanh(6 (cos(2 pi (t - phi)/T) - 0.3)))/2, so
the width is exactly T-periodic. The window starts 0.1 T after one upward crossing and
lasts 1.5 T: it holds the next crossing only (the one after lies 0.4 T past its end).
A T-periodic segment correlates exactly (r = 1) with itself shifted by T whatever the
overlap, so the estimate carries only the grid error of the parabolic refinement on a
grid of T/256 (the receiver's docstring; test_contract.py states ~1e-3), hence 2e-3.
"""

import numpy as np
import pytest

from hgchan.receiver import make_receiver

T, PHI = 47.3, 3.7


def _width(t):
    s = 0.5 * (1 + np.tanh(6 * (np.cos(2 * np.pi * (t - PHI) / T) - 0.3)))
    return 1 - 0.3 * s


@pytest.mark.parametrize("settle_periods", [0, 1])
def test_one_crossing_window_gives_the_period(settle_periods):
    t = np.linspace(0.0, 20 * T, 20 * 400 + 1)
    w = _width(t)
    rx = make_receiver("autocorrelation", settle_periods=settle_periods)
    crossings = rx.receive(t, w, np.array([[0.0, 20 * T]])).crossings
    assert np.diff(crossings[2:-2]) == pytest.approx(T, rel=1e-3)  # the record's crossings
    c = crossings[crossings > 8 * T][0]
    start = c + 0.1 * T
    window = np.array([[start, start + 1.5 * T]])
    got = rx.receive(t, w, window)[0]
    assert got.crossings.size == 1  # one upward crossing in the window
    assert got.period == pytest.approx(T, rel=2e-3)
    # with settle_periods = 1 the segment could not skip what follows the window start
    # (a strain switch in a message): the period is measured, the window not "ok"
    assert got.status == ("ok" if settle_periods == 0 else "unsettled")
    # the zero-crossing receiver needs two crossings: the same window is an erasure there
    zc = make_receiver("zero-crossing", settle_periods=settle_periods).receive(t, w, window)
    assert np.isnan(zc[0].period)
