"""The steady-oscillation figure (hgchan.plotting.steady) draws the state it is given:
Y and width of both gels over tau, their X-Y phase plane, the threshold Y*, and the
periods in the labels. The figure is caught before the save."""

from types import SimpleNamespace

import numpy as np

from hgchan.plotting import steady


def state():
    t = np.linspace(0.0, 300.0, 301)
    X = np.column_stack([1 + np.cos(t / 7), 1 + np.cos(t / 7 + 1)])
    Y = np.column_stack([5 + np.sin(t / 7), 5 + np.sin(t / 7 + 1)])
    width = np.column_stack([np.where(Y[:, 0] > 5, 2 / 3, 1.0), np.ones_like(t)])
    return SimpleNamespace(trace=SimpleNamespace(t=t, X=X, Y=Y, width=width),
                           gel1=SimpleNamespace(mean=43.98), gel2=SimpleNamespace(mean=44.0),
                           settle=100.0, strain=0.2, locked=True, ratio=0.99955,
                           scene=SimpleNamespace(Y_star=5.0, name="demo", coupling=40.0))


def test_the_panels_hold_the_states_series(tmp_path, catch_figures):
    caught = catch_figures(steady)
    s = state()
    steady.plot_steady(s, tmp_path / "s.png")
    (fig,) = caught
    ax_y, ax_w, ax_p = fig.axes
    y1, y2, threshold = ax_y.lines
    assert np.array_equal(y1.get_ydata(), s.trace.Y[:, 0]) and "T = 43.98" in y1.get_label()
    assert np.array_equal(y2.get_ydata(), s.trace.Y[:, 1]) and "T = 44" in y2.get_label()
    assert set(threshold.get_ydata()) == {5.0}                        # Y*
    assert [np.array_equal(line.get_ydata(), s.trace.width[:, i])
            for i, line in enumerate(ax_w.lines)] == [True, True]
    for i, line in enumerate(ax_p.lines):                             # phase plane: X, Y
        assert np.array_equal(line.get_xdata(), s.trace.X[:, i])
        assert np.array_equal(line.get_ydata(), s.trace.Y[:, i])
    assert fig._suptitle.get_text() == ("scene demo, Q = 40, E = 0.2: locked, "
                                       "T1/T2 = 0.9996")
