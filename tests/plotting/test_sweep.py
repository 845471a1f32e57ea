"""The report's SER plots draw a cell without errors as an upper bound: at the upper end of
its 95 % interval (for the Clopper-Pearson interval with 0 errors in n symbols,
1 - 0.025^(1/n), solved by hand from P(0 errors) = (1 - p)^n = 0.025), marked as a bound;
never at a floor such as 0.5/n as if measured."""

from __future__ import annotations

import doctest

import numpy as np
import pytest

import hgchan.plotting.sweep as sweep_plots
from hgchan.analysis.report import Report
from hgchan.analysis.statistics import clopper_pearson_interval

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def cell(Q, dtau, errors, n):
    iv = clopper_pearson_interval(errors, n)
    return {"Q": Q, "dtau": dtau, "symbols": n, "errors": errors, "ser": iv.estimate,
            "ser_low": iv.low, "ser_high": iv.high}


@pytest.fixture
def report():
    cells = [cell(Q, dtau, e, n) for Q, dtau, e, n in (
        (10.0, 50.0, 120, 400), (10.0, 100.0, 3, 2000), (10.0, 150.0, 0, 3000),
        (40.0, 50.0, 40, 400), (40.0, 100.0, 0, 600), (40.0, 150.0, 0, 5000))]
    return Report(run={"scene_name": "s", "protocol_name": "p"}, axes=["Q", "dtau"],
                  time_axis="dtau", target_ser=1e-2, criterion="upper",
                  ci="clopper-pearson", t_react=None, rows=[], cells=cells)


def test_doctests():
    assert doctest.testmod(sweep_plots).failed == 0


def test_zero_error_cells_are_drawn_at_their_upper_bound(report, tmp_path, monkeypatch):
    figures = {}
    save = sweep_plots.save_figure

    def keep(fig, path, **kw):
        figures[path.name] = [(ax, [(line.get_gid(), line.get_xydata()) for line in ax.lines],
                               [t.get_text() for t in ax.texts]) for ax in fig.axes]
        return save(fig, path, **kw)

    monkeypatch.setattr(sweep_plots, "save_figure", keep)
    written = sweep_plots.write_plots(report, tmp_path)
    for path in written:
        assert path.read_bytes()[:8] == PNG_MAGIC

    def upper(n):  # Clopper-Pearson, 0 errors in n, 95 %: (1 - p)^n = 0.025
        return 1 - 0.025 ** (1 / n)

    for n in (600, 3000, 5000):
        assert clopper_pearson_interval(0, n).high == pytest.approx(upper(n), rel=1e-9)

    _, lines, _ = figures["ser_vs_dtau.png"][0]
    bounds = np.concatenate([xy for gid, xy in lines if gid == "upper bound"])
    measured = np.concatenate([xy for gid, xy in lines if gid == "measured"])
    expect_bounds = {(150.0, upper(3000)), (100.0, upper(600)), (150.0, upper(5000))}
    assert len(bounds) == 3
    for x, y in bounds:
        assert any(x == ex and y == pytest.approx(ey, rel=1e-9) for ex, ey in expect_bounds)
    np.testing.assert_allclose(sorted(measured[:, 1]), sorted([120 / 400, 3 / 2000,
                                                               40 / 400]))
    assert not np.any(np.isclose(bounds[:, 1][:, None],
                                 [0.5 / 3000, 0.5 / 600, 0.5 / 5000]))  # no floor

    # the heatmap writes the bound with "≤" and the measured SER without
    _, _, texts = figures["ser_heatmap.png"][0]
    assert f"≤{upper(600):.2g}" in texts and f"≤{upper(5000):.2g}" in texts
    assert f"{3 / 2000:.2g}" in texts
    assert sum(t.startswith("≤") for t in texts) == 3
