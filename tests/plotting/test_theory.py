"""``hgchan compare-receivers --theory-plot FILE``: the PNG is valid and the points it draws
are the numbers the command reports (--json), read off the very figure the command drew.
The reported numbers are checked against their definitions here: SER = errors/symbols,
the theory's SER = the mean of the per-level P_j for equiprobable symbols
(hgchan.analysis.theory), and every measured SER inside its own 95 % interval."""

import json

import numpy as np
import pytest
from typer.testing import CliRunner

import hgchan.plotting.theory as theory_plot
from hgchan.cli import app

N = 60


@pytest.fixture(scope="module")
def drawn(tmp_path_factory):
    out = tmp_path_factory.mktemp("theory") / "theory.png"
    figures = []
    original = theory_plot.save_figure

    def keep(fig, path, **kw):
        def xy(line):
            return (np.asarray(line.get_xdata(), float), np.asarray(line.get_ydata(), float))

        figures.append([([(line.get_label(), *xy(line)) for line in ax.get_lines()],
                         [(c.get_label(), xy(c.lines[0]), [xy(cap) for cap in c.lines[1]])
                          for c in ax.containers]) for ax in fig.axes])
        return original(fig, path, **kw)

    mp = pytest.MonkeyPatch()
    mp.setattr(theory_plot, "save_figure", keep)
    try:
        result = CliRunner().invoke(app, [
            "compare-receivers", "-n", str(N), "--set", "dtau=60", "--set",
            "measurement_noise=0.05", "--receivers", "zero-crossing,crossing-times",
            "--decoders", "formula", "--theory-plot", str(out), "--json"])
    finally:
        mp.undo()
    assert result.exit_code == 0, result.output
    assert len(figures) == 1
    return out, json.loads(result.stdout), figures[0]


def _line(lines, label):
    return next((x, y) for name, x, y in lines if name.startswith(label))


def test_png_is_written(drawn):
    out, report, _ = drawn
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000
    assert report["theory_plot"] == str(out)


def test_reported_numbers_follow_their_definitions(drawn):
    _, report, _ = drawn
    th = report["theory"]
    assert th["ser"] == pytest.approx(np.mean([r["p_error"] for r in th["levels"]]))
    for r in report["rows"]:
        assert r["ser"] == pytest.approx(r["errors"] / N)
        assert r["ser_low"] <= r["ser"] <= r["ser_high"]


def test_plotted_points_are_the_reported_numbers(drawn):
    _, report, axes = drawn
    th, rows = report["theory"], report["rows"]
    (left, _), (right, bars) = axes[0], axes[1]
    _, core = _line(left, "P(error), core")
    _, full = _line(left, "P(error), full")
    _, eras = _line(left, "erasures")
    np.testing.assert_allclose(core, [r["p_error"] for r in th["levels"]])
    np.testing.assert_allclose(full, [r["p_error_std"] for r in th["levels"]])
    np.testing.assert_allclose(eras, [r["erasures"] for r in th["levels"]])
    _, y_core = _line(right, "theory, core")
    _, y_full = _line(right, "theory, full spread")
    assert set(y_core) == {th["ser"]} and set(y_full) == {th["ser_std"]}
    # measured pairs: the errorbar's markers at the SER, its caps at the interval's ends;
    # pairs with zero errors: upper bounds at the interval's upper end
    xs = {f"{r['receiver']} / {r['decoder']}": k for k, r in enumerate(rows)}
    measured = [r for r in rows if r["errors"] > 0]
    bounds = [r for r in rows if r["errors"] == 0]
    assert measured  # 5 % noise at dtau = 60: the zero-crossing receiver errs
    (label, (x, y), caps), = bars
    assert label.startswith("measured")
    np.testing.assert_allclose(x, [xs[f"{r['receiver']} / {r['decoder']}"] for r in measured])
    np.testing.assert_allclose(y, [r["ser"] for r in measured])
    ends = np.sort(np.concatenate([c[1] for c in caps]))
    np.testing.assert_allclose(ends, np.sort([v for r in measured
                                              for v in (r["ser_low"], r["ser_high"])]))
    if bounds:
        _, y_bound = _line(right, "0 errors")
        np.testing.assert_allclose(y_bound, [r["ser_high"] for r in bounds])


def test_a_theory_plot_without_a_format_is_refused_before_running(tmp_path):
    result = CliRunner().invoke(app, ["compare-receivers", "-n", "3", "--theory-plot",
                                      str(tmp_path / "theory.txt")])
    assert result.exit_code == 2
    assert "theory_plot" in result.output and "theory.txt" in result.output


def test_doctests():
    import doctest

    result = doctest.testmod(theory_plot)
    assert result.failed == 0 and result.attempted >= 1
