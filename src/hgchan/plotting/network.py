"""Figures of a network run: the gel widths along the network over time (a kymograph) and
the period of every gel over time, with the sender's strain."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np


def plot_network(tx: Any, path: str | Path) -> Path:
    """Three panels: the held gels' strain; the width of every gel along the network (gels
    in graph order from the first sender) against time; every gel's period (the differences
    of its located deswelling times) against time. Returns the path written."""
    from hgchan.network.diagnostics import period_track
    from hgchan.plotting.figure import pyplot, save_figure

    plt = pyplot()

    net, tr = tx.scene, tx.trace
    hops = net.hops(net.senders[0])
    order = sorted(range(net.n), key=lambda i: (hops.get(i, 0), i))
    # the colour bar has a grid column of its own beside the kymograph: taken from the
    # kymograph's panel (fig.colorbar(ax=...)) it narrowed that panel, and its time axis no
    # longer lined up with the strain and the periods above and below (found by review)
    fig = plt.figure(figsize=(10, 9))
    spec = fig.add_gridspec(3, 2, height_ratios=[1, 2, 2], width_ratios=[60, 1],
                            wspace=0.02)
    first = fig.add_subplot(spec[0, 0])
    axes = [first, fig.add_subplot(spec[1, 0], sharex=first)]
    cax = fig.add_subplot(spec[1, 1])
    axes.append(fig.add_subplot(spec[2, 0], sharex=first))
    for ax in axes[:2]:
        ax.tick_params(labelbottom=False)
    for i in range(net.n):
        if net.gels[i].held:
            axes[0].step(tr.t, tr.strain[:, i], where="post", label=net.names[i])
    axes[0].set_ylabel("strain E")
    axes[0].legend(loc="upper right", fontsize=8)
    grid = np.linspace(tr.t[0], tr.t[-1], 1200)
    image = np.array([np.interp(grid, tr.t, tr.width[:, i]) for i in order])
    mesh = axes[1].pcolormesh(grid, np.arange(net.n), image, shading="nearest",
                              cmap="viridis")
    axes[1].set_yticks(range(net.n), [net.names[i] for i in order], fontsize=8)
    axes[1].set_ylabel("gel (hops from the sender)")
    fig.colorbar(mesh, cax=cax, label="width / a0")
    for i in order:
        t, T = period_track(tr, i)
        axes[2].plot(t, T, ".-", ms=3, lw=0.8, label=net.names[i])
    axes[2].set_ylabel("period (tau)")
    axes[2].set_xlabel("tau")
    axes[2].legend(loc="upper right", fontsize=7, ncol=max(1, net.n // 6))
    fig.suptitle(f"{net.name}: {', '.join(repr(t) for t in tx.texts)}")
    fig.tight_layout()
    return save_figure(fig, path)
