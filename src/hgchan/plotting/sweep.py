"""Figures of a sweep's bandwidth report (``hgchan report --plot-dir``): the SER heatmap
over the first two grid axes, SER against dtau per group with interval bands, and rates
against the first axis. A cell without errors is drawn at the upper end of its 95 %
interval, marked as an upper bound (``≤`` in the heatmap, an open downward triangle in the
curves): it was not measured at any particular value below that.

Per cell, from the per-window sample a sweep stores of it (its first messages:
:class:`hgchan.analysis.sweep.CellSample`), the period eye diagram and the decision regions
of :mod:`hgchan.plotting.demodulator` (``eye_<cell>.png``, ``decisions_<cell>.png``): for
every sampled cell when there are at most :data:`AUTO_SAMPLE_CELLS`, else for the cells
``eye_cells`` selects (:func:`select_sample_cells`)."""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from hgchan.errors import InputError
from hgchan.plotting.figure import pyplot, save_figure

if TYPE_CHECKING:
    from hgchan.analysis.report import Report

__all__ = ["AUTO_SAMPLE_CELLS", "is_bound", "plotted_ser", "sample_file_stem",
           "select_sample_cells", "write_plots", "write_sample_plots"]

#: resolution of the report's PNG files
SWEEP_DPI = 110
#: sampled cells up to which ``eye_cells = "auto"`` draws every one (two PNGs a cell)
AUTO_SAMPLE_CELLS = 16


def _ordered(values: list[Any]) -> list[Any]:
    """Unique values (by repr: lists are allowed), sorted if all are numbers."""
    unique = list({repr(v): v for v in values if v is not None}.values())
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in unique):
        return sorted(unique)
    return unique


def _label(v: Any) -> str:
    return f"{v:.3g}" if isinstance(v, float) else str(v)


def _is_log(values: list[float]) -> bool:
    v = np.asarray([x for x in values if isinstance(x, (int, float))], dtype=float)
    return v.size > 2 and np.all(v > 0) and v.max() / v.min() > 50


def is_bound(cell: dict[str, Any]) -> bool:
    """Whether a cell is drawn as an upper bound: symbols sent, no symbol error."""
    errors = cell["errors"] if "errors" in cell else cell["ser"]
    return bool(cell.get("symbols", 1)) and errors == 0


def plotted_ser(cell: dict[str, Any]) -> float:
    """The SER a cell is drawn at: its estimate, or, with zero errors, the upper end of its
    95 % interval (``ser_high``), drawn as an upper bound (not as a point at a floor).

    >>> plotted_ser({"ser": 0.0, "errors": 0, "ser_high": 0.0183, "symbols": 200})
    0.0183
    >>> plotted_ser({"ser": 0.05, "errors": 10, "ser_high": 0.09, "symbols": 200})
    0.05
    """
    if not cell.get("symbols", 1):
        return float("nan")  # nothing sent: nothing to draw
    return float(cell["ser_high"]) if is_bound(cell) else float(cell["ser"])


