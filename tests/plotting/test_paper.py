"""Figure 2 of ``hgchan paper`` (hgchan.plotting.paper): the composition panels draw the X
and Y profiles across the whole container at times over the last period. Checked on
synthetic profiles whose values are known (no simulation): X = tau + x, Y = 2 tau - x."""

import numpy as np

from hgchan.plotting.figure import save_figure
from hgchan.plotting.paper import fig2_figure, profile_picks

ELL, N = 25.0, 6


def _data(period=20.0):
    snaps = np.arange(0.0, 101.0, 1.0)
    x = np.concatenate([np.linspace(0.05, 0.95, N), np.linspace(1.5, 23.5, N),
                        np.linspace(24.05, 24.95, N)])
    phi = np.where((x < 1) | (x > 24), 1.5, np.nan)
    profiles = [{"x": x, "X": s + x, "Y": 2 * s - x, "Phi": phi} for s in snaps]
    t = np.linspace(0, 100, 201)
    width = np.column_stack([np.ones_like(t), np.ones_like(t)])
    return {"t": t, "width": width, "Y_walls": np.column_stack([t, t]), "snapshot_t": snaps,
            "profiles": profiles, "ell": ELL, "period": period}


def test_composition_panels_show_x_and_y_across_the_container(tmp_path):
    fig = fig2_figure(_data())
    axes = fig.axes
    for ax, species in ((axes[1], "Y"), (axes[2], "X")):
        assert ax.get_ylabel() == f"{species}(x)"
        lines = ax.get_lines()
        assert len(lines) == 4  # four times over the last period
        taus = []
        for line in lines:
            x, y = line.get_xdata(), line.get_ydata()
            assert x.min() < 0.1 and x.max() > ELL - 0.1  # gel 1, water, gel 2
            tau = float(line.get_label().split("=")[1])
            taus.append(tau)
            expected = tau + x if species == "X" else 2 * tau - x
            np.testing.assert_allclose(y, expected)
        # the last period of the run (100 - 20 .. 100), snapshots 1 tau apart
        assert min(taus) == 80 and max(taus) == 100
    out = save_figure(fig, tmp_path / "fig2.png")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_profile_picks_without_a_period_take_the_last_snapshots():
    assert profile_picks(np.arange(10.0), float("nan")).tolist() == [6, 7, 8, 9]
    assert profile_picks(np.empty(0), 5.0).size == 0


def test_doctests():
    import doctest

    import hgchan.analysis.paper.claims as claims
    import hgchan.analysis.paper.runners as runners
    import hgchan.plotting.paper as paper

    for module in (paper, claims, runners):
        result = doctest.testmod(module)
        assert result.failed == 0 and result.attempted >= 1
