"""Figures of hgchan runs (matplotlib, Agg backend, imported only when a figure is drawn).

- :func:`plot_transmission`: the paper's send-signal figure for one
  :class:`~hgchan.link.Transmission`: strain sent and recovered, gel widths, periods.
- :func:`plot_steady`: a :class:`~hgchan.analysis.steady.SteadyState`: Y of both gels,
  widths, and the Y-X phase plane.

Both save a PNG (dpi 120) and raise :class:`~hgchan.errors.InputError` naming ``plot`` if
the file cannot be written.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

from hgchan.errors import InputError

if TYPE_CHECKING:
    from hgchan.analysis.steady import SteadyState
    from hgchan.link import Transmission

DPI = 120
_GEL_COLORS = ("tab:blue", "tab:orange")  # gel 1 receiver, gel 2 sender
# legends above the panel, right of its (left-aligned) title: they never hide the data
LEGEND_STYLE = dict(loc="lower right", bbox_to_anchor=(1.0, 1.0), ncol=3, fontsize=8, frameon=False,
               borderaxespad=0.2)


def pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig: Any, path: str | Path) -> Path:
    plt = pyplot()
    path = Path(path)
    try:
        fig.savefig(path, dpi=DPI, format=path.suffix.lstrip(".").lower() or "png")
    except OSError as exc:
        raise InputError("plot", str(path), f"cannot be written ({exc.strerror or exc})"
                         ) from None
    except ValueError as exc:  # unknown format from the suffix
        raise InputError("plot", str(path), f"cannot be saved: {exc}") from None
    finally:
        plt.close(fig)
    return path


def check_path(path: str | Path) -> Path:
    """Fail early (before a simulation) if a figure cannot be saved to ``path``."""
    path = Path(path)
    if not path.parent.is_dir():
        raise InputError("plot", str(path), "cannot be written (no such directory)")
    if path.is_dir():
        raise InputError("plot", str(path), "is a directory")
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    formats = FigureCanvasAgg.get_supported_filetypes()
    suffix = path.suffix.lstrip(".").lower()
    if suffix not in formats:
        raise InputError("plot", str(path), "needs a file name ending in one of "
                         + ", ".join(f".{f}" for f in sorted(formats)) + " (e.g. .png)")
    return path


def plot_transmission(tx: Transmission, path: str | Path) -> Path:
    """Three panels over tau: (a) strain sent and Ê recovered, (b) gel widths,
    (c) measured periods with the window estimates and each level's reference period."""
    import numpy as np

    plt = pyplot()
    sched = tx.schedule
    trace = tx.trace
    levels = np.asarray(tx.protocol.levels, dtype=float)
    windows = tx.window_periods.windows
    n_pre = sched.preamble

    kymo = trace.model == "full" and len(trace.extra.get("snapshot_t", ())) > 1
    fig, axes = plt.subplots(4 if kymo else 3, 1, sharex=True,
                             figsize=(10, 10.5 if kymo else 8), constrained_layout=True)
    ax_e, ax_w, ax_t = axes[:3]
    if kymo:
        _kymograph(axes[3], trace, tx.scene.ell)
    # (a) strain
    for e in levels:
        ax_e.axhline(e, color="0.85", lw=0.8, zorder=0)
    steps = np.append(sched.levels, sched.levels[-1])
    ax_e.step(sched.switch_times, steps, where="post", color="k", lw=1.5, label="E sent")
    label = "Ê recovered"
    for k, est in enumerate(tx.decoded.strain):
        wp = windows[n_pre + k]
        if np.isfinite(est):
            ax_e.hlines(est, wp.start, wp.end, color="tab:red", lw=2.5, label=label)
            label = None
    if n_pre:
        for ax in (ax_e, ax_w, ax_t):
            ax.axvspan(sched.switch_times[0], sched.switch_times[n_pre], color="0.93",
                       zorder=-1)
        ax_e.text(0.5 * sched.switch_times[n_pre], 0.5 * (levels[0] + levels[-1]),
                  "preamble", ha="center", va="center", fontsize=8, color="0.4")
    ax_e.set_ylabel("strain E")
    ax_e.legend(**LEGEND_STYLE)
    ax_e.set_title("(a) strain of the sender gel", loc="left", fontsize=9)

    # (b) widths
    ax_w.plot(trace.t, trace.width[:, 0], color=_GEL_COLORS[0], lw=1, label="a1 (receiver)")
    ax_w.plot(trace.t, trace.width[:, 1], color=_GEL_COLORS[1], lw=1, label="a2 (sender)")
    ax_w.set_ylabel("width a / a0")
    ax_w.legend(**LEGEND_STYLE)
    ax_w.set_title("(b) gel widths", loc="left", fontsize=9)

    # (c) periods
    ref = np.asarray(tx.decoded.reference_periods, dtype=float)
    ref_label = "learned" if tx.decoder == "calibrated" else "formula"
    for d, T in enumerate(ref):
        if np.isfinite(T):
            ax_t.axhline(T, color="0.5", ls="--", lw=0.8)
            ax_t.text(sched.switch_times[-1], T, f" T(E = {levels[d]:g})", va="center",
                      fontsize=7, color="0.4")
    dot_label, est_label = "periods", "window estimate"
    for wp in windows:
        if wp.periods.size:
            ax_t.plot(wp.crossings[:-1], wp.periods, "o", ms=3, color=_GEL_COLORS[0],
                      label=dot_label)
            dot_label = None
        if np.isfinite(wp.period):
            ax_t.hlines(wp.period, wp.start, wp.end, color="tab:red", lw=2, label=est_label)
            est_label = None
    ax_t.set_ylabel("period (tau)")
    axes[-1].set_xlabel("tau (units of t_react)")
    ax_t.legend(**LEGEND_STYLE)
    ax_t.set_title(f"(c) periods of a1 ({tx.decoder} decoder, dashed: {ref_label} "
                   "period of each level)", loc="left", fontsize=9)
    ax_t.set_xlim(sched.switch_times[0], sched.switch_times[-1])

    fig.suptitle(f"sent {tx.text!r} -> decoded {tx.decoded_text!r}: {tx.symbol_errors} of "
                 f"{len(tx.sent_symbols)} symbol errors (scene {tx.scene.name}, "
                 f"Q = {tx.scene.coupling:g})")
    return save_figure(fig, path)


def _kymograph(ax: Any, trace: Any, ell: float) -> None:
    """Y(x, tau) of the full model from its snapshots, with the gel interfaces."""
    import numpy as np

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
    ax.set_title("(d) Y(x, tau), full model (white: gel interfaces)", loc="left", fontsize=9)
    ax.figure.colorbar(mesh, ax=ax, label="Y", pad=0.01)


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
        color = _GEL_COLORS[i]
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
