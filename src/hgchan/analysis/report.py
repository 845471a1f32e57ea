r"""Bandwidth report of a sweep (``hgchan report``): the fastest reliable symbol duration.

Cells of one run are grouped by the values of every grid axis except the *time axis*
(``dtau`` when it is on the grid). For each group (e.g. each Q):

- the **shortest dtau meeting the target SER**: the smallest grid dtau such that it and every
  longer dtau of the group meet ``SER <= target`` (so a lucky short dtau behind a failing
  longer one does not count). By default the criterion is the upper end of the SER
  interval (``criterion = "upper"``: the rate is then supported at 95 % confidence; with
  200 symbols and no errors the Wilson upper end is 1.9e-2, so a target of 1e-2 needs
  about 400 error-free symbols); ``"point"`` uses the estimate;
- at that dtau: slot ``dtau + guard`` (with the calibrated decoder, plus each message's
  preamble spread over its symbols), symbol rate ``1/slot``, raw bit rate
  ``log2(M)/slot`` (per tau, and per second given ``t_react``), bits per oscillation period
  ``log2(M) * T/slot`` with ``T`` the mean measured window period of the cell;
- for every cell: the mutual information :math:`I(X;Y)` of the measured confusion matrix
  with the uniform input the sweep sent, and the capacity of that discrete channel
  (Blahut-Arimoto, :mod:`hgchan.analysis.capacity`; erasures are one more output); the
  information rates ``I/slot`` and ``C/slot``.

Without a ``dtau`` axis each cell is its own group, judged at the protocol's dtau.

Plots (:func:`write_plots`, matplotlib Agg, imported lazily): the SER heatmap over the first
two grid axes, SER against dtau per group with interval bands, and rates against the first
axis.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from hgchan.errors import InputError

__all__ = ["BandwidthRow", "Report", "build_report", "write_plots"]

TIME_AXIS = "dtau"


@dataclass
class BandwidthRow:
    """One group of cells (one value of the non-time axes) and its best dtau."""

    group: dict[str, Any]
    dtau: float | None
    slot: float | None
    ser: float | None
    ser_low: float | None
    ser_high: float | None
    symbols: int | None
    symbol_rate: float | None
    bit_rate: float | None
    bit_rate_per_s: float | None
    bits_per_period: float | None
    mutual_information: float | None
    capacity: float | None
    info_rate: float | None
    capacity_rate: float | None
    note: str = ""


@dataclass
class Report:
    run: dict[str, Any]
    axes: list[str]
    time_axis: str | None
    target_ser: float
    criterion: str
    ci: str
    t_react: float | None
    rows: list[BandwidthRow]
    cells: list[dict[str, Any]] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        from dataclasses import asdict

        return {"run_key": self.run["run_key"], "scene": self.run["scene_name"],
                "protocol": self.run["protocol_name"], "axes": self.axes,
                "time_axis": self.time_axis, "target_ser": self.target_ser,
                "criterion": self.criterion, "ci": self.ci, "t_react": self.t_react,
                "rows": [asdict(r) for r in self.rows], "cells": self.cells}


def _cell_numbers(cell: dict[str, Any], protocol: dict[str, Any], ci: str,
                  decoder: str = "formula") -> dict[str, Any]:
    from hgchan.analysis.capacity import blahut_arimoto, mutual_information, transition_matrix
    from hgchan.analysis.sweep import summarize_cell

    s = summarize_cell(cell, ci)
    params = cell["params"]
    dtau = float(params.get(TIME_AXIS, protocol["dtau"]))
    guard = float(params.get("guard", protocol["guard"]))
    radix = int(params.get("radix", protocol["radix"]))
    counts = np.asarray(cell["confusion"])
    mi = cap = math.nan
    if counts.sum() > 0:
        W = transition_matrix(counts)
        mi = mutual_information(W)
        cap = blahut_arimoto(W).capacity
    slot = dtau + guard
    if decoder == "calibrated" and cell["symbols"]:
        # every message starts with the preamble: spread its slots over the symbols
        preamble = params.get("preamble", protocol.get("preamble"))
        n_pre = radix if preamble is None else len(preamble)
        slot *= 1 + n_pre * cell["messages"] / cell["symbols"]
    s.update(dtau=dtau, slot=slot, radix=radix, mutual_information=mi, capacity=cap,
             info_rate=mi / slot, capacity_rate=cap / slot)
    return s


def _num(x: Any) -> float | None:
    return None if x is None or not math.isfinite(float(x)) else float(x)


def build_report(store: Any, run_key: str | None = None, *, target_ser: float = 1e-2,
                 criterion: str = "upper", ci: str = "wilson",
                 t_react: float | None = None) -> Report:
    """The bandwidth report of one run of a results store (module docstring)."""
    if not 0 < target_ser < 1:
        raise InputError("target_ser", target_ser, "must lie in (0, 1)")
    if criterion not in ("upper", "point"):
        raise InputError("criterion", criterion, "must be 'upper' or 'point'")
    if t_react is not None and not (t_react > 0 and math.isfinite(t_react)):
        raise InputError("t_react", t_react, "must be a positive number of seconds")
    run = store.run(run_key)
    raw = store.cells(run["run_key"])
    if not raw:
        raise InputError("run", run["run_key"], "has no finished cells yet")
    grid_names = [a["name"] for a in run["grid"]]
    names = list(dict.fromkeys(grid_names + [k for c in raw for k in c["params"]]))
    decoder = run["settings"].get("decoder", "formula")
    cells = [_cell_numbers(c, run["protocol"], ci, decoder) for c in raw]
    time_axis = TIME_AXIS if TIME_AXIS in names else None
    group_axes = [n for n in names if n != time_axis]

    groups: dict[str, list[dict[str, Any]]] = {}
    for c in cells:
        key = repr([c.get(n) for n in group_axes])
        groups.setdefault(key, []).append(c)

    def order(values: list[dict[str, Any]]) -> tuple:
        first = values[0]
        return tuple((0, first.get(n)) if isinstance(first.get(n), (int, float))
                     else (1, str(first.get(n))) for n in group_axes)

    rows = []
    for members in sorted(groups.values(), key=order):
        members.sort(key=lambda c: c["dtau"])
        value = (lambda c: c["ser_high"]) if criterion == "upper" else (lambda c: c["ser"])
        best = None
        for i, c in enumerate(members):
            if all(value(m) <= target_ser for m in members[i:]):
                best = c
                break
        group = {n: members[0].get(n) for n in group_axes}
        if best is None:
            longest = members[-1]["dtau"]
            rows.append(BandwidthRow(group, None, None, None, None, None, None, None, None,
                                     None, None, None, None, None, None,
                                     note=f"no dtau up to {longest:g} meets the target"))
            continue
        bits = math.log2(best["radix"])
        slot = best["slot"]
        rate = bits / slot
        T = best.get("mean_period")
        rows.append(BandwidthRow(
            group=group, dtau=best["dtau"], slot=slot, ser=best["ser"],
            ser_low=best["ser_low"], ser_high=best["ser_high"], symbols=best["symbols"],
            symbol_rate=1 / slot, bit_rate=rate,
            bit_rate_per_s=rate / t_react if t_react else None,
            bits_per_period=rate * T if T else None,
            mutual_information=_num(best["mutual_information"]),
            capacity=_num(best["capacity"]), info_rate=_num(best["info_rate"]),
            capacity_rate=_num(best["capacity_rate"])))
    cell_out = [{k: (_num(v) if isinstance(v, float) else v) for k, v in c.items()}
                for c in cells]
    return Report(run, names, time_axis, target_ser, criterion, ci, t_react, rows, cell_out)


# --------------------------------------------------------------------------- plots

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


def write_plots(report: Report, folder: str | Path) -> list[Path]:
    """Heatmap, SER-vs-dtau curves and rate-vs-first-axis plots as PNG files in
    ``folder`` (created if missing); returns the paths written."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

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

    def floor_ser(c: dict[str, Any]) -> float:
        # zero errors: plot at half an error, so it shows on a log scale
        return max(c["ser"], 0.5 / max(c["symbols"], 1))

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
        for (i, j), v in np.ndenumerate(grid):
            if np.isfinite(v):
                ax.text(j, i, f"{v:.2g}", ha="center", va="center", fontsize=7,
                        color="white" if v > 0.03 else "black")
        fig.colorbar(im, ax=ax, label="log10 SER (0 errors: 0.5/n)")
        ax.set_title(f"SER: {title}", fontsize=9)
        fig.tight_layout()
        path = folder / "ser_heatmap.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(path)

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
            x = [c["dtau"] for c in members]
            y = [floor_ser(c) for c in members]
            lo = [max(c["ser_low"], 1e-4) for c in members]
            hi = [c["ser_high"] for c in members]
            color = cmap(k / max(len(groups) - 1, 1))
            label = ", ".join(_label(members[0].get(a)) for a in axes if a != report.time_axis)
            ax.plot(x, y, "o-", color=color, ms=3, lw=1, label=label)
            ax.fill_between(x, lo, hi, color=color, alpha=0.07, lw=0)
        ax.axhline(report.target_ser, color="red", ls="--", lw=0.8,
                   label=f"target {report.target_ser:g}")
        ax.set_yscale("log")
        ax.set_ylim(1e-4, 1.1)
        ax.set_xlabel("dtau [tau]")
        ax.set_ylabel(f"SER ({report.ci} 95 % band)")
        ax.legend(fontsize=6, ncol=2, title=", ".join(a for a in axes
                                                      if a != report.time_axis),
                  title_fontsize=7)
        ax.set_title(f"SER vs dtau: {title}", fontsize=9)
        fig.tight_layout()
        path = folder / "ser_vs_dtau.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(path)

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
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(path)
    return written
