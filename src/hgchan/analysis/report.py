r"""Bandwidth report of a sweep (``hgchan report``): the fastest reliable symbol duration.

Cells of one run are grouped by the values of every grid axis except the *time axis*
(``dtau`` when it is on the grid). For each group (e.g. each Q):

- the **shortest dtau meeting the target SER**: the smallest grid dtau such that it and every
  longer dtau of the group meet ``SER <= target`` (so a lucky short dtau behind a failing
  longer one does not count). By default the criterion is the upper end of the SER
  interval (``criterion = "upper"``: the rate is then supported at 95 % confidence; with
  200 symbols and no errors the Wilson upper end is 1.9e-2, so a target of 1e-2 needs
  about 400 error-free symbols); ``"point"`` uses the estimate;
- at that dtau: slot ``dtau + guard``, plus each message's preamble (with a decoder that
  needs one, or with ``sync = "preamble"``) and tail slots (viterbi's termination slot
  below two periods) spread over its symbols; symbol rate ``1/slot``, raw bit rate
  ``log2(M)/slot`` (information bits over all slots sent, preamble and tail included) (per tau, and per second given ``t_react``), bits per oscillation period
  ``log2(M) * T/slot`` with ``T`` the mean measured window period of the cell;
- for every cell: the mutual information :math:`I(X;Y)` of the measured confusion matrix
  with the uniform input the sweep sent, and the capacity of that discrete channel
  (Blahut-Arimoto, :mod:`hgchan.analysis.capacity`; erasures are one more output); the
  information rates ``I/slot`` and ``C/slot``;
- for every cell stored with them (schema 5): the flag counts
  (:func:`hgchan.analysis.sweep.flag_summary`: wrong decisions left "ok", flagged windows
  decided right, and their shares) and the soft-output capacity of sent level to window
  period (:meth:`hgchan.analysis.capacity.SoftHistogram.capacity`, bits per symbol with a
  bootstrap std, and per tau of ``slot``); ``None`` in a file written before (and no
  flags on the batch path, which keeps no window status).

Without a ``dtau`` axis each cell is its own group, judged at the protocol's dtau.

Per receiver: the setting axes of a sweep (``receiver``, ``sync``, ``decoder``:
:data:`hgchan.analysis.sweep.SETTING_AXES`) are grid axes like the others, so with
``--grid receiver=... --grid dtau=...`` each receiver (and decoder, sync mode) is a group
of its own: one row per receiver, its shortest reliable dtau and the bit rate there.
:attr:`Report.settings` gives the receiver, decoder and sync of the run that are not axes.

Plots: :func:`hgchan.plotting.sweep.write_plots` (plotting imports analysis, never the
reverse), with the period eye
diagram and the decision regions of the cells' stored samples (:attr:`Report.samples`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hgchan.errors import InputError
from hgchan.numeric import finite_or_none

__all__ = ["BandwidthRow", "Report", "build_report"]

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
    #: windows whose flags were judged, wrong ones left "ok" and their share of the
    #: wrong ones, flagged ones decided right and their share of the flagged ones
    #: (:func:`hgchan.analysis.sweep.flag_summary`; ``None``: not judged)
    flag_windows: int | None = None
    unflagged_errors: int | None = None
    unflagged_error_share: float | None = None
    flagged_right: int | None = None
    flagged_right_share: float | None = None
    #: soft-output capacity in bits per symbol, its bootstrap std, and per tau
    #: (:meth:`hgchan.analysis.capacity.SoftHistogram.capacity`; ``None``: not stored)
    soft_capacity: float | None = None
    soft_capacity_std: float | None = None
    soft_capacity_rate: float | None = None
    #: the operating bit rate over the soft capacity per tau (``None``: no soft output)
    rate_to_soft_capacity: float | None = None
    #: preamble and tail slots each message sends (counted in ``slot``)
    preamble_slots: int | None = None
    tail_slots: int | None = None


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
    #: cell key -> the cell's stored per-window sample
    #: (:class:`hgchan.analysis.sweep.CellSample`; none in a file of schema < 4)
    samples: dict[str, dict[str, Any]] = field(default_factory=dict, repr=False)

    def cell_setup(self, cell: dict[str, Any]) -> tuple[Any, Any, dict[str, str]]:
        """The scene, the protocol and the ``receiver``, ``decoder``, ``sync`` of a
        cell of :attr:`cells`: the run's, with the cell's grid values."""
        from hgchan.protocols import Protocol
        from hgchan.scenes import Scene

        over: dict[str, dict[str, Any]] = {"scene": {}, "protocol": {}, "settings": {}}
        for a in self.run["grid"]:
            if a["name"] in cell:
                over.setdefault(a["target"], {})[a["key"]] = cell[a["name"]]
        stored = self.run["settings"]
        settings = {k: str(over["settings"].get(k, stored.get(k, v))) for k, v in
                    (("decoder", "formula"), ("receiver", "zero-crossing"),
                     ("sync", "known"))}
        return (Scene.model_validate({**self.run["scene"], **over["scene"]}),
                Protocol.model_validate({**self.run["protocol"], **over["protocol"]}),
                settings)

    @property
    def settings(self) -> dict[str, str]:
        """The run's receiver, decoder and sync, those that are not grid axes."""
        stored = self.run["settings"]
        defaults = {"decoder": "formula", "receiver": "zero-crossing", "sync": "known"}
        return {k: stored.get(k, v) for k, v in defaults.items() if k not in self.axes}

    def to_dict(self) -> dict[str, Any]:
        from dataclasses import asdict

        return {"run_key": self.run["run_key"], "scene": self.run["scene_name"],
                "protocol": self.run["protocol_name"], "axes": self.axes,
                "time_axis": self.time_axis, "settings": self.settings,
                "target_ser": self.target_ser,
                "criterion": self.criterion, "ci": self.ci, "t_react": self.t_react,
                "rows": [asdict(r) for r in self.rows], "cells": self.cells}


