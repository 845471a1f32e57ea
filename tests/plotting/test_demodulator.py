"""Pictures of the demodulator (hgchan.plotting.demodulator, the frequency panel of
hgchan.plotting.transmission): the files are PNGs, and the numbers drawn are checkable
without the figure code: the eye diagram of a square wave of known period is that period
at known phases, the histograms are numpy's, the thresholds are the formula at the
midpoints between levels (hgchan.physics directly) and reproduce the decoder's decisions.
"""

from __future__ import annotations

import doctest

import numpy as np
import pytest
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
    from hgchan.physics.periods import strong_coupling_period

    tx = prr["formula"]
    th = decision_thresholds(tx)
    assert th.exact
    np.testing.assert_allclose(th.strain, [0.1, 0.3])
    s = tx.scene
    expect = [strong_coupling_period(E, A=s.A, B=s.B, Y_star=s.Y_star, Phi_inf=s.Phi_inf,
                                     m=s.m, weighting="paper", kappa1=s.kappa1,
                                     kappa2=s.kappa2, rate_law=s.rate_law, ell=s.ell)
              for E in (0.1, 0.3)]
    np.testing.assert_allclose(th.period, expect, rtol=1e-12)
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


@pytest.mark.parametrize("kind", ["formula", "calibrated"])
def test_send_pictures_are_pngs(prr, kind, tmp_path):
    tx = prr[kind]
    for f, name in ((plot_eye, "eye.png"), (plot_decisions, "dec.png"),
                    (plot_transmission, "tx.png")):
        assert_png(f(tx, tmp_path / name))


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
