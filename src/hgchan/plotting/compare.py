"""The paper's compare_full_model figure (``hgchan compare``)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from hgchan.plotting.figure import LEGEND_STYLE, pyplot, save_figure

__all__ = ["plot_comparison"]


def plot_comparison(result: Any, path: str | Path) -> Path:
    """The paper's compare_full_model figure: Y at x = ell (full) and Y2 (reduced), and the
    receiver widths of both models."""
    plt = pyplot()
    full, red = result.full, result.reduced
    fig, (ax_y, ax_w) = plt.subplots(2, 1, sharex=True, figsize=(10, 6),
                                     constrained_layout=True)
    ax_y.plot(full.t, full.extra["Y_walls"][:, 1], color="k", lw=1.2, label="full: Y at x = ell")
    ax_y.plot(red.t, red.Y[:, 1], color="tab:red", ls="--", lw=1.2,
              label=f"reduced: Y2 (Q = {result.Q_used:g}"
                    f"{', storage' if result.storage else ''})")
    ax_y.set_ylabel("Y")
    ax_y.legend(**LEGEND_STYLE)
    ax_w.plot(full.t, full.width[:, 0], color="k", lw=1, label="full: a1")
    ax_w.plot(red.t, red.width[:, 0], color="tab:red", ls="--", lw=1, label="reduced: a1")
    ax_w.set_ylabel("width a1 / a0")
    ax_w.set_xlabel("tau (units of t_react)")
    ax_w.legend(**LEGEND_STYLE)
    fig.suptitle(f"scene {result.scene.name}, E = {result.strain:g}: periods full "
                 f"{result.full_period:.4g}, reduced {result.reduced_period:.4g}")
    return save_figure(fig, path)