def write_plots(report: Report, folder: str | Path, eye_cells: str = "auto") -> list[Path]:
    """Heatmap, SER-vs-dtau curves and rate-vs-first-axis plots as PNG files in
    ``folder`` (created if missing), and the sampled cells' eye diagrams and decision
    regions (``eye_cells``: :func:`select_sample_cells`); returns the paths written."""
    select_sample_cells(report, eye_cells)  # a bad selector fails before any file is written
    plt = pyplot()
    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise InputError("plot_dir", str(folder), f"cannot be created: {err.strerror}") from None
    cells = report.cells
    written: list[Path] = []
    axes = report.axes
    first = next((a for a in axes if a != report.time_axis), axes[0])
    second = report.time_axis if report.time_axis else (axes[1] if len(axes) > 1 else None)
    title = f"{report.run['scene_name']} / {report.run['protocol_name']}"

    floor_ser = plotted_ser

    if second is not None:
        xs = _ordered([c.get(second) for c in cells])
        ys = _ordered([c.get(first) for c in cells])
        xr, yr = [repr(x) for x in xs], [repr(y) for y in ys]
        grid = np.full((len(ys), len(xs)), np.nan)
        for c in cells:  # a third axis, if any, overwrites: the heatmap shows the first two
            if repr(c.get(first)) in yr and repr(c.get(second)) in xr:
                grid[yr.index(repr(c[first])), xr.index(repr(c[second]))] = floor_ser(c)
        fig, ax = plt.subplots(figsize=(1.2 + 0.9 * len(xs), 1.2 + 0.45 * len(ys)))
        im = ax.imshow(np.log10(grid), origin="lower", aspect="auto", cmap="viridis_r",
                       vmin=-3, vmax=0)
        ax.set_xticks(range(len(xs)), [_label(x) for x in xs])
        ax.set_yticks(range(len(ys)), [_label(y) for y in ys])
        ax.set_xlabel(second)
        ax.set_ylabel(first)
        bounds = np.zeros(grid.shape, dtype=bool)
        for c in cells:
            if repr(c.get(first)) in yr and repr(c.get(second)) in xr:
                bounds[yr.index(repr(c[first])), xr.index(repr(c[second]))] = is_bound(c)
        for (i, j), v in np.ndenumerate(grid):
            if np.isfinite(v):
                ax.text(j, i, ("≤" if bounds[i, j] else "") + f"{v:.2g}", ha="center",
                        va="center", fontsize=7, color="white" if v > 0.03 else "black")
        fig.colorbar(im, ax=ax, label=f"log10 SER (≤: 0 errors, upper end of the "
                                      f"{report.ci} 95 % interval)")
        ax.set_title(f"SER: {title}", fontsize=9)
        fig.tight_layout()
        path = folder / "ser_heatmap.png"
        written.append(save_figure(fig, path, dpi=SWEEP_DPI))

    if report.time_axis is not None:
        fig, ax = plt.subplots(figsize=(6.5, 4.2))
        groups: dict[Any, list[dict[str, Any]]] = {}
        for c in cells:
            groups.setdefault(repr([c.get(a) for a in axes if a != report.time_axis]),
                              []).append(c)
        cmap = plt.get_cmap("viridis")
        ordered = list(groups.values())
        if all(isinstance(m[0].get(first), (int, float)) for m in ordered):
            ordered.sort(key=lambda m: m[0][first])
        for k, members in enumerate(ordered):
            members.sort(key=lambda c: c["dtau"])
            x = np.array([c["dtau"] for c in members], dtype=float)
            y = np.array([floor_ser(c) for c in members], dtype=float)
            bound = np.array([is_bound(c) for c in members], dtype=bool)
            lo = [max(c["ser_low"], 1e-4) for c in members]
            hi = [c["ser_high"] for c in members]
            color = cmap(k / max(len(groups) - 1, 1))
            label = ", ".join(_label(members[0].get(a)) for a in axes if a != report.time_axis)
            ax.plot(x, y, "-", color=color, lw=1, label=label)
            ax.plot(x[~bound], y[~bound], "o", color=color, ms=3, gid="measured")
            # zero errors: the upper end of the interval, an arrow pointing down
            ax.plot(x[bound], y[bound], "v", color=color, ms=6, mfc="none",
                    gid="upper bound")
            ax.fill_between(x, lo, hi, color=color, alpha=0.07, lw=0)
        ax.axhline(report.target_ser, color="red", ls="--", lw=0.8,
                   label=f"target {report.target_ser:g}")
        ax.set_yscale("log")
        ax.set_ylim(1e-4, 1.1)
        ax.set_xlabel("dtau [tau]")
        ax.plot([], [], "v", color="0.3", mfc="none", ms=6,
                label="0 errors: upper end of the interval")
        ax.set_ylabel(f"SER ({report.ci} 95 % band)")
        ax.legend(fontsize=6, ncol=2, title=", ".join(a for a in axes
                                                      if a != report.time_axis),
                  title_fontsize=7)
        ax.set_title(f"SER vs dtau: {title}", fontsize=9)
        fig.tight_layout()
        path = folder / "ser_vs_dtau.png"
        written.append(save_figure(fig, path, dpi=SWEEP_DPI))

    xs_rows = [r for r in report.rows if isinstance(r.group.get(first), (int, float))]
    if xs_rows:
        fig, ax = plt.subplots(figsize=(6.0, 4.0))
        x = [r.group[first] for r in xs_rows]
        ax.plot(x, [r.bit_rate or 0.0 for r in xs_rows], "o-",
                label=f"log2 M / slot at the shortest dtau meeting SER <= "
                      f"{report.target_ser:g}")
        ax.plot(x, [r.info_rate or 0.0 for r in xs_rows], "s--", label="I(X;Y) / slot there")
        best_cap: dict[Any, float] = {}
        for c in cells:
            if isinstance(c.get(first), (int, float)) and c.get("capacity_rate") is not None:
                best_cap[c[first]] = max(best_cap.get(c[first], 0.0), c["capacity_rate"])
        if best_cap:
            keys = sorted(best_cap)
            ax.plot(keys, [best_cap[k] for k in keys], "^:",
                    label="max over dtau of capacity / slot")
        if _is_log(x):
            ax.set_xscale("log")
        ax.set_xlabel(first)
        ax.set_ylabel("bits per tau")
        ax.legend(fontsize=7)
        ax.set_title(f"rate vs {first}: {title}", fontsize=9)
        fig.tight_layout()
        path = folder / f"rate_vs_{first.replace('.', '_')}.png"
        written.append(save_figure(fig, path, dpi=SWEEP_DPI))
    written += write_sample_plots(report, folder, eye_cells)
    return written


