"""The paper's send-signal figure for one :class:`~hgchan.link.Transmission`: strain sent
and recovered, gel widths, the receiver gel's instantaneous frequency, periods (and the full
model's Y(x, tau))."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from hgchan.plotting.figure import GEL_COLORS, LEGEND_STYLE, pyplot, save_figure

if TYPE_CHECKING:
    from hgchan.link import Transmission

__all__ = ["frequency_track", "plot_transmission", "transmission_figure"]


def plot_transmission(tx: Transmission, path: str | Path) -> Path:
    """The figure of :func:`transmission_figure` as a PNG."""
    return save_figure(transmission_figure(tx), path)


#: most points of the frequency track drawn (it is strided down to this)
TRACK_POINTS = 20_000


def frequency_track(tx: Transmission) -> tuple[np.ndarray, np.ndarray, str]:
    r"""``(t, f, source)``: the instantaneous frequency of gel 1's observed width. The
    receiver's own track where it has one (``hilbert``, ``pll``); otherwise the analytic
    signal's, :math:`f = \dot\varphi / 2\pi` (:func:`hgchan.receiver.hilbert.analytic_phase`,
    band-passed around the record's fundamentals). Empty where the width does not
    oscillate."""
    track = tx.window_periods.track
    if track is not None:
        return np.asarray(track[0]), np.asarray(track[1]), f"{tx.receiver} receiver"
    from hgchan.receiver import as_trace
    from hgchan.receiver.hilbert import analytic_phase

    grid, phase, _ = analytic_phase(*as_trace(*tx.observed))
    if grid.size < 2:
        return np.empty(0), np.empty(0), "analytic signal (no oscillation)"
    return grid, np.gradient(phase, grid) / (2.0 * np.pi), "analytic signal (Hilbert)"


def transmission_figure(tx: Transmission) -> Any:
    """Four panels over tau: (a) strain sent and Ê recovered, (b) gel widths (and what the
    receiver's sensor saw, when an observation model is on), (c) the instantaneous
    frequency of gel 1 (:func:`frequency_track`) with each level's reference frequency,
    (d) measured periods with the window estimates and each level's reference period;
    (e) Y(x, tau) on the full model. Returns the figure (not saved)."""
    plt = pyplot()
    sched = tx.schedule
    trace = tx.trace
    levels = np.asarray(tx.protocol.levels, dtype=float)
    windows = tx.window_periods.windows
    n_pre = sched.preamble

    kymo = trace.model == "full" and len(trace.extra.get("snapshot_t", ())) > 1
    fig, axes = plt.subplots(5 if kymo else 4, 1, sharex=True,
                             figsize=(10, 12.5 if kymo else 10), constrained_layout=True)
    ax_e, ax_w, ax_f, ax_t = axes[:4]
    if kymo:
        _kymograph(axes[4], trace, tx.scene.ell)
    # (a) strain
    for e in levels:
        ax_e.axhline(e, color="0.85", lw=0.8, zorder=0)
    steps = np.append(sched.levels, sched.levels[-1])
    ax_e.step(sched.switch_times, steps, where="post", color="k", lw=1.5, label="E sent")
    # one collection per panel, not one artist per window: a 1000-letter message drew
    # 9000 artists and peaked at 622 MB against 233 MB without the plot (a review)
    est = np.asarray(tx.decoded.strain, dtype=float)
    mine = windows[n_pre:n_pre + est.size]
    ok = np.isfinite(est[:len(mine)])
    if ok.any():
        ax_e.hlines(est[:len(mine)][ok], np.array([w.start for w in mine])[ok],
                    np.array([w.end for w in mine])[ok], color="tab:red", lw=2.5,
                    label="Ê recovered")
    if n_pre:
        for ax in (ax_e, ax_w, ax_f, ax_t):
            ax.axvspan(sched.switch_times[0], sched.switch_times[n_pre], color="0.93",
                       zorder=-1)
        ax_e.text(0.5 * sched.switch_times[n_pre], 0.5 * (levels[0] + levels[-1]),
                  "preamble", ha="center", va="center", fontsize=8, color="0.4")
    ax_e.set_ylabel("strain E")
    ax_e.legend(**LEGEND_STYLE)
    ax_e.set_title("(a) strain of the sender gel", loc="left", fontsize=9)

    # (b) widths
    ax_w.plot(trace.t, trace.width[:, 0], color=GEL_COLORS[0], lw=1, label="a1 (receiver)")
    ax_w.plot(trace.t, trace.width[:, 1], color=GEL_COLORS[1], lw=1, label="a2 (sender)")
    from hgchan.receiver.sensor import active_observation

    if active_observation(tx.scene):
        ax_w.plot(tx.observed[0], tx.observed[1], color="0.35", lw=0.6, alpha=0.8,
                  label="a1 as observed")
    ax_w.set_ylabel("width a / a0")
    ax_w.legend(**LEGEND_STYLE)
    seen = ", ".join(active_observation(tx.scene))
    ax_w.set_title("(b) gel widths" + (f" (sensor: {seen})" if seen else ""), loc="left",
                   fontsize=9)

    # (c) instantaneous frequency
    ref = np.asarray(tx.decoded.reference_periods, dtype=float)
    ref_label = "learned" if tx.decoder == "calibrated" else "formula"
    ft, ff, source = frequency_track(tx)
    stride = max(1, ft.size // TRACK_POINTS)
    ax_f.plot(ft[::stride], ff[::stride], color=GEL_COLORS[0], lw=0.8,
              label=f"f(t), {source}")
    for d, T in enumerate(ref):
        if np.isfinite(T) and T > 0:
            ax_f.axhline(1.0 / T, color="0.5", ls="--", lw=0.8)
            ax_f.text(sched.switch_times[-1], 1.0 / T, f" 1/T(E = {levels[d]:g})",
                      va="center", fontsize=7, color="0.4")
    finite = ref[np.isfinite(ref) & (ref > 0)]
    if finite.size:
        ax_f.set_ylim(0.0, 1.6 / finite.min())
    ax_f.set_ylabel("frequency (1/tau)")
    ax_f.legend(**LEGEND_STYLE)
    ax_f.set_title(f"(c) instantaneous frequency of a1 (dashed: 1/{ref_label} period)",
                   loc="left", fontsize=9)

    # (d) periods
    for d, T in enumerate(ref):
        if np.isfinite(T):
            ax_t.axhline(T, color="0.5", ls="--", lw=0.8)
            ax_t.text(sched.switch_times[-1], T, f" T(E = {levels[d]:g})", va="center",
                      fontsize=7, color="0.4")
    dots = [(wp.crossings[:-1], wp.periods) for wp in windows if wp.periods.size]
    if dots:
        ax_t.plot(np.concatenate([c for c, _ in dots]), np.concatenate([p for _, p in dots]),
                  "o", ms=3, color=GEL_COLORS[0], label="periods")
    settled = [wp for wp in windows if np.isfinite(wp.period)]
    if settled:
        ax_t.hlines([wp.period for wp in settled], [wp.start for wp in settled],
                    [wp.end for wp in settled], color="tab:red", lw=2,
                    label="window estimate")
    ax_t.set_ylabel("period (tau)")
    axes[-1].set_xlabel("tau (units of t_react)")
    ax_t.legend(**LEGEND_STYLE)
    ax_t.set_title(f"(d) periods of a1 ({tx.decoder} decoder, dashed: {ref_label} "
                   "period of each level)", loc="left", fontsize=9)
    ax_t.set_xlim(sched.switch_times[0], sched.switch_times[-1])

    fig.suptitle(f"sent {tx.text!r} -> decoded {tx.decoded_text!r}: {tx.symbol_errors} of "
                 f"{len(tx.sent_symbols)} symbol errors (scene {tx.scene.name}, "
                 f"Q = {tx.scene.coupling:g})")
    return fig


def _kymograph(ax: Any, trace: Any, ell: float) -> None:
    """Y(x, tau) of the full model from its snapshots, with the gel interfaces."""
    n = trace.extra["cells"]
    t = trace.extra["snapshot_t"]
    snaps = trace.extra["snapshots"]
    xs = np.linspace(0.0, ell, 400)
    img = np.empty((len(t), xs.size))
    for k, y in enumerate(snaps):
        a1, a2 = y[9 * n], y[9 * n + 1]
        edges = np.concatenate([np.linspace(0, a1, n + 1), np.linspace(a1, ell - a2, n + 1)[1:],
                                np.linspace(ell - a2, ell, n + 1)[1:]])
        dx = np.diff(edges)
        centre = 0.5 * (edges[1:] + edges[:-1])
        img[k] = np.interp(xs, centre, y[1:9 * n:3] / dx)
    mesh = ax.pcolormesh(t, xs, img.T, shading="auto", cmap="viridis")
    ax.plot(trace.t, trace.width[:, 0], color="w", lw=0.8)
    ax.plot(trace.t, ell - trace.width[:, 1], color="w", lw=0.8)
    ax.set_ylabel("x / a0")
    ax.set_title("(e) Y(x, tau), full model (white: gel interfaces)", loc="left", fontsize=9)
    ax.figure.colorbar(mesh, ax=ax, label="Y", pad=0.01)
