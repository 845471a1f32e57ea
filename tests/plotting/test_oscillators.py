"""The ``t1_t2_plot`` figure (hgchan.plotting.oscillators.plot_locking) draws the analysis
it is given beside the supplement's asymptotics: simulated T2, T1 and T1/T2 as points,
the predictions (hgchan.physics.locking, tested in tests/physics/test_locking.py) as
lines over the Q range, the integer plateaus and the band without oscillation. An
analysis is built here by hand; the figure is caught before the save. (The stability and
spectrum figures are drawn by ``hgchan analyze ... --plot`` in tests/cli/test_analyze.py.)"""

from types import SimpleNamespace

import numpy as np
import pytest

from hgchan.physics.locking import locking_ratio
from hgchan.plotting import oscillators


def point(Q, T1, T2, oscillating=True):
    return SimpleNamespace(Q=Q, T1=T1, T2=T2, ratio=T1 / T2, oscillating=oscillating)


@pytest.fixture
def analysis():
    points = [point(0.01, 30.0, 10.0), point(0.1, 40.0, 10.0), point(1.0, 38.0, 9.5),
              point(3.0, np.nan, np.nan, oscillating=False),
              point(5.0, np.nan, np.nan, oscillating=False)]
    return SimpleNamespace(points=points, k=10.0, A=1.0, B=50.0,
                           plateaus=[SimpleNamespace(n=4, Q_lo=0.1, Q_hi=1.0)])


def test_the_panels_draw_the_analysis_and_the_asymptotics(tmp_path, catch_figures,
                                                          analysis):
    caught = catch_figures(oscillators)
    oscillators.plot_locking(analysis, tmp_path / "t.png")
    (fig,) = caught
    ax1, ax2, ax3 = fig.axes
    pred_T2, sim_T2 = ax1.lines
    dense = np.geomspace(0.01, 5.0, 600)                  # the positive Q range
    assert np.allclose(pred_T2.get_xdata(), dense)
    for i in (0, 299, 599):                               # the prediction at eps = 1/B
        assert pred_T2.get_ydata()[i] == pytest.approx(
            locking_ratio(float(dense[i]), 10.0, 1.0, 1 / 50.0).T2)
    q = [p.Q for p in analysis.points]
    assert list(sim_T2.get_xdata()) == q
    assert np.array_equal(sim_T2.get_ydata(), [p.T2 for p in analysis.points],
                          equal_nan=True)
    sim_T1 = ax2.lines[1]
    assert np.array_equal(sim_T1.get_ydata(), [p.T1 for p in analysis.points],
                          equal_nan=True)
    ratio = ax3.lines[1]
    assert list(ratio.get_ydata()[:3]) == [3.0, 4.0, 4.0]
    (band,) = ax3.collections[:1]                         # the plateau n = 4 over 0.1..1
    assert band.get_segments()[0].tolist() == [[0.1, 4.0], [1.0, 4.0]]
    (span,) = ax1.patches                                 # no oscillation: 3 to 5
    x0, x1 = span.get_path().transformed(span.get_patch_transform()).get_extents().intervalx
    assert (x0, x1) == pytest.approx((3.0, 5.0))
    assert "eps = 1/50, k = 10" in ax1.get_title(loc="left")
