"""The ``crossing-times`` receiver (hgchan.receiver.crossing_times): the periods of a
window are the intervals between absolute crossing times that *end* in it, the one that
began in the previous window included; an interval over 2.5 typical periods is a gap."""

import numpy as np
import pytest

from _signals import square_width
from hgchan.receiver import make_receiver


def pulses(ups, t_end, width=5.0, lo=2 / 3, hi=1.0):
    """Jumps up at each time of ``ups``, down ``width`` later (an instantly swelling gel)."""
    t, w = [0.0], [lo]
    for u in ups:
        t += [u, u, u + width, u + width]
        w += [lo, hi, hi, lo]
    return np.array(t + [t_end]), np.array(w + [lo])


def test_the_interval_that_began_before_the_window_is_counted():
    """Ups every 40 until 243, then every 30 (273, 303, 333, ...). The window [260, 340)
    holds the crossings 273, 303, 333: the intervals ending in it are 273 - 243, 303 - 273,
    333 - 303 = 30, 30, 30; the zero-crossing receiver sees only the two inside."""
    ups = [3.0 + 40 * k for k in range(7)] + [243.0 + 30 * k for k in range(1, 8)]
    t, w = pulses(ups, 500.0)
    window = np.array([[260.0, 340.0]])
    got = make_receiver("crossing-times", settle_periods=0).receive(t, w, window)[0]
    assert got.crossings.tolist() == pytest.approx([273.0, 303.0, 333.0])
    assert got.periods.tolist() == pytest.approx([30.0, 30.0, 30.0])
    zc = make_receiver("zero-crossing", settle_periods=0).receive(t, w, window)[0]
    assert zc.periods.tolist() == pytest.approx([30.0, 30.0])


def test_settling_drops_the_straddling_interval_only_when_others_remain():
    """Period 47: a window with one crossing keeps its one interval (status "unsettled",
    settle_periods = 1); a window with three drops the first and is "ok"."""
    T = 47.0
    t, w = square_width(T, 0.3, 1000.0)
    rx = make_receiver("crossing-times")                 # settle_periods = 1
    c = rx.receive(t, w, np.array([[0.0, 1000.0]])).crossings
    one = [c[5] + 0.1 * T, c[5] + 1.3 * T]               # holds c[6] only
    three = [c[6] + 0.1 * T, c[6] + 3.3 * T]             # holds c[7], c[8], c[9]
    a, b = rx.receive(t, w, np.array([one, three]))
    assert a.status == "unsettled" and a.period == pytest.approx(T)
    assert b.status == "ok" and b.used.size == 2 and b.period == pytest.approx(T)
    # the zero-crossing receiver cannot measure the one-crossing window
    assert np.isnan(make_receiver("zero-crossing").receive(t, w, np.array([one]))[0].period)


def test_a_gap_in_the_oscillation_is_not_a_period():
    """Ups every 40 with three missing (an interval of 160 = 4 typical periods > 2.5)."""
    ups = [3.0 + 40 * k for k in range(25) if k not in (10, 11, 12)]
    t, w = pulses(ups, 1100.0)
    got = make_receiver("crossing-times", settle_periods=0).receive(
        t, w, np.array([[400.0, 600.0]]))[0]
    assert got.crossings.tolist() == pytest.approx([523.0, 563.0])
    assert got.periods.tolist() == pytest.approx([40.0])   # 523 - 363 = 160 left out
