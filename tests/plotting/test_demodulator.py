"""Pictures of the demodulator (hgchan.plotting.demodulator, the frequency panel of
hgchan.plotting.transmission): the files are PNGs, and the numbers drawn are checkable
without the figure code: the eye diagram of a square wave of known period is that period
at known phases, the histograms are numpy's, the thresholds are the formula at the
midpoints between levels (the paper's formula written out in the test, and its values by
hand) and reproduce the decoder's decisions; the pictures ``send`` writes draw the
transmission's numbers (eye points recomputed in the test, histogram counts, threshold and
level lines, strain sent and widths).
"""

from __future__ import annotations

import doctest

import numpy as np
import pytest
from _paper import BY_HAND, paper_period  # tests/helpers/_paper.py: written out by hand
from _signals import square_width  # tests/helpers/_signals.py (PHASE = its phase, 3.1)
from typer.testing import CliRunner

import hgchan.plotting.demodulator as demod
from hgchan.cli import app
from hgchan.plotting.demodulator import (Thresholds, decision_thresholds, decisions_figure,
                                         eye_figure, eye_points, plot_decisions, plot_eye)
from hgchan.plotting.figure import save_figure
from hgchan.plotting.transmission import (TRACK_POINTS, plot_transmission,
                                          transmission_figure)
from hgchan.receiver import make_receiver

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
T, SLOT, PHASE = 50.0, 250.0, 3.1


def assert_png(path):
    data = path.read_bytes()
    assert len(data) > 1000 and data[:8] == PNG_MAGIC


def test_doctests():
    assert doctest.testmod(demod).failed == 0


