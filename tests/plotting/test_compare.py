"""The full-against-reduced figure (hgchan.plotting.compare) draws the series it is given:
the figure is caught before it is saved and its lines compared with the inputs; a real
save writes a PNG."""

from types import SimpleNamespace

import numpy as np

from hgchan.plotting import compare

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def result():
    t = np.linspace(0.0, 100.0, 51)
    full = SimpleNamespace(t=t, extra={"Y_walls": np.column_stack([t, np.sin(t), t])},
                           width=np.column_stack([1 + 0.1 * np.cos(t), np.ones_like(t)]))
    tr = t[::2]
    red = SimpleNamespace(t=tr, Y=np.column_stack([tr, np.sin(tr) + 0.01]),
                          width=np.column_stack([1 + 0.1 * np.cos(tr), np.ones_like(tr)]))
    return SimpleNamespace(full=full, reduced=red, Q_used=12.5, storage=True,
                           scene=SimpleNamespace(name="demo"), strain=0.2,
                           full_period=47.1234, reduced_period=46.9)


def test_the_figure_draws_its_inputs(tmp_path, catch_figures):
    caught = catch_figures(compare)
    r = result()
    compare.plot_comparison(r, tmp_path / "c.png")
    (fig,) = caught
    ax_y, ax_w = fig.axes
    (yf, yr), (wf, wr) = ax_y.lines, ax_w.lines
    assert np.array_equal(yf.get_ydata(), r.full.extra["Y_walls"][:, 1])   # Y at x = ell
    assert np.array_equal(yr.get_xdata(), r.reduced.t)
    assert np.array_equal(yr.get_ydata(), r.reduced.Y[:, 1])               # Y2
    assert np.array_equal(wf.get_ydata(), r.full.width[:, 0])               # gel 1's width
    assert np.array_equal(wr.get_ydata(), r.reduced.width[:, 0])
    assert "Q = 12.5, storage" in yr.get_label()
    assert fig._suptitle.get_text() == ("scene demo, E = 0.2: periods full 47.12, "
                                       "reduced 46.9")


def test_a_real_save_is_a_png(tmp_path):
    assert compare.plot_comparison(result(), tmp_path / "c.png").read_bytes()[:8] == \
        PNG_MAGIC