_OVERHEADS: dict[str, tuple[int, int]] = {}


def _overhead_slots(run: dict[str, Any], params: dict[str, Any], decoder: str,
                    sync: str) -> tuple[int, int]:
    """Slots each message of a cell sends besides its symbols, as
    :func:`hgchan.link.send_symbols` sends them: the preamble (the decoder's when it needs
    one or when ``sync = "preamble"``, else none) and the decoder's tail
    (:meth:`hgchan.decoder.Decoder.tail_symbols`, e.g. viterbi's termination slot), on the
    cell's scene and protocol."""
    from hgchan.decoder import make_decoder
    from hgchan.protocols import Protocol
    from hgchan.scenes import Scene

    over: dict[str, dict[str, Any]] = {"scene": {}, "protocol": {}}
    for a in run["grid"]:
        if a["target"] in over and a["name"] in params:
            over[a["target"]][a["key"]] = params[a["name"]]
    key = _canon([run["run_key"], over, decoder, sync])
    if key not in _OVERHEADS:
        protocol = Protocol.model_validate({**run["protocol"], **over["protocol"]})
        scene = Scene.model_validate({**run["scene"], **over["scene"]})
        dec = make_decoder(decoder, scene, protocol)
        sent = dec.needs_preamble or sync == "preamble"
        _OVERHEADS[key] = (len(dec.preamble_symbols()) if sent else 0,
                           len(dec.tail_symbols()))
    return _OVERHEADS[key]


def _cell_numbers(cell: dict[str, Any], run: dict[str, Any], ci: str) -> dict[str, Any]:
    from hgchan.analysis.capacity import (SoftHistogram, blahut_arimoto, mutual_information,
                                          transition_matrix)
    from hgchan.analysis.sweep import summarize_cell

    s = summarize_cell(cell, ci)
    params = cell["params"]
    protocol = run["protocol"]
    settings = run["settings"]
    decoder = params.get("decoder", settings.get("decoder", "formula"))
    sync = params.get("sync", settings.get("sync", "known"))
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
    n_pre, n_tail = (_overhead_slots(run, params, decoder, sync) if cell["symbols"]
                     else (0, 0))
    if n_pre + n_tail:
        # every message sends its preamble and tail: spread their slots over the symbols
        slot *= 1 + (n_pre + n_tail) * cell["messages"] / cell["symbols"]
    soft = soft_std = math.nan
    if cell.get("soft") is not None and cell["symbols"]:
        est = SoftHistogram.from_record(cell["soft"]).capacity(bootstrap=20)
        soft, soft_std = est.capacity, est.std
    s.update(dtau=dtau, slot=slot, radix=radix, mutual_information=mi, capacity=cap,
             info_rate=mi / slot, capacity_rate=cap / slot, preamble_slots=n_pre,
             tail_slots=n_tail, soft_capacity=soft, soft_capacity_std=soft_std,
             soft_capacity_rate=soft / slot)
    return s


def _canon(value: Any) -> str:
    import json

    return json.dumps(value, sort_keys=True, default=str)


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
    if run["settings"].get("kind") == "network":
        raise InputError("run", run["run_key"], "is a network sweep: rerun its 'hgchan "
                         "network sweep' command (finished points are not recomputed) for "
                         "its table, or 'hgchan export' for the rows")
    raw = store.cells(run["run_key"])
    if not raw:
        raise InputError("run", run["run_key"], "has no finished cells yet")
    grid_names = [a["name"] for a in run["grid"]]
    names = list(dict.fromkeys(grid_names + [k for c in raw for k in c["params"]]))
    cells = [_cell_numbers(c, run, ci) for c in raw]
    time_axis = TIME_AXIS if TIME_AXIS in names else None
    group_axes = [n for n in names if n != time_axis]

    groups: dict[str, list[dict[str, Any]]] = {}
    for c in cells:
        key = repr([c.get(n) for n in group_axes])
        groups.setdefault(key, []).append(c)

    given = {a["name"]: [_canon(v) for v in a["values"]] for a in run["grid"]}

    def order(values: list[dict[str, Any]]) -> tuple:
        # numbers by value; other values (receiver names, ...) in the order of the grid
        first = values[0]
        out = []
        for n in group_axes:
            v = first.get(n)
            if isinstance(v, (int, float)) and not isinstance(v, bool):
                out.append((0, v, ""))
            elif _canon(v) in given.get(n, []):
                out.append((1, given[n].index(_canon(v)), ""))
            else:
                out.append((2, 0, str(v)))
        return tuple(out)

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
            mutual_information=finite_or_none(best["mutual_information"]),
            capacity=finite_or_none(best["capacity"]), info_rate=finite_or_none(best["info_rate"]),
            capacity_rate=finite_or_none(best["capacity_rate"]),
            **{k: best.get(k) for k in ("flag_windows", "unflagged_errors",
                                        "unflagged_error_share", "flagged_right",
                                        "flagged_right_share", "preamble_slots",
                                        "tail_slots")},
            **{k: finite_or_none(best[k]) for k in ("soft_capacity", "soft_capacity_std",
                                                    "soft_capacity_rate")},
            rate_to_soft_capacity=(finite_or_none(rate / best["soft_capacity_rate"])
                                   if best["soft_capacity_rate"] > 0 else None)))
    cell_out = [{k: (finite_or_none(v) if isinstance(v, float) else v) for k, v in c.items()}
                for c in cells]
    return Report(run, names, time_axis, target_ser, criterion, ci, t_react, rows, cell_out,
                  store.samples(run["run_key"]))
