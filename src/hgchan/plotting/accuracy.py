"""Figures of ``hgchan accuracy`` and ``hgchan error-budget``.

- :func:`plot_ladder`: error against the reference over wall time, the Pareto front;
- :func:`plot_budget`: the decoded-strain error per level, split into its parts.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from hgchan.plotting.figure import pyplot, save_figure

if TYPE_CHECKING:
    from hgchan.analysis.accuracy.budget import Budget
    from hgchan.analysis.accuracy.ladder import Ladder

__all__ = ["plot_budget", "plot_ladder"]


def plot_ladder(ladder: Ladder, path: str | Path) -> Path:
    """Error against reference vs wall time (log-log), one marker per physics, the Pareto
    front as a step line, the reference at its own convergence estimate."""
    plt = pyplot()
    from hgchan.analysis.accuracy.ladder import TARGET_ERROR

    fig, ax = plt.subplots(figsize=(8.5, 5.5))
    markers = {"tolerance": "o", "grid": "^", "effect": "s", "parameter": "D", "matched": "*"}
    physics = []
    for r in ladder.rungs:
        if r.available and r.spec.physics not in physics:
            physics.append(r.spec.physics)
    colors = plt.get_cmap("tab20")
    floor = 1e-16
    for k, p in enumerate(physics):
        rs = [r for r in ladder.rungs if r.available and r.spec.physics == p
              and not r.reference and math.isfinite(r.vs_ref)]
        if not rs:
            continue
        xs = [r.wall for r in rs]
        ys = [max(r.vs_ref, floor) for r in rs]
        # a line joins a tolerance ladder only (grid rungs mix grids and tolerances)
        line = "-" if rs[0].spec.kind == "tolerance" and len(rs) > 1 else "none"
        ax.plot(xs, ys, marker=markers.get(rs[0].spec.kind, "o"), linestyle=line,
                color=colors(k % 20), label=p, alpha=0.85)
    ref = ladder.rungs[ladder.reference]
    conv = ladder.convergence.get("error")
    if conv is not None:
        ax.plot([ref.wall], [max(conv, floor)], marker="P", markersize=12, color="black",
                linestyle="none", label="reference (error = its convergence)")
    front = [r for r in ladder.rungs if r.pareto]
    fx = [r.wall for r in front]
    fy = [max(r.vs_ref, floor) for r in front]
    if fx:
        ax.step(fx, fy, where="post", color="red", linewidth=1.5, alpha=0.6,
                label="Pareto front")
        ax.plot(fx, fy, "o", markersize=12, markerfacecolor="none", markeredgecolor="red")
    ax.axhline(TARGET_ERROR, color="grey", linestyle="--", linewidth=1)
    ax.text(min(r.wall for r in ladder.rungs if r.available), TARGET_ERROR * 1.15,
            "1 % target", color="grey", fontsize=8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("wall time of the channel [s]")
    ax.set_ylabel("error vs reference (periods, relative)")
    ax.set_title(f"accuracy vs time: {ladder.text!r} on {ladder.scene.name} "
                 f"(reference: {ref.spec.physics}, {ref.spec.label})", loc="left", fontsize=9)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    ax.grid(True, which="both", alpha=0.2)
    fig.tight_layout()
    return save_figure(fig, path)


def plot_budget(budget: Budget, path: str | Path) -> Path:
    """Stacked bars of the decoded-strain error per level: formula, discretisation,
    transient (settle 1) and model error, one bar without and one with lumped storage;
    beside it the relative period errors (log axis)."""
    plt = pyplot()
    levels = np.asarray(budget.protocol.levels, float)
    from hgchan.analysis.accuracy.budget import formula_weighting

    weighting = formula_weighting(budget.decoder)
    comps = [(f"formula ({weighting})", "tab:blue"), ("discretisation / tolerance", "tab:green"),
             ("transient, settle_periods=1", "tab:orange")]
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4.8))
    x = np.arange(levels.size)
    width = 0.38
    top = 3 * budget.half_spacing if math.isfinite(budget.half_spacing) else 0.3
    tops = []
    for j, (model_row, hatch) in enumerate((("model: reduced vs full", ""),
                                            ("model: reduced + storage vs full", "//"))):
        bottom = np.zeros(levels.size)
        for name, color in comps + [(model_row, "tab:red")]:
            if budget.decoder == "calibrated" and name.startswith("formula"):
                continue
            v = np.nan_to_num(budget.row(name).strain, nan=0.0)
            ax.bar(x + (j - 0.5) * width, v, width, bottom=bottom, color=color,
                   hatch=hatch, edgecolor="white",
                   label=(name if j == 0 or name == model_row else None))
            bottom += v
        tops.append(bottom.copy())
    ymax = min(top, max(1.15 * float(np.max(tops)), budget.half_spacing * 1.3))
    ax.set_ylim(0, ymax)
    for j, bottom in enumerate(tops):
        for k, b in enumerate(bottom):
            if b > ymax:
                ax.text(x[k] + (j - 0.5) * width, ymax * 0.97, f"{b:.2g}\n(off scale)",
                        ha="center", va="top", fontsize=7, color="white")
    ax.axhline(budget.half_spacing, color="black", linestyle="--", linewidth=1,
               label="decision margin (half spacing)")
    ax.set_xticks(x, [f"E = {e:g}\nplain | storage" for e in levels])
    ax.set_ylabel("decoded strain error |dÊ|")
    ax.set_title(f"error budget: {budget.scene.name}, decoder {budget.decoder}", loc="left",
                 fontsize=9)
    ax.legend(fontsize=7, frameon=False)
    names = [r.component for r in budget.rows]
    for k, e in enumerate(levels):
        vals = [max(float(np.nan_to_num(r.rel[k], nan=0.0)), 1e-12) for r in budget.rows]
        ax2.barh(np.arange(len(names)) + (k - 1) * 0.27, vals, 0.27, label=f"E = {e:g}")
    ax2.set_yticks(np.arange(len(names)), names, fontsize=7)
    ax2.set_xscale("log")
    ax2.set_xlabel("relative period error")
    ax2.invert_yaxis()
    ax2.legend(fontsize=7, frameon=False)
    fig.tight_layout()
    return save_figure(fig, path)
