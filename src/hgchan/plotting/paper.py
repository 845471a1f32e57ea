"""Figures of ``hgchan paper``, laid out like the paper's (one PNG per figure).

Each ``draw_*`` takes a :class:`~hgchan.analysis.paper.FigureResult` (its ``data``) and a
path; :func:`draw` picks the right one by the figure's name.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from hgchan.plotting.figure import pyplot, save_figure


def profile_picks(snapshot_t: np.ndarray, period: float, count: int = 4) -> np.ndarray:
    """Indices of ``count`` snapshots spread over the last ``period`` of the run (the
    profiles of figure 2); the last ``count`` snapshots when the period is unknown.

    >>> profile_picks(np.arange(0.0, 101.0), 20.0).tolist()
    [80, 87, 94, 100]
    """
    snapshot_t = np.asarray(snapshot_t, dtype=float)
    n = snapshot_t.size
    if n == 0:
        return np.empty(0, dtype=int)
    if not np.isfinite(period) or period <= 0:
        return np.arange(max(0, n - count), n)
    start = max(float(snapshot_t[0]), float(snapshot_t[-1]) - period)
    want = np.linspace(start, float(snapshot_t[-1]), count)
    return np.unique(np.searchsorted(snapshot_t, want).clip(0, n - 1))


def fig2_figure(data: dict[str, Any]) -> Any:
    """Figure 2: the widths, the profiles of X and Y across the container (gels shaded) at
    a few times over the last period, and Y at both walls."""
    plt = pyplot()
    fig, axes = plt.subplots(4, 1, figsize=(9, 11), constrained_layout=True)
    t, w = data["t"], data["width"]
    axes[0].plot(t, w[:, 0], color="k", lw=1, label="a1 (left gel)")
    axes[0].plot(t, w[:, 1], color="tab:red", lw=1, ls="--", label="a2 (right gel)")
    axes[0].set_ylabel("width / a0")
    axes[0].legend(fontsize=8)
    profiles, snaps = data["profiles"], np.asarray(data["snapshot_t"], dtype=float)
    picks = profile_picks(snaps, float(data.get("period", np.nan)))
    cmap = plt.get_cmap("viridis")
    for ax, species in ((axes[1], "Y"), (axes[2], "X")):
        for j, k in enumerate(picks):
            p = profiles[k]
            colour = cmap(j / max(1, len(picks) - 1))
            ax.plot(p["x"], p[species], color=colour, lw=1.2, label=f"tau = {snaps[k]:.0f}")
            gel = np.isfinite(p["Phi"])  # the gels' cells (Phi is nan in the water)
            if gel.any():
                left = p["x"][gel & (p["x"] < 0.5 * data["ell"])]
                right = p["x"][gel & (p["x"] > 0.5 * data["ell"])]
                for xs in (left, right):
                    if xs.size:
                        ax.axvspan(xs.min(), xs.max(), color=colour, alpha=0.06, lw=0)
        ax.set_xlim(0, data["ell"])
        ax.set_ylabel(f"{species}(x)")
        ax.set_xlabel("x / a0 (gels shaded)")
    if len(picks):
        axes[1].legend(fontsize=7, ncol=len(picks))
    axes[3].plot(t, data["Y_walls"][:, 0], color="k", lw=1, label="Y at x = 0")
    axes[3].plot(t, data["Y_walls"][:, 1], color="tab:red", lw=1, ls="--", label="Y at x = L")
    axes[3].set_ylabel("Y")
    axes[3].set_xlabel("tau")
    axes[3].legend(fontsize=8)
    fig.suptitle("figure 2 (full_plots): paper-fig2, full model, both gels free")
    return fig


def _fig2(data: dict[str, Any], path: Path) -> Path:
    return save_figure(fig2_figure(data), path)


def _compare(data: dict[str, Any], path: Path) -> Path:
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(9, 4), constrained_layout=True)
    ax.plot(data["t_full"], data["Y_full"], color="k", lw=1.2, label="full: Y at x = L")
    ax.plot(data["t_red"], data["Y_red"], color="tab:red", ls="--", lw=1,
            label="reduced: Y2 (Q = 40)")
    ax.plot(data["t_sto"], data["Y_sto"], color="tab:blue", ls=":", lw=1,
            label="reduced with gap storage")
    ax.set_xlabel("tau")
    ax.set_ylabel("Y")
    ax.legend(fontsize=8)
    fig.suptitle("compare_full_model")
    return save_figure(fig, path)


def _vary_q(data: dict[str, Any], path: Path) -> Path:
    plt = pyplot()
    traces = data["traces"]
    qs = list(traces)[:: max(1, len(traces) // 4)][:4]
    fig, axes = plt.subplots(len(qs), 2, figsize=(10, 2.4 * len(qs)), squeeze=False,
                             constrained_layout=True, gridspec_kw={"width_ratios": [3, 1]})
    for row, q in zip(axes, qs):
        t, X, Y = traces[q]
        keep = t >= t[-1] * 0.8
        row[0].plot(t[keep], Y[keep, 0], color="k", lw=1, label="Y1")
        row[0].plot(t[keep], Y[keep, 1], color="tab:red", lw=1, ls="--", label="Y2")
        row[0].set_ylabel(f"Q = {q:g}")
        row[1].plot(X[keep, 0], Y[keep, 0], color="k", lw=0.8)
        row[1].plot(X[keep, 1], Y[keep, 1], color="tab:red", lw=0.8, ls="--")
        row[1].set_xlabel("X")
    axes[0][0].legend(fontsize=8)
    axes[-1][0].set_xlabel("tau")
    fig.suptitle("vary_q: paper-vary-q (E = 0.5), reduced model")
    return save_figure(fig, path)


def _send(data: dict[str, Any], path: Path) -> Path:
    plt = pyplot()
    fig, axes = plt.subplots(len(data), 1, figsize=(10, 2.8 * len(data)),
                             constrained_layout=True)
    titles = {"reduced": "reduced model, the paper's dtau", "full_250": "full model, the "
              "paper's dtau", "full_long": "full model, the dtau it needs"}
    for ax, (key, d) in zip(np.atleast_1d(axes), data.items()):
        ax.plot(d["t"], d["width"], color="0.4", lw=0.6, label="a1")
        ax.set_ylabel("a1 / a0")
        ax2 = ax.twinx()
        edges = d["switch_times"]  # the slot boundaries, one more than the levels
        ax2.stairs(d["levels"], edges, color="k", lw=1.5, label="E sent")
        est = d["estimate"]
        if est.size:
            n = est.size
            ax2.stairs(np.nan_to_num(est, nan=-0.05), edges[-n - 1:], color="tab:red",
                       lw=1.2, ls="--", label="E decoded")
        ax2.set_ylabel("E")
        ax.set_title(f"{titles.get(key, key)} (dtau = {d['dtau']:g})", fontsize=9)
        ax2.legend(fontsize=7, loc="upper right")
    np.atleast_1d(axes)[-1].set_xlabel("tau")
    fig.suptitle("send_signal: PRR")
    return save_figure(fig, path)


def _chaos(data: dict[str, Any], path: Path) -> Path:
    plt = pyplot()
    traces = data["traces"]
    fig, axes = plt.subplots(1, len(traces), figsize=(3 * len(traces), 3.2),
                             constrained_layout=True, squeeze=False)
    for ax, (q, (t, X, Y)) in zip(axes[0], traces.items()):
        keep = t >= t[-1] / 2
        ax.plot(X[keep, 0], Y[keep, 0], color="k", lw=0.7)
        ax.plot(X[keep, 1], Y[keep, 1], color="tab:red", lw=0.7, ls="--")
        ax.set_title(f"Q = {q:g}", fontsize=9)
        ax.set_xlabel("X")
    axes[0][0].set_ylabel("Y")
    fig.suptitle("chaos_plot: coupled_system, A = 1, B = 3, k = 5")
    return save_figure(fig, path)


def _t1t2(data: dict[str, Any], path: Path) -> Path:
    plt = pyplot()
    rows = np.array(data["rows"], dtype=float)
    fig, ax = plt.subplots(figsize=(7, 4), constrained_layout=True)
    ax.plot(rows[:, 0], rows[:, 3], color="k", lw=1.2, label="T2 approx (eq. y10y20)")
    ax.plot(rows[:, 0], rows[:, 4], color="k", lw=1.2, ls="--", label="T1 = n T2 predicted")
    ax.plot(rows[:, 0], rows[:, 2], "o", color="tab:red", ms=4, label="T2 simulated")
    ax.plot(rows[:, 0], rows[:, 1], "s", color="tab:red", ms=4, mfc="none",
            label="T1 simulated")
    ax.set_xscale("log")
    ax.set_xlabel("Q")
    ax.set_ylabel("period")
    ax.legend(fontsize=8)
    fig.suptitle("t1_t2_plot: A = 1, eps = 1/50, k = 10")
    return save_figure(fig, path)


def _full_plot(data: dict[str, Any], path: Path) -> Path:
    plt = pyplot()
    fig, (ax, ax_w) = plt.subplots(1, 2, figsize=(11, 4), constrained_layout=True)
    for name, (X, Y) in data["series"].items():
        keep = slice(len(X) // 3, None)
        ax.plot(X[keep], Y[keep], lw=0.8, label=name)
    ax.set_xlabel("X")
    ax.set_ylabel("Y")
    ax.legend(fontsize=7)
    ax_w.plot(data["t"], data["width"][:, 0], color="k", lw=1, label="a1")
    ax_w.plot(data["t"], data["width"][:, 1], color="tab:red", lw=1, ls="--", label="a2")
    ax_w.set_xlabel("tau")
    ax_w.set_ylabel("width / a0")
    ax_w.legend(fontsize=8)
    fig.suptitle("supplement full_plot: phase planes in the gels and the water")
    return save_figure(fig, path)


DRAW = {"fig2_full_plots": _fig2, "compare_full_model": _compare, "vary_q": _vary_q,
        "send_signal": _send, "supp_chaos_plot": _chaos, "supp_t1_t2_plot": _t1t2,
        "supp_full_plot": _full_plot}
"""Figure name -> drawing function."""


def draw(figure: Any, out: str | Path) -> Path | None:
    """Draw ``figure`` to ``out/<name>.png``; None for a figure without a drawing."""
    fn = DRAW.get(figure.name)
    if fn is None:
        return None
    return fn(figure.data, Path(out) / f"{figure.name}.png")
