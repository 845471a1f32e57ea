"""Figures of ``hgchan analyze``.

- :func:`plot_stability`: per system, max Re lambda of every fixed-point branch over Q and
  the simulated amplitude of Y1 (from rest, sweeping up, sweeping down).
- :func:`plot_locking`: the supplement's ``t1_t2_plot``: T2, T1 and T1/T2 over Q, simulated
  (red) against the asymptotic predictions (dark).
- :func:`plot_spectrum`: the supplement's ``chaos_plot`` (phase planes, PSD against period)
  and the hgchan scene's time series and phase planes.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Sequence

import numpy as np

from hgchan.plotting.figure import GEL_COLORS, LEGEND_STYLE, pyplot, save_figure

if TYPE_CHECKING:
    from hgchan.analysis.oscillators.locking import LockingAnalysis
    from hgchan.analysis.oscillators.spectra import SpectrumRun
    from hgchan.analysis.oscillators.stability import StabilityAnalysis

__all__ = ["plot_locking", "plot_spectrum", "plot_stability"]

_SWEEP = {"rest": ("k", "o", "from rest"), "up": ("tab:red", "^", "sweep up"),
          "down": ("tab:green", "v", "sweep down")}


def plot_stability(analyses: Sequence[StabilityAnalysis], path: str | Path) -> Path:
    """Two rows per system: max Re lambda of each branch (symlog) and simulated amplitude."""
    plt = pyplot()
    n = len(analyses)
    fig, axes = plt.subplots(2, n, figsize=(6.5 * n, 7.5), squeeze=False, sharex="col",
                             constrained_layout=True)
    cmap = plt.get_cmap("tab10")
    for c, a in enumerate(analyses):
        ax, ax2 = axes[0, c], axes[1, c]
        for br in a.branches:
            color = "k" if br.symmetric else cmap(br.id % 10)
            q, m = np.array(br.Q), np.array(br.max_re)
            ax.plot(q, m, "-", color=color, lw=1.6 if br.symmetric else 1.2,
                    label=br.label.replace("branch ", "#"))
            st = m < 0
            if np.any(st):
                ax.plot(q[st], m[st], ".", color=color, ms=4)
        ax.axhline(0.0, color="0.5", lw=0.8)
        for t in a.thresholds:
            ax.axvline(t.Q, color="0.6", ls=":", lw=0.8)
            ax.text(t.Q, 0.0, f" {t.kind} {t.Q:.4g}", rotation=90, fontsize=6, va="bottom",
                    color="0.35")
        ax.set_xscale("log")
        ax.set_yscale("symlog", linthresh=1e-2)
        ax.set_ylabel("max Re λ")
        ax.set_title(f"{a.name}: fixed-point branches (dots: stable)", loc="left",
                     fontsize=9)
        ax.legend(fontsize=6, loc="upper left", frameon=False)
        for name, pts in a.sweeps.items():
            color, marker, label = _SWEEP[name]
            q = np.array([p.Q for p in pts])
            amp = np.array([p.amplitude for p in pts])
            ax2.plot(q, amp, marker=marker, ls="-", lw=0.6, ms=4, color=color,
                     mfc="none" if name != "rest" else color, label=label)
        for t in a.transitions:
            ax2.axvline(t.Q, color=_SWEEP[t.sweep][0], ls="--", lw=0.8)
        ax2.set_xscale("log")
        ax2.set_xlabel("Q")
        ax2.set_ylabel("peak-to-peak Y1 after transients")
        ax2.set_title(f"{a.name}: simulated amplitude (dashed: bisected transitions)",
                      loc="left", fontsize=9)
        if a.sweeps:
            ax2.legend(fontsize=7, loc="center", frameon=False)
    return save_figure(fig, path)


def plot_locking(a: LockingAnalysis, path: str | Path) -> Path:
    """Three panels over Q: T2, T1 (simulated red, predicted dark) and T1/T2 against n."""
    from hgchan.physics.locking import locking_ratio

    plt = pyplot()
    q = np.array([p.Q for p in a.points])
    pos = q[q > 0]
    lo, hi = (pos.min(), pos.max()) if pos.size else (1e-4, 1.0)
    dense = np.geomspace(lo, hi, 600)
    pred = [locking_ratio(float(x), a.k, a.A, 1.0 / a.B) for x in dense]
    T2p = np.array([p.T2 for p in pred])
    T1p = np.array([p.T1 for p in pred])
    npred = np.array([p.n for p in pred])
    T1 = np.array([p.T1 for p in a.points])
    T2 = np.array([p.T2 for p in a.points])
    ratio = np.array([p.ratio for p in a.points])
    fig, (ax1, ax2, ax3) = plt.subplots(3, 1, sharex=True, figsize=(8, 9),
                                        constrained_layout=True)
    ax1.plot(dense, T2p, color="0.15", lw=1.5, label="asymptotic T2 (Y20(T2) = Y_max)")
    ax1.plot(q, T2, "o", color="tab:red", ms=4, label="simulated T2")
    ax1.set_ylabel("T2")
    ax1.legend(**LEGEND_STYLE)
    ax1.set_title(f"(a) fast oscillator, A = {a.A:g}, eps = 1/{a.B:g}, k = {a.k:g}",
                  loc="left", fontsize=9)
    ax2.plot(dense, T1p, color="0.15", lw=1.5, label="predicted T1 = n T2")
    ax2.plot(q, T1, "o", color="tab:red", ms=4, label="simulated T1")
    ax2.set_ylabel("T1")
    ax2.legend(**LEGEND_STYLE)
    ax2.set_title("(b) slow oscillator", loc="left", fontsize=9)
    ax3.step(dense, npred, where="mid", color="0.15", lw=1.5, label="predicted n")
    ax3.plot(q, ratio, "o", color="tab:red", ms=4, label="simulated T1/T2")
    for pl in a.plateaus:
        ax3.hlines(pl.n, pl.Q_lo, pl.Q_hi, color="tab:red", lw=4, alpha=0.3)
    dead = [p.Q for p in a.points if not p.oscillating]
    for ax in (ax1, ax2, ax3):
        if dead:
            ax.axvspan(min(dead), max(dead), color="0.9", zorder=-1)
        ax.set_xscale("log")
    ax3.set_ylabel("T1 / T2")
    ax3.set_xlabel("Q")
    ax3.legend(**LEGEND_STYLE)
    ax3.set_title("(c) locking ratio (bands: integer plateaus; grey: no oscillation)",
                  loc="left", fontsize=9)
    return save_figure(fig, path)


def _phase(ax, run: SpectrumRun) -> None:
    for g in (0, 1):
        ax.plot(run.X[:, g], run.Y[:, g], lw=0.4, color=GEL_COLORS[g], label=f"gel {g + 1}")
    ax.set_xlabel("X", fontsize=7)
    ax.set_ylabel("Y", fontsize=7)
    ax.tick_params(labelsize=6)


def plot_spectrum(coupled: Sequence[SpectrumRun], scene: Sequence[SpectrumRun],
                  path: str | Path) -> Path:
    """Rows per Q: coupled_system phase plane and PSD against period; the scene's time
    series of Y1, Y2 and phase plane."""
    plt = pyplot()
    rows = max(len(coupled), len(scene), 1)
    cols = (2 if coupled else 0) + (2 if scene else 0)
    fig, axes = plt.subplots(rows, max(cols, 1), figsize=(3.6 * max(cols, 1), 2.3 * rows),
                             squeeze=False, constrained_layout=True)
    for r in range(rows):
        c = 0
        if coupled:
            ax_p, ax_s = axes[r, 0], axes[r, 1]
            c = 2
            if r < len(coupled):
                run = coupled[r]
                _phase(ax_p, run)
                ax_p.set_title(f"{run.system}, Q = {run.Q:g}", loc="left", fontsize=8)
                if run.spectra is not None:
                    shortest = min([T for lst in run.dominant for T, _ in lst
                                    if math.isfinite(T)], default=1.0)
                    for g, sp in enumerate(run.spectra):
                        per, psd = sp.period[1:], sp.psd[1:]
                        ok = (psd > 0) & (per >= 0.3 * shortest)
                        ax_s.loglog(per[ok], psd[ok], lw=0.7, color=GEL_COLORS[g],
                                    label=f"Y{g + 1}")
                    for T, _ in run.dominant[0][:1]:
                        if math.isfinite(T):
                            ax_s.axvline(T, color="0.5", ls=":", lw=0.8)
                    ax_s.set_title("PSD vs period; dominant Y1 "
                                   + ", ".join(f"{T:.3g}" for T, _ in run.dominant[0]),
                                   loc="left", fontsize=7)
                else:
                    ax_s.text(0.5, 0.5, "no oscillation", ha="center", transform=ax_s.transAxes)
                ax_s.set_xlabel("period", fontsize=7)
                ax_s.tick_params(labelsize=6)
                if r == 0:
                    ax_p.legend(fontsize=6, frameon=False)
                    ax_s.legend(fontsize=6, frameon=False)
            else:
                ax_p.axis("off")
                ax_s.axis("off")
        if scene:
            ax_t, ax_q = axes[r, c], axes[r, c + 1]
            if r < len(scene):
                run = scene[r]
                longest = max([T for lst in run.dominant for T, _ in lst[:1]
                               if math.isfinite(T)], default=run.t[-1] - run.t[0])
                show = run.t >= run.t[-1] - 6.0 * longest  # the last few periods
                for g in (0, 1):
                    ax_t.plot(run.t[show], run.Y[show, g], lw=0.8, color=GEL_COLORS[g],
                              label=f"Y{g + 1}")
                ax_t.set_xlabel("tau", fontsize=7)
                ax_t.tick_params(labelsize=6)
                dom = ", ".join(f"{T:.3g}" for T, _ in run.dominant[0][:2])
                ax_t.set_title(f"{run.system}, Q = {run.Q:g}; T(Y1) {dom}", loc="left",
                               fontsize=8)
                _phase(ax_q, run)
                if r == 0:
                    ax_t.legend(fontsize=6, frameon=False)
            else:
                ax_t.axis("off")
                ax_q.axis("off")
    return save_figure(fig, path)
