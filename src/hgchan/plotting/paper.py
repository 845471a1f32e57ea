"""Figures of ``hgchan paper``, laid out like the paper's (one PNG per figure).

Each ``draw_*`` takes a :class:`~hgchan.analysis.paper.FigureResult` (its ``data``) and a
path; :func:`draw` picks the right one by the figure's name.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from hgchan.plotting.figure import LEGEND_STYLE, pyplot, save_figure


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
    """Figure 2: the widths, the profiles of Y, X and the gel composition Phi across the
    container (gels shaded) at a few times over the last period, and Y at both walls (its
    peaks and the middle of each shrunk spell of gel 1 marked)."""
    plt = pyplot()
    fig, axes = plt.subplots(5, 1, figsize=(9, 13), constrained_layout=True)
    t, w = data["t"], data["width"]
    axes[0].plot(t, w[:, 0], color="k", lw=1, label="a1 (left gel)")
    axes[0].plot(t, w[:, 1], color="tab:red", lw=1, ls="--", label="a2 (right gel)")
    for x in np.asarray(data.get("spells", [])):
        axes[0].axvline(x, color="tab:green", lw=0.8, ls=":")
    axes[0].set_ylabel("width / a0")
    axes[0].legend(fontsize=8)
    axes[0].set_title("widths (dotted: middle of gel 1's shrunk spells)", fontsize=9,
                      loc="left")
    profiles, snaps = data["profiles"], np.asarray(data["snapshot_t"], dtype=float)
    picks = profile_picks(snaps, float(data.get("period", np.nan)))
    cmap = plt.get_cmap("viridis")
    ell = data["ell"]
    for ax, species in ((axes[1], "Y"), (axes[2], "X")):
        for j, k in enumerate(picks):
            p = profiles[k]
            colour = cmap(j / max(1, len(picks) - 1))
            ax.plot(p["x"], p[species], color=colour, lw=1.2, label=f"tau = {snaps[k]:.0f}")
            gel = np.isfinite(p["Phi"])  # the gels' cells (Phi is nan in the water)
            if gel.any():
                left = p["x"][gel & (p["x"] < 0.5 * ell)]
                right = p["x"][gel & (p["x"] > 0.5 * ell)]
                for xs in (left, right):
                    if xs.size:
                        ax.axvspan(xs.min(), xs.max(), color=colour, alpha=0.06, lw=0)
        ax.set_xlim(0, ell)
        ax.set_ylabel(f"{species}(x)")
        ax.set_xlabel("x / a0 (gels shaded)")
    if len(picks):
        axes[1].legend(fontsize=7, ncol=len(picks))
    # the gels are thin against the container: Phi across each gel, from its wall, at the
    # snapshots where it varies most across gel 1 (mid-switch), else the picks above
    ax = axes[3]
    spread = np.array([np.ptp(p["Phi"][np.isfinite(p["Phi"]) & (p["x"] < 0.5 * ell)])
                       if np.any(np.isfinite(p["Phi"]) & (p["x"] < 0.5 * ell)) else 0.0
                       for p in profiles])
    varied = np.flatnonzero(spread > 1e-3)
    phi_picks = np.sort(varied[np.argsort(spread[varied])[::-1][:4]]) if varied.size else picks
    for j, k in enumerate(phi_picks):
        p = profiles[k]
        colour = plt.get_cmap("plasma")(j / max(1, len(phi_picks) - 1))
        gel = np.isfinite(p["Phi"])
        for side, ls in (("left", "-"), ("right", "--")):
            cells = gel & ((p["x"] < 0.5 * ell) if side == "left" else (p["x"] > 0.5 * ell))
            if not cells.any():
                continue
            depth = p["x"][cells] if side == "left" else ell - p["x"][cells]
            order = np.argsort(depth)
            ax.plot(depth[order], p["Phi"][cells][order], color=colour, lw=1.2, ls=ls,
                    label=f"tau = {snaps[k]:.1f}" if side == "left" else None)
    if len(phi_picks):
        ax.legend(fontsize=7, ncol=len(phi_picks), loc="center right")
    ax.set_xlabel("distance from the gel's wall / a0 (gel 1 solid, gel 2 dashed)")
    ax.set_ylabel("Phi")
    ax.set_title("gel composition Phi = phi/phi00 across each gel, at the snapshots where it "
                 "varies most (mid-switch)", fontsize=9, loc="left")
    axes[4].plot(t, data["Y_walls"][:, 0], color="k", lw=1, label="Y at x = 0")
    axes[4].plot(t, data["Y_walls"][:, 1], color="tab:red", lw=1, ls="--", label="Y at x = L")
    peaks = np.asarray(data.get("peaks", []))
    if peaks.size:
        axes[4].plot(peaks, np.interp(peaks, t, data["Y_walls"][:, 0]), "v", color="k",
                     ms=5, label="peaks of Y(0)")
    for x in np.asarray(data.get("spells", [])):
        axes[4].axvline(x, color="tab:green", lw=0.8, ls=":")
    axes[4].set_ylabel("Y")
    axes[4].set_xlabel("tau")
    axes[4].legend(fontsize=8)
    fig.suptitle("figure 2 (full_plots): paper-fig2, full model, both gels free")
    return fig


def _fig2(data: dict[str, Any], path: Path) -> Path:
    return save_figure(fig2_figure(data), path)


def _compare(data: dict[str, Any], path: Path) -> Path:
    """Three panels: the full model against the reduced model with the gap's storage (their
    periods agree), a zoom of one full-model period with the paper's reduced model (Q = 40)
    over it, and the transients: each period's distance from the model's settled period
    against time in its own periods (log scale), with the settling times."""
    plt = pyplot()
    fig, axes = plt.subplots(3, 1, figsize=(9, 10), constrained_layout=True)
    tf, yf = data["t_full"], data["Y_full"]
    ax = axes[0]
    ax.plot(tf, yf, color="k", lw=1.2, label="full: Y at x = L")
    ax.plot(data["t_sto"], data["Y_sto"], color="tab:blue", ls="--", lw=1,
            label="reduced with gap storage: Y2")
    ax.set_ylabel("Y")
    ax.set_title("(a) the full model and the reduced model with the gap's storage",
                 fontsize=9, loc="left")
    ax.legend(fontsize=8)
    T = float(data.get("periods", {}).get("full", np.nan))
    ax = axes[1]
    if np.isfinite(T) and T > 0:
        lo = max(float(tf[0]), float(tf[-1]) - 1.5 * T)
        for t, y, kw in ((tf, yf, dict(color="k", lw=1.4, label="full: Y at x = L")),
                         (data["t_red"], data["Y_red"],
                          dict(color="tab:red", lw=0.8, label="reduced (Q = 40): Y2"))):
            keep = t >= lo
            ax.plot(t[keep], y[keep], **kw)
        ax.set_xlim(lo, float(tf[-1]))
    ax.set_ylabel("Y")
    ax.set_title("(b) zoom on the last 1.5 full-model periods: the paper's reduced model "
                 "(Q = 40) runs many cycles in one", fontsize=9, loc="left")
    ax.legend(fontsize=8)
    ax = axes[2]
    styles = {"full": dict(color="k", marker="o"),
              "reduced (Q = 40)": dict(color="tab:red", marker="."),
              "reduced with storage": dict(color="tab:blue", marker="s")}
    floor, span = 1e-8, np.inf
    for name, up in data.get("reswell", {}).items():
        s = data.get("settling", {}).get(name, {})
        T = float(s.get("period", np.nan))
        if not (np.isfinite(T) and T > 0) or len(up) < 2:
            continue
        up = np.asarray(up, dtype=float)
        dev = np.maximum(np.abs(np.diff(up) / T - 1), floor)
        kw = styles.get(name, {})
        ax.plot(up[1:] / T, dev, ls="-", lw=0.8, ms=4, label=f"{name} (T = {T:.4g})", **kw)
        cyc = float(s.get("settle_cycles", np.nan))
        if np.isfinite(cyc):
            ax.axvline(cyc, color=kw.get("color", "0.5"), lw=0.8, ls=":")
        span = min(span, float(up[-1] / T))
    if np.isfinite(span):  # the shortest record in cycles: the full model's
        ax.set_xlim(0, 1.05 * span)
    ax.axhline(0.01, color="0.5", lw=0.8, ls="--", label="1 %: settled")
    ax.set_yscale("log")
    ax.set_ylim(floor / 2, 1.0)
    ax.set_xlabel("time in the model's own settled periods (dotted: settled from)")
    ax.set_ylabel("|period / settled - 1|")
    ax.set_title(f"(c) the transients: each period (reswelling of gel 2 to reswelling) "
                 f"against the settled one (floor {floor:g})", fontsize=9, loc="left")
    ax.legend(fontsize=8)
    fig.suptitle("compare_full_model: paper-fig2, full against reduced")
    return save_figure(fig, path)


def vary_q_picks(rows: list[tuple[float, float, float]]) -> list[float]:
    """The couplings vary_q draws: Q = 0, the first locked at an integer n >= 2, the first
    with one shared period, and the largest (each once, in order).

    >>> vary_q_picks([(0.0, 7.8, 3.5), (0.01, 7.5, 3.6), (0.1, 8.0, 4.0), (1.0, 4.9, 4.9),
    ...               (10.0, 4.95, 4.95)])
    [0.0, 0.1, 1.0, 10.0]
    """
    def ratio(r):
        return r[1] / r[2] if r[2] and np.isfinite(r[1] / r[2]) else np.nan

    picks = [rows[0][0]]
    locked = [r[0] for r in rows[1:] if ratio(r) > 1.5 and abs(ratio(r) - round(ratio(r)))
              < 0.02]
    shared = [r[0] for r in rows[1:] if abs(ratio(r) - 1) < 1e-3]
    for q in (locked[:1] + shared[:1] + [rows[-1][0]]):
        if q not in picks:
            picks.append(q)
    return picks


def _vary_q(data: dict[str, Any], path: Path) -> Path:
    """Y1, Y2 over the last six slow periods and the phase planes at Q = 0, the first
    locked Q, the first shared period and the largest Q; then T1, T2 over Q."""
    plt = pyplot()
    traces, rows = data["traces"], data["rows"]
    qs = [q for q in vary_q_picks(rows) if q in traces]
    period = {q: max(a, b) for q, a, b in rows}
    fig = plt.figure(figsize=(10, 2.3 * len(qs) + 3), constrained_layout=True)
    grid = fig.add_gridspec(len(qs) + 1, 2, width_ratios=[3, 1],
                            height_ratios=[1] * len(qs) + [1.2])
    for i, q in enumerate(qs):
        t, X, Y = traces[q]
        T = period.get(q, np.nan)
        span = 6 * T if np.isfinite(T) and T > 0 else 0.2 * t[-1]
        keep = t >= t[-1] - span
        ax, ax_p = fig.add_subplot(grid[i, 0]), fig.add_subplot(grid[i, 1])
        ax.plot(t[keep], Y[keep, 0], color="k", lw=1, label="Y1 (free gel)")
        ax.plot(t[keep], Y[keep, 1], color="tab:red", lw=1, ls="--",
                label="Y2 (compressed gel)")
        ax.set_ylabel(f"Q = {q:g}")
        ax_p.plot(X[keep, 0], Y[keep, 0], color="k", lw=0.8)
        ax_p.plot(X[keep, 1], Y[keep, 1], color="tab:red", lw=0.8, ls="--")
        ax_p.set_xlabel("X")
        if i == 0:
            ax.legend(**LEGEND_STYLE)
        if i == len(qs) - 1:
            ax.set_xlabel("tau (the last six slow periods)")
    ax = fig.add_subplot(grid[len(qs), :])
    arr = np.array(rows, dtype=float)
    pos = arr[:, 0] > 0
    ax.plot(arr[pos, 0], arr[pos, 1], "s-", color="k", ms=4, mfc="none", label="T1")
    ax.plot(arr[pos, 0], arr[pos, 2], "o--", color="tab:red", ms=4, label="T2")
    for j, style in ((1, dict(color="k", ls=":")), (2, dict(color="tab:red", ls=":"))):
        ax.axhline(arr[0, j], lw=0.8, **style)
    ax.set_xscale("log")
    ax.set_xlabel("Q (dotted: the periods at Q = 0)")
    ax.set_ylabel("period")
    ax.legend(**LEGEND_STYLE)
    fig.suptitle("vary_q: paper-vary-q, reduced model")
    return save_figure(fig, path)


def _send(data: dict[str, Any], path: Path) -> Path:
    """One row per run: the receiver's width with the strain sent and decoded (left), and
    the period each symbol window measured against the decoder's formula at the level
    sent (right; the formula's value at every level dotted)."""
    plt = pyplot()
    fig, axes = plt.subplots(len(data), 2, figsize=(14, 2.9 * len(data)),
                             constrained_layout=True, squeeze=False,
                             gridspec_kw={"width_ratios": [2.6, 1]})
    titles = {"reduced": "reduced model, the paper's dtau", "full_250": "full model, the "
              "paper's dtau", "full_long": "full model, the dtau it needs"}
    for (ax, ax_p), (key, d) in zip(axes, data.items()):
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
        periods = np.asarray(d.get("periods", []), dtype=float)
        sent = np.asarray(d.get("sent", []), dtype=float)
        formula = d.get("formula", {})
        if periods.size and sent.size == periods.size:
            k = np.arange(1, periods.size + 1)
            for level, T in sorted(formula.items()):
                ax_p.axhline(T, color="0.6", lw=0.7, ls=":")
                ax_p.annotate(f"E = {level:g}", (periods.size + 0.6, T), fontsize=7,
                              va="center", color="0.4", annotation_clip=False)
            ax_p.plot(k, [formula.get(float(e), np.nan) for e in sent], "_", color="k",
                      ms=16, mew=2, label=f"{d.get('decoder', 'formula')} at E sent")
            ok = np.isfinite(periods)
            ax_p.plot(k[ok], periods[ok], "o", color="tab:red", ms=5, mfc="none",
                      label="measured in the window")
            if (~ok).any():
                low = min(formula.values()) if formula else 0.0
                ax_p.plot(k[~ok], np.full(int((~ok).sum()), low), "x", color="tab:red",
                          ms=6, label="no period in the window")
            ax_p.set_xticks(k)
            ax_p.set_xlim(0.4, periods.size + 1.6)
            ax_p.set_ylabel("period (tau)")
            ax_p.legend(fontsize=7, loc="best")
        ax_p.set_title("period per symbol window", fontsize=9)
    axes[-1][0].set_xlabel("tau")
    axes[-1][1].set_xlabel("symbol window")
    fig.suptitle("send_signal: PRR")
    return save_figure(fig, path)


def _chaos(data: dict[str, Any], path: Path) -> Path:
    """For each Q, its phase plane (gel 1 black, gel 2 red dashed) above the PSD of Y1
    against period (log), three Q to a row."""
    plt = pyplot()
    traces = data["traces"]
    spectra = data.get("spectra", {})
    cols = min(3, max(1, len(traces)))
    rows = -(-len(traces) // cols)
    # placed by hand: constrained layout draws the 6 x 3 log axes twice (half the time)
    height = 2.9 * 2 * rows
    fig, axes = plt.subplots(2 * rows, cols, figsize=(4.2 * cols, height), squeeze=False)
    fig.subplots_adjust(left=0.08, right=0.98, bottom=0.5 / height, top=1 - 0.6 / height,
                        wspace=0.32, hspace=0.5)
    for j, (q, (t, X, Y)) in enumerate(traces.items()):
        r, c = divmod(j, cols)
        ax = axes[2 * r][c]
        keep = np.flatnonzero(t >= t[-1] / 2)
        keep = keep[::max(1, keep.size // 8000)]  # dense steps: every k-th draws the same
        ax.plot(X[keep, 0], Y[keep, 0], color="k", lw=0.7)
        ax.plot(X[keep, 1], Y[keep, 1], color="tab:red", lw=0.7, ls="--")
        ax.set_title(f"Q = {q:g}", fontsize=9, loc="left")
        ax.set_xlabel("X")
        ax.set_ylabel("Y")
        ax = axes[2 * r + 1][c]
        if q in spectra:
            period, psd = spectra[q]
            ok = np.isfinite(period) & (psd > 0)
            ax.loglog(period[ok], psd[ok], color="k", lw=0.8)
        ax.set_xlabel("period")
        ax.set_ylabel("PSD of Y1")
    for j in range(len(traces), rows * cols):
        r, c = divmod(j, cols)
        axes[2 * r][c].set_visible(False)
        axes[2 * r + 1][c].set_visible(False)
    fig.suptitle("chaos_plot: coupled_system, A = 1, B = 3, k = 5 (gel 1 black, gel 2 red "
                 "dashed; the second half of each run)", y=1 - 0.2 / height)
    return save_figure(fig, path)


def _t1t2(data: dict[str, Any], path: Path) -> Path:
    """T1, T2 over Q with the supplement's approximations (left) and T1/T2 against the
    predicted n (right); the bisected death of the oscillation shaded."""
    plt = pyplot()
    rows = np.array(data["rows"], dtype=float)
    fig, (ax, ax_n) = plt.subplots(1, 2, figsize=(12, 4.2), constrained_layout=True)
    ax.plot(rows[:, 0], rows[:, 3], color="k", lw=1.2, label="T2 approx (eq. y10y20)")
    ax.plot(rows[:, 0], rows[:, 4], color="k", lw=1.2, ls="--", label="T1 = n T2 predicted")
    ax.plot(rows[:, 0], rows[:, 2], "o", color="tab:red", ms=4, label="T2 simulated")
    ax.plot(rows[:, 0], rows[:, 1], "s", color="tab:red", ms=4, mfc="none",
            label="T1 simulated")
    ax_n.plot(rows[:, 0], rows[:, 4] / rows[:, 3], color="k", lw=1.2, ls="--",
              drawstyle="steps-mid", label="n predicted (eq. inequality)")
    ax_n.plot(rows[:, 0], rows[:, 1] / rows[:, 2], "o", color="tab:red", ms=4,
              label="T1/T2 simulated")
    lo, hi = data.get("death", (np.nan, np.nan))
    for a in (ax, ax_n):
        if np.isfinite(lo) and np.isfinite(hi):
            a.axvspan(hi, rows[-1, 0], color="0.9", lw=0, label="at rest (bisected)")
        a.set_xscale("log")
        a.set_xlabel("Q")
        a.legend(fontsize=8)
    ax.set_ylabel("period")
    ax_n.set_ylabel("T1 / T2")
    fig.suptitle("t1_t2_plot: A = 1, eps = 1/50, k = 10")
    return save_figure(fig, path)


def _full_plot(data: dict[str, Any], path: Path) -> Path:
    """Phase planes at the seven points, one panel each (the snapshots as dots: the fast
    jumps fall between snapshots, and lines through them would draw chords that differ
    from cycle to cycle), the widths, and the PSD of a1 with the harmonics of 1/T marked
    (a limit cycle has lines at the harmonics only)."""
    plt = pyplot()
    series = data["series"]
    n = max(1, len(series))
    fig = plt.figure(figsize=(2.3 * n, 7.2), constrained_layout=True)
    grid = fig.add_gridspec(2, 2 * n)
    T = float(data.get("period", np.nan))
    for j, (name, (X, Y)) in enumerate(series.items()):
        ax = fig.add_subplot(grid[0, 2 * j:2 * j + 2])
        keep = slice(len(X) // 3, None)
        ax.plot(X[keep], Y[keep], ".", color="k", ms=1.5)
        ax.set_title(name, fontsize=8, loc="left")
        ax.set_xlabel("X")
        if j == 0:
            ax.set_ylabel("Y (settled snapshots)")
    half = n
    ax_w = fig.add_subplot(grid[1, :half])
    ax_s = fig.add_subplot(grid[1, half:])
    ax_w.plot(data["t"], data["width"][:, 0], color="k", lw=1, label="a1")
    ax_w.plot(data["t"], data["width"][:, 1], color="tab:red", lw=1, ls="--", label="a2")
    ax_w.set_xlabel("tau")
    ax_w.set_ylabel("width / a0")
    ax_w.legend(**LEGEND_STYLE)
    if "psd" in data:
        f, p = np.asarray(data["psd_f"]), np.asarray(data["psd"])
        ok = (f > 0) & (p > 0)
        ax_s.semilogy(f[ok], p[ok], color="k", lw=0.8, label="PSD of a1 (settled)")
        if np.isfinite(T) and T > 0 and ok.any():
            for k in range(1, min(12, int(f[ok].max() * T)) + 1):  # the ones in view
                ax_s.axvline(k / T, color="tab:red", lw=0.6, ls=":",
                             label="n / T" if k == 1 else None)
        ax_s.set_xlim(0, min(f.max(), 12 / T) if np.isfinite(T) and T > 0 else None)
        ax_s.set_xlabel("frequency (1/tau)")
        ax_s.legend(fontsize=8, loc="upper right")
    fig.suptitle("supplement full_plot: phase planes at three points in each gel and the "
                 "water's midpoint (full model, paper-fig2)")
    return save_figure(fig, path)


def _phase_plot(data: dict[str, Any], path: Path) -> Path:
    """The supplement's phase_plot: nullclines, the fixed point (red) and sample
    trajectories at A, B (left); the relaxation cycle at B = 50 with the turning points the
    supplement predicts (right, log axes)."""
    plt = pyplot()
    A, B = data["A"], data["B"]
    fig, (ax, ax_r) = plt.subplots(1, 2, figsize=(11, 4.6), constrained_layout=True)
    x_hi = 1.05 * max(float(np.max(X)) for X, _ in data["trajectories"])
    y_hi = 1.05 * max(float(np.max(Y)) for _, Y in data["trajectories"])
    x = np.linspace(0.02 * x_hi, x_hi, 600)
    ax.plot(x, ((1 + B) * x - A) / x ** 2, color="tab:blue", lw=1.2,
            label="X nullcline: Y = ((1+B)X - A)/X^2")
    ax.plot(x, B / x, color="tab:green", lw=1.2, label="Y nullcline: Y = B/X")
    for X, Y in data["trajectories"]:
        ax.plot(X, Y, color="k", lw=0.7)
    ax.plot([A], [B / A], "o", color="tab:red", ms=7, label="fixed point (A, B/A)")
    ax.set_xlim(0, x_hi)
    ax.set_ylim(0, y_hi)
    ax.set_xlabel("X")
    ax.set_ylabel("Y")
    ax.legend(fontsize=8)
    ax.set_title(f"A = {A:g}, B = {B:g}", fontsize=9, loc="left")
    Bb = data["cycle_B"]
    eps = 1.0 / Bb
    X, Y = data["cycle"]
    ax_r.loglog(X, Y, color="k", lw=0.8, label="simulated cycle")
    xr = np.logspace(np.log10(0.5 * X.min()), np.log10(2 * X.max()), 600)
    xn = ((1 + Bb) * xr - A) / xr ** 2
    ax_r.loglog(xr[xn > 0], xn[xn > 0], color="tab:blue", lw=1, label="X nullcline")
    ax_r.loglog(xr, Bb / xr, color="tab:green", lw=1, label="Y nullcline")
    top = (1 + eps) ** 2 / (4 * eps ** 2 * A)
    pts = [(2 * eps * A, top), (top, Bb / top), (eps ** -0.5, eps ** -0.5),
           (X.min(), 2 * eps ** -0.5)]
    ax_r.plot(*zip(*pts), "o", color="tab:red", ms=6, mfc="none",
              label="supplement's turning points")
    ax_r.set_xlabel("X")
    ax_r.set_ylabel("Y")
    ax_r.legend(fontsize=8)
    ax_r.set_title(f"the relaxation cycle at B = {Bb:g} (eps = {eps:g})", fontsize=9,
                   loc="left")
    fig.suptitle("supplement phase_plot: the Brusselator")
    return save_figure(fig, path)


def _approx_compare(data: dict[str, Any], path: Path) -> Path:
    """The supplement's approx_compare_plot: eq. y10y20 (dark) against the simulated Y1, Y2
    over one period T1, fast periods j T2 marked."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(9, 4.2), constrained_layout=True)
    if "t" in data:
        t = data["t"]
        ax.plot(t, data["Y"][:, 0], color="tab:red", lw=1, label="Y1 simulated")
        ax.plot(t, data["Y"][:, 1], color="tab:red", lw=1, ls="--", label="Y2 simulated")
        ax.plot(t, data["Y1a"], color="k", lw=1.4, label="Y10 (eq. y10y20)")
        ax.plot(t, data["Y2a"], color="k", lw=1.4, ls="--", label="Y20 (eq. y10y20)")
        for j in range(1, int(data["n"]) + 1):
            ax.axvline(j * data["T2"], color="0.7", lw=0.6, ls=":")
        ax.set_title(f"Q = 2.5 eps^2 = {data['Q']:g}; dotted: j T2\n(T2 = {data['T2']:.4g})",
                     fontsize=9, loc="left")
    ax.set_xlabel("tau since gel 1 joined its slow branch")
    ax.set_ylabel("Y")
    ax.legend(**{**LEGEND_STYLE, "ncol": 4})
    fig.suptitle("approx_compare_plot: A = 1, eps = 1/50, k = 10")
    return save_figure(fig, path)


def _coupled_phi(data: dict[str, Any], path: Path) -> Path:
    """Eq. coupled_system_phi: the simulated period over Q at each strain, with one
    Brusselator's period at the paper's rate (dashed) and at the volume-weighted rate
    (solid) (left); how far the simulated period is from each, over Q (right, log)."""
    plt = pyplot()
    fig, (ax, ax_d) = plt.subplots(1, 2, figsize=(12, 4.4), constrained_layout=True)
    qs = np.asarray(data["Q"], dtype=float)
    colours = plt.get_cmap("viridis")
    levels = list(data["periods"])
    for j, E in enumerate(levels):
        c = colours(j / max(1, len(levels) - 1) * 0.85)
        T = np.asarray(data["periods"][E], dtype=float)
        ax.plot(qs, T, "o-", color=c, ms=5, label=f"E = {E:g} simulated")
        ax.axhline(data["exact"]["paper"][E], color=c, lw=1, ls="--")
        ax.axhline(data["exact"]["volume"][E], color=c, lw=1)
        ax.axhline(data["formula"][E], color=c, lw=0.8, ls=":")
        for w, style in (("paper", dict(ls="--", marker="s")), ("volume",
                                                                dict(ls="-", marker="o"))):
            dev = np.maximum(np.abs(T / data["exact"][w][E] - 1), 1e-9)
            ax_d.loglog(qs, dev, color=c, ms=4, mfc="none", **style,
                        label=f"E = {E:g}, " + ("(Phi1+Phi2)/2" if w == "paper"
                                                 else "volume-weighted"))
    ax.set_xscale("log")
    ax.set_xlabel("Q")
    ax.set_ylabel("period (tau)")
    ax.set_title("one Brusselator at (Phi1+Phi2)/2 dashed, at the volume-weighted rate solid, "
                 "eq. coupled_period dotted", fontsize=8, loc="left")
    ax.legend(fontsize=7)
    ax_d.set_xlabel("Q")
    ax_d.set_ylabel("|simulated / one Brusselator - 1|")
    ax_d.set_title("the pair converges to the volume-weighted rate as 1/Q", fontsize=9,
                   loc="left")
    ax_d.legend(fontsize=6, ncol=2)
    fig.suptitle("supplement eq. coupled_system_phi: paper-send-signal, reduced model")
    return save_figure(fig, path)


DRAW = {"fig2_full_plots": _fig2, "compare_full_model": _compare, "vary_q": _vary_q,
        "send_signal": _send, "supp_chaos_plot": _chaos, "supp_t1_t2_plot": _t1t2,
        "supp_full_plot": _full_plot, "supp_phase_plot": _phase_plot,
        "supp_approx_compare": _approx_compare, "supp_coupled_system_phi": _coupled_phi}
"""Figure name -> drawing function."""


def draw(figure: Any, out: str | Path) -> Path | None:
    """Draw ``figure`` to ``out/<name>.png``; None for a figure without a drawing."""
    fn = DRAW.get(figure.name)
    if fn is None:
        return None
    return fn(figure.data, Path(out) / f"{figure.name}.png")