def test_eye_of_a_square_wave_is_its_period_at_known_phases(tmp_path):
    # upward jumps at PHASE + k T: the period ending at jump k (k >= 1) is T, at the phase
    # (PHASE + k T) mod SLOT, in slot floor((PHASE + k T) / SLOT)
    edges = np.arange(5) * SLOT
    symbols = np.array([2, 0, 1, 1])
    t, w = square_width(T, 0.05, edges[-1])
    out = make_receiver("zero-crossing").receive(t, w, np.column_stack([edges[:-1],
                                                                        edges[1:]]))
    pts = eye_points(out.crossings, edges, symbols)
    ups = PHASE + T * np.arange(1, 19)  # square_width jumps up at k < 19 (19 T + 3.1 < 1000)
    np.testing.assert_allclose(pts.period, T, rtol=1e-12)
    np.testing.assert_allclose(pts.phase, np.mod(ups, SLOT), atol=1e-9)
    np.testing.assert_array_equal(pts.symbol, symbols[(ups // SLOT).astype(int)])

    th = Thresholds(np.array([0.1, 0.3]), np.array([46.0, 35.0]), True, "test")
    fig = eye_figure(pts, th, slot=SLOT, radix=3)
    ax = fig.axes[0]
    drawn = [line for line in ax.lines if line.get_marker() == "o"]
    assert len(drawn) == 3
    for d, line in enumerate(drawn):  # one line per symbol, in symbol order
        xy = line.get_xydata()
        np.testing.assert_allclose(xy[:, 1], T)
        np.testing.assert_allclose(xy[:, 0], pts.phase[pts.symbol == d])
    flat = sorted(line.get_ydata()[0] for line in ax.lines if line.get_marker() != "o")
    assert flat == [35.0, 46.0]
    assert_png(save_figure(fig, tmp_path / "eye.png"))


def test_decision_histograms_are_numpys_counts(tmp_path):
    rng = np.random.default_rng(1)
    levels = np.array([0.0, 0.2, 0.4])
    sent = rng.integers(0, 3, 300)
    strain = levels[sent] + rng.normal(0, 0.03, sent.size)
    strain[:7] = np.nan  # erasures: not in the histograms
    th = Thresholds(np.array([0.1, 0.3]), np.array([46.0, 35.0]), True, "test")
    fig = decisions_figure(strain, sent, th, radix=3, levels=levels, bins=30)
    ax = fig.axes[0]
    by_symbol = {}
    for patch in ax.patches:
        by_symbol.setdefault(patch.get_facecolor(), []).append(patch)
    assert len(by_symbol) == 3
    # common bins: the range of the estimates and the levels, padded by 5 % each side
    span = np.concatenate([strain[np.isfinite(strain)], levels])
    pad = 0.05 * np.ptp(span)
    edges = np.linspace(span.min() - pad, span.max() + pad, 31)
    for d, patches in enumerate(by_symbol.values()):
        mine = strain[(sent == d) & np.isfinite(strain)]
        expect, _ = np.histogram(mine, edges)
        np.testing.assert_array_equal([p.get_height() for p in patches], expect)
        np.testing.assert_allclose([p.get_x() for p in patches], edges[:-1])
    red = sorted(line.get_xdata()[0] for line in ax.lines if line.get_color() == "tab:red")
    assert red == [0.1, 0.3]
    assert_png(save_figure(fig, tmp_path / "dec.png"))


@pytest.fixture(scope="module")
def prr():
    from hgchan.link import send
    from hgchan.protocols import load_protocol
    from hgchan.scenes import load_scene

    sc, pr = load_scene("paper-send-signal"), load_protocol("paper-ternary")
    return {"formula": send("PRR", sc, pr),
            "calibrated": send("PRR", sc, pr, decoder="calibrated", receiver="hilbert")}


def classify(period, thresholds):
    """Symbol by period thresholds; the period falls with the strain (paper-ternary levels
    0, 0.2, 0.4 give 56, 42, 32 tau), so symbol d lies below threshold d - 1."""
    return np.where(np.isfinite(period), np.sum(period[:, None] < thresholds[None, :],
                                                 axis=1), -1)


def test_formula_thresholds_are_the_formula_at_the_midpoints(prr):
    tx = prr["formula"]
    th = decision_thresholds(tx)
    assert th.exact
    # paper-ternary's levels 0, 0.2, 0.4: the snap-to-nearest boundaries are the midpoints
    assert list(tx.protocol.levels) == [0.0, 0.2, 0.4]
    np.testing.assert_allclose(th.strain, [0.1, 0.3])
    s = tx.scene
    # the paper's send-signal figure: A = 1, B = 15, Y* = 5, Phi_inf = 1.5, stiff sender
    assert (s.A, s.B, s.Y_star, s.Phi_inf, s.m) == (1.0, 15.0, 5.0, 1.5, float("inf"))
    assert (s.kappa1, s.kappa2, s.rate_law) == (1.0, 1.0, "linear")
    by_hand = [BY_HAND[0.1], BY_HAND[0.3]]  # worked out in _paper.paper_period's docstring
    written = [paper_period(E, A=1.0, B=15.0, Y_star=5.0, Phi_inf=1.5) for E in (0.1, 0.3)]
    np.testing.assert_allclose(written, by_hand, rtol=2e-7)
    np.testing.assert_allclose(th.period, written, rtol=1e-12)
    # the thresholds are the decoder's boundaries: they give its decisions back
    np.testing.assert_array_equal(classify(tx.decoded.periods, th.period), tx.decoded.symbols)


def test_calibrated_thresholds_are_geometric_means_of_the_learned_periods(prr):
    tx = prr["calibrated"]
    th = decision_thresholds(tx)
    ref = tx.decoded.reference_periods
    np.testing.assert_allclose(th.period, np.sqrt(ref[1:] * ref[:-1]))
    np.testing.assert_array_equal(classify(tx.decoded.periods, th.period), tx.decoded.symbols)
    # strain thresholds: the calibrated decoder's own interpolation of E against T
    np.testing.assert_allclose(th.strain, np.interp(th.period, ref[::-1],
                                                    np.asarray(tx.protocol.levels)[::-1]))


def _saved_figures(monkeypatch):
    """Record each figure the plot_* functions save (then saved as before)."""
    import hgchan.plotting.transmission as trans

    saved = []

    def keep(fig, path, **kw):
        saved.append(fig)
        fig.canvas.draw()  # keep the figure's data after save_figure closes it
        return save_figure(fig, path, **kw)
    monkeypatch.setattr(demod, "save_figure", keep)
    monkeypatch.setattr(trans, "save_figure", keep)
    return saved


def _red_lines(ax, vertical):
    lines = [ln for ln in ax.lines if ln.get_color() == "tab:red"]
    return sorted(float((ln.get_xdata() if vertical else ln.get_ydata())[0]) for ln in lines)


@pytest.mark.parametrize("kind", ["formula", "calibrated"])
def test_send_pictures_are_pngs_of_the_transmissions_numbers(prr, kind, tmp_path,
                                                             monkeypatch):
    tx = prr[kind]
    saved = _saved_figures(monkeypatch)
    for f, name in ((plot_eye, "eye.png"), (plot_decisions, "dec.png"),
                    (plot_transmission, "tx.png")):
        assert_png(f(tx, tmp_path / name))
    eye, dec, whole = saved
    sched = tx.schedule
    sym = np.asarray(sched.symbols)
    edges = np.asarray(sched.switch_times, float)
    # thresholds drawn: paper's formula at the midpoints (by hand, above) or the geometric
    # means of the learned periods
    ref = np.asarray(tx.decoded.reference_periods, float)
    want = [35.04570, 45.97139] if kind == "formula" else sorted(np.sqrt(ref[1:] * ref[:-1]))

    # eye: per symbol, the periods c[i+1] - c[i] of the receiver's events at c[i+1] - t_k
    # of the slot k their end falls in (computed here, loop by loop)
    ax = eye.axes[0]
    np.testing.assert_allclose(_red_lines(ax, vertical=False), want, rtol=1e-6)
    c = np.asarray(tx.window_periods.crossings, float)
    assert c.size > 10
    points = {d: [] for d in range(tx.protocol.radix)}
    for i in range(1, c.size):
        for k in range(sym.size):
            if edges[k] <= c[i] < edges[k + 1]:
                points[int(sym[k])].append((c[i] - edges[k], c[i] - c[i - 1]))
    markers = [ln for ln in ax.lines if ln.get_marker() == "o"]
    assert len(markers) == tx.protocol.radix
    for d, ln in enumerate(markers):
        got = sorted(zip(ln.get_xdata(), ln.get_ydata()))
        np.testing.assert_allclose(got, sorted(points[d]), rtol=1e-12)
        assert f"sent {d} " in ln.get_label() and f"{len(points[d])} periods" in ln.get_label()
    assert sum(len(v) for v in points.values()) >= c.size - 2  # all but the first's

    # decisions: one histogram per sent symbol holding its finite estimates; red lines
    # at the strain thresholds, dotted ones at the levels
    ax = dec.axes[0]
    strain = np.asarray(tx.decoded.strain, float)
    sent = np.asarray(tx.sent_symbols)
    heights = [sum(p.get_height() for p in bars) for bars in ax.containers]
    assert heights == [np.sum(np.isfinite(strain[sent == d])) for d in range(len(heights))]
    assert len(heights) == tx.protocol.radix and sum(heights) > 0
    th_strain = [0.1, 0.3] if kind == "formula" else sorted(decision_thresholds(tx).strain)
    np.testing.assert_allclose(_red_lines(ax, vertical=True), th_strain, rtol=1e-9)
    dotted = sorted(float(ln.get_xdata()[0]) for ln in ax.lines if ln.get_linestyle() == ":")
    assert dotted == [0.0, 0.2, 0.4]

    # transmission: the strain sent is the schedule's levels, the widths the trace's
    ax_e, ax_w = whole.axes[:2]
    step, = [ln for ln in ax_e.lines if ln.get_label() == "E sent"]
    np.testing.assert_array_equal(step.get_xdata(), edges)
    np.testing.assert_array_equal(step.get_ydata()[:-1], np.asarray(sched.levels, float))
    np.testing.assert_array_equal(ax_w.lines[0].get_ydata(), tx.trace.width[:, 0])
    np.testing.assert_array_equal(ax_w.lines[1].get_ydata(), tx.trace.width[:, 1])


def test_frequency_panel_is_the_receivers_track(prr):
    tx = prr["calibrated"]  # hilbert receiver: f(t) at every sample
    fig = transmission_figure(tx)
    ax = fig.axes[2]
    t, f = tx.window_periods.track
    stride = max(1, t.size // TRACK_POINTS)
    line = ax.lines[0]
    np.testing.assert_array_equal(line.get_xdata(), t[::stride])
    np.testing.assert_array_equal(line.get_ydata(), f[::stride])
    import matplotlib.pyplot as plt

    plt.close(fig)


def test_frequency_panel_of_a_zero_crossing_receiver_agrees_with_its_periods(prr):
    # the zero-crossing receiver has no track: the panel shows the analytic signal's
    # frequency; its median over the second half of each message window must be within
    # 10 % of 1 / (the window's median crossing period), an independent estimator. The
    # last window ends the record, where the band-pass sees the edge (hilbert.py): left out
    tx = prr["formula"]
    ax = transmission_figure(tx).axes[2]
    t, f = ax.lines[0].get_xdata(), ax.lines[0].get_ydata()
    for wp in tx.window_periods.windows[:-1]:
        mid = 0.5 * (wp.start + wp.end)
        sel = (t >= mid) & (t < wp.end)
        assert abs(np.median(f[sel]) * wp.period - 1) < 0.1, (wp.index, np.median(f[sel]),
                                                              wp.period)
    import matplotlib.pyplot as plt

    plt.close("all")


runner = CliRunner()


def test_cli_send_writes_eye_and_decisions(tmp_path):
    paths = [tmp_path / n for n in ("sig.png", "eye.png", "dec.png")]
    result = runner.invoke(app, ["send", "PRR", "--plot", str(paths[0]), "--eye",
                                 str(paths[1]), "--decisions", str(paths[2])])
    assert result.exit_code == 0, result.output
    for p in paths:
        assert_png(p)
        assert f"plot: wrote {p}" in result.stdout


def test_cli_bad_eye_path_is_one_line_before_the_run(tmp_path):
    bad = tmp_path / "missing" / "eye.png"
    result = runner.invoke(app, ["send", "PRR", "--eye", str(bad)])
    assert result.exit_code == 2
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and "plot" in lines[0] and str(bad) in lines[0]