def select_sample_cells(report: Report, eye_cells: str = "auto") -> list[dict[str, Any]]:
    """The cells of ``report`` (with a stored sample) whose eye diagram and decision
    regions are drawn.

    Args:
        eye_cells: ``"auto"`` (every sampled cell if at most :data:`AUTO_SAMPLE_CELLS`,
            else none), ``"all"``, ``"none"``, or ``FIELD=VALUE[,FIELD=VALUE...]``: the
            cells whose grid values are those (numbers compared as numbers).

    Raises:
        InputError: a selector naming no grid axis, or selecting no sampled cell.
    """
    from hgchan._toml import parse_value

    sampled = [c for c in report.cells if c.get("cell_key") in report.samples]
    spec = eye_cells.strip()
    if spec in ("auto", "all", "none"):
        if spec == "none" or (spec == "auto" and len(sampled) > AUTO_SAMPLE_CELLS):
            return []
        return sampled
    want = {}
    for part in spec.split(","):
        name, eq, raw = part.partition("=")
        name = name.strip()
        if not eq or name not in report.axes:
            raise InputError("eye_cells", eye_cells, "must be auto, all, none or "
                             "FIELD=VALUE[,FIELD=VALUE...] with FIELD a grid axis ("
                             + ", ".join(report.axes) + ")")
        want[name] = parse_value(raw.strip())

    def same(a: Any, b: Any) -> bool:
        if isinstance(a, (int, float)) and isinstance(b, (int, float)):
            return math.isclose(float(a), float(b), rel_tol=1e-9)
        return a == b

    hits = [c for c in sampled if all(same(c.get(k), v) for k, v in want.items())]
    if not hits:
        raise InputError("eye_cells", eye_cells, f"selects none of the {len(sampled)} "
                         "cells with a stored sample")
    return hits


def sample_file_stem(cell: dict[str, Any], axes: list[str]) -> str:
    """The part of a cell's PNG names after ``eye_`` / ``decisions_``: its grid values.

    >>> sample_file_stem({"Q": 40.0, "dtau": 100.0, "receiver": "pll"}, ["Q", "dtau", "receiver"])
    'Q40_dtau100_receiver-pll'
    """
    parts = []
    for a in axes:
        v = cell.get(a)
        text = f"{v:g}" if isinstance(v, float) else str(v)
        sep = "" if isinstance(v, (int, float)) and not isinstance(v, bool) else "-"
        parts.append(re.sub(r"[^A-Za-z0-9.+-]+", "_", f"{a}{sep}{text}"))
    return "_".join(parts) or "cell"


def write_sample_plots(report: Report, folder: Path, eye_cells: str = "auto") -> list[Path]:
    """The eye diagram and decision regions of each cell :func:`select_sample_cells`
    selects, from its stored sample (module docstring)."""
    from hgchan.plotting.demodulator import plot_sample_decisions, plot_sample_eye

    written: list[Path] = []
    for cell in select_sample_cells(report, eye_cells):
        sample = report.samples[cell["cell_key"]]
        scene, protocol, setup = report.cell_setup(cell)
        stem = sample_file_stem(cell, report.axes)
        heading = ", ".join(f"{a} = {_label(cell.get(a))}" for a in report.axes)
        for what, draw in (("eye", plot_sample_eye), ("decisions", plot_sample_decisions)):
            written.append(draw(sample, scene, protocol, setup["decoder"],
                                folder / f"{what}_{stem}.png", receiver=setup["receiver"],
                                heading=heading))
    return written
