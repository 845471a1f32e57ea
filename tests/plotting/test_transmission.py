"""The send figure (hgchan.plotting.transmission) on two real transmissions of "PRR"
through the paper's channel: the frequency track is the receiver's own (pll) or the
analytic signal's (zero-crossing), and it counts the cycles between a window's crossings;
panels (a) and (b) draw the schedule and the widths sent."""

import numpy as np
import pytest

import hgchan
from hgchan.plotting.transmission import frequency_track, transmission_figure


@pytest.fixture(scope="module")
def sends():
    return {rx: hgchan.send("PRR", receiver=rx) for rx in ("zero-crossing", "pll")}


@pytest.mark.parametrize("rx,source", [("zero-crossing", "analytic signal (Hilbert)"),
                                        ("pll", "pll receiver")])
def test_the_frequency_counts_the_cycles_of_each_window(sends, rx, source):
    """The frequency integrates to the phase in cycles: over a settled window, from its
    first to its last crossing, the oscillation makes one cycle per period between them,
    so the integral of f equals their number (to 3 % of a cycle each: the track is a
    smoothed estimate, and the zero-crossing's crossings are not the phase's passages)."""
    tx = sends[rx]
    t, f, label = frequency_track(tx)
    assert label == source and t.size == f.size > 100
    checked = 0
    for wp in tx.window_periods.windows:
        if wp.status != "ok" or wp.crossings.size < 3:
            continue
        a, b = wp.crossings[0], wp.crossings[-1]
        inside = (t >= a) & (t <= b)
        cycles = np.trapezoid(f[inside], t[inside])
        n = wp.crossings.size - 1
        assert cycles == pytest.approx(n, abs=0.03 * n), (wp.index, cycles, n)
        checked += 1
    assert checked >= 5


def test_panels_a_and_b_draw_the_schedule_and_the_widths(sends):
    import matplotlib.pyplot as plt

    tx = sends["zero-crossing"]
    fig = transmission_figure(tx)
    try:
        assert len(fig.axes) == 4                        # the reduced model: no kymograph
        ax_e, ax_w = fig.axes[:2]
        sent = next(line for line in ax_e.lines if line.get_label() == "E sent")
        assert np.array_equal(sent.get_xdata(), tx.schedule.switch_times)
        assert np.array_equal(sent.get_ydata()[:-1], tx.schedule.levels)
        a1, a2 = ax_w.lines[:2]
        assert np.array_equal(a1.get_ydata(), tx.trace.width[:, 0])
        assert np.array_equal(a2.get_ydata(), tx.trace.width[:, 1])
    finally:
        plt.close(fig)
