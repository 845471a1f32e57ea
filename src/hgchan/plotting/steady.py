"""Steady oscillation at a constant strain (``hgchan simulate``): Y and widths of both
gels, and their phase plane."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from hgchan.plotting.figure import GEL_COLORS, LEGEND_STYLE, pyplot, save_figure

if TYPE_CHECKING:
    from hgchan.analysis.steady import SteadyState

__all__ = ["plot_steady"]


def plot_steady(state: SteadyState, path: str | Path) -> Path:
    """Y1, Y2 vs tau; widths vs tau; the Y-X phase plane of both gels."""
    plt = pyplot()
    tr = state.trace
    fig = plt.figure(figsize=(11, 6), constrained_layout=True)
    grid = fig.add_gridspec(2, 2, width_ratios=(2, 1))
    ax_y = fig.add_subplot(grid[0, 0])
    ax_w = fig.add_subplot(grid[1, 0], sharex=ax_y)
    ax_p = fig.add_subplot(grid[:, 1])
    for i, (label, sp) in enumerate((("gel 1 (receiver)", state.gel1),
                                     ("gel 2 (sender)", state.gel2))):
        color = GEL_COLORS[i]
        ax_y.plot(tr.t, tr.Y[:, i], color=color, lw=1,
                  label=f"Y{i + 1} {label}, T = {sp.mean:.4g}")
        ax_w.plot(tr.t, tr.width[:, i], color=color, lw=1, label=f"a{i + 1}")
        ax_p.plot(tr.X[:, i], tr.Y[:, i], color=color, lw=0.8, label=f"gel {i + 1}")
    for ax in (ax_y, ax_w):
        ax.axvspan(0.0, state.settle, color="0.93", zorder=-1)
    ax_y.axhline(state.scene.Y_star, color="0.5", ls=":", lw=0.8, label="Y*")
    ax_y.set_ylabel("Y")
    ax_y.legend(**LEGEND_STYLE)
    ax_w.set_ylabel("width a / a0")
    ax_w.set_xlabel("tau (units of t_react); shaded: settling, not measured")
    ax_w.legend(**LEGEND_STYLE)
    ax_p.set_xlabel("X")
    ax_p.set_ylabel("Y")
    ax_p.set_title("phase plane", fontsize=9)
    ax_p.legend(fontsize=8)
    lock = "locked" if state.locked else "not locked"
    fig.suptitle(f"scene {state.scene.name}, Q = {state.scene.coupling:g}, "
                 f"E = {state.strain:g}: {lock}, T1/T2 = {state.ratio:.4g}")
    return save_figure(fig, path)
