r"""The error budget of one scene (``hgchan error-budget``).

:func:`error_budget` splits the decode error of a scene into formula error, model error
(reduced against full, with and without lumped storage), discretisation/tolerance error and
transients (the receiver's ``settle_periods`` 0, 1, 2).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from hgchan.analysis.accuracy.models import (DEFAULT_RTOL, finite_list, full_counterpart,
                                             options_label, reduced_counterpart,
                                             simulated_period, solver_options)
from hgchan.errors import InputError
from hgchan.numeric import finite_or_none

if TYPE_CHECKING:
    from hgchan.protocols import Protocol
    from hgchan.scenes import Scene

__all__ = ["Budget", "BudgetRow", "error_budget", "formula_weighting"]

def formula_weighting(decoder: str) -> str:
    """The storage weighting of the strong-coupling formula a decoder inverts (``"paper"``
    for a decoder that inverts none).

    >>> formula_weighting("formula-storage"), formula_weighting("calibrated")
    ('storage', 'paper')
    """
    return {"formula": "paper", "formula-volume": "volume",
            "formula-storage": "storage"}.get(decoder, "paper")


@dataclass
class BudgetRow:
    """One component of the error budget, per protocol level.

    ``rel``: relative period error; ``strain``: the strain error it is worth,
    :math:`|\\Delta T|/|dT/dE|` (see :func:`error_budget`).
    """

    component: str
    group: str
    rel: np.ndarray
    strain: np.ndarray
    note: str = ""

    def to_dict(self) -> dict[str, Any]:
        return {"component": self.component, "group": self.group, "relative": finite_list(self.rel),
                "strain": finite_list(self.strain), "note": self.note}


@dataclass
class Budget:
    scene: Scene
    protocol: Protocol
    decoder: str
    rows: list[BudgetRow]
    periods: dict[str, list[float | None]]
    notes: list[str]
    wall: float

    def row(self, component: str) -> BudgetRow:
        return next(r for r in self.rows if r.component == component)

    def to_dict(self) -> dict[str, Any]:
        return {"scene": self.scene.name, "protocol": self.protocol.name,
                "decoder": self.decoder, "levels": list(self.protocol.levels),
                "half_spacing": finite_or_none(self.half_spacing),
                "rows": [r.to_dict() for r in self.rows], "steady_periods": self.periods,
                "notes": self.notes, "wall_time": self.wall}

    @property
    def half_spacing(self) -> float:
        lv = np.asarray(self.protocol.levels, float)
        return float(np.min(np.diff(lv)) / 2) if lv.size > 1 else math.nan


def _slope(levels: np.ndarray, T: np.ndarray) -> np.ndarray:
    """dT/dE of a period curve sampled at the levels (nan with fewer than two levels)."""
    if levels.size < 2 or not np.all(np.isfinite(T)):
        return np.full(levels.size, np.nan)
    return np.gradient(np.asarray(T, float), levels)


def error_budget(scene: Scene, protocol: Protocol, text: str = "PRR", *,
                 decoder: str = "formula", quick: bool = False) -> Budget:
    """Split the decode error on ``scene`` into its parts (module docstring).

    The scene's own model (the cheapest that represents it) is the *simulated* model. Per
    protocol level, as the relative period error and as the strain error it is worth,
    :math:`|\\Delta T| / |dT/dE|` (linearised; the slope of the curve the decoder inverts
    for the formula, of the reference model's simulated :math:`T(E)` otherwise):

    - formula: the strong-coupling formula (paper and volume weighting against the
      simulated model, storage weighting against the full model, which it describes);
    - model: the reduced model, without and with lumped storage, against the full model at
      a fine grid;
    - discretisation/tolerance: the simulated model's default settings against fine ones;
    - transient: every period the receiver uses in the transmission with
      ``settle_periods`` 0, 1, 2 against the steady period of its level.
    """
    from hgchan.channel import channel_for
    from hgchan.decoder import FormulaDecoder
    from hgchan.link import send

    t_start = time.perf_counter()
    protocol.encode(text)
    levels = np.asarray(protocol.levels, float)
    own = channel_for(scene).name
    weighting = formula_weighting(decoder)
    full_cells, full_rtol = ((32, 1e-5) if quick else (64, 1e-6))
    own_default = solver_options(DEFAULT_RTOL, **({"cells": 24} if own == "full" else {}))
    own_fine = (solver_options(full_rtol, cells=full_cells) if own == "full"
                else solver_options(1e-7 if quick else 1e-9))

    def steady(sc: Scene, opts: dict[str, Any], model: str | None = None) -> np.ndarray:
        return np.array([simulated_period(sc, float(e), model=model, **opts) for e in levels])

    T_fine = steady(scene, own_fine)
    T_default = steady(scene, own_default)
    reduced = reduced_counterpart(scene)
    fscene = full_counterpart(scene)
    T_full = (T_fine if own == "full"
              else steady(fscene, solver_options(full_rtol, cells=full_cells), "full"))
    T_red = T_fine if own == "reduced" else steady(reduced, solver_options(1e-9))
    storage = reduced.replace(water="quasi-static-storage")
    T_store = steady(storage, solver_options(1e-9))
    slope_own, slope_full = _slope(levels, T_fine), _slope(levels, T_full)

    def rel(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return np.abs(np.asarray(a) / np.asarray(b) - 1.0)

    def dE(a: np.ndarray, b: np.ndarray, slope: np.ndarray) -> np.ndarray:
        return np.abs(np.asarray(a) - np.asarray(b)) / np.abs(slope)

    rows: list[BudgetRow] = []
    for w in ("paper", "volume", "storage"):
        against, label = (T_full, "full") if w == "storage" else (T_fine, own)
        try:
            dec_w = FormulaDecoder(scene, protocol, w)  # type: ignore[arg-type]
            T_f = np.array([dec_w.period_of_strain(float(e)) for e in levels])
            h = 1e-4
            slope = np.array([(dec_w.period_of_strain(min(e + h, 0.99))
                               - dec_w.period_of_strain(max(e - h, 0.0)))
                              / (min(e + h, 0.99) - max(e - h, 0.0)) for e in levels])
        except InputError as exc:
            rows.append(BudgetRow(f"formula ({w})", "formula", np.full(levels.size, np.nan),
                                  np.full(levels.size, np.nan), f"not applicable: {exc}"))
            continue
        rows.append(BudgetRow(
            f"formula ({w})", "formula", rel(T_f, against), dE(T_f, against, slope),
            f"strong-coupling formula vs simulated {label} (fine)"
            + (" [the decoder's]" if w == weighting and decoder != "calibrated" else "")))
    rows.append(BudgetRow("model: reduced vs full", "model", rel(T_red, T_full),
                          dE(T_red, T_full, slope_full),
                          f"reduced ({'scene' if own == 'reduced' else 'counterpart'}, "
                          f"Q = {reduced.coupling:g}) vs full, {full_cells} cells "
                          f"rtol {full_rtol:g}"))
    rows.append(BudgetRow("model: reduced + storage vs full", "model", rel(T_store, T_full),
                          dE(T_store, T_full, slope_full),
                          "reduced with water = quasi-static-storage vs full"))
    rows.append(BudgetRow("discretisation / tolerance", "discretisation",
                          rel(T_default, T_fine), dE(T_default, T_fine, slope_own),
                          f"{own} default ({options_label(own_default)}) vs fine "
                          f"({options_label(own_fine)})"))
    for settle in (0, 1, 2):
        tx = send(text, scene, protocol, decoder=decoder, settle_periods=settle,
                  **own_default)
        sym = np.asarray(tx.schedule.symbols, int)
        r = np.full(levels.size, np.nan)
        skipped: list[float] = []
        missing = 0
        for wp, d in zip(tx.window_periods, sym):  # preamble windows too: level known
            if not wp.used.size:
                missing += 1
                continue
            dev = float(np.max(np.abs(wp.used / T_default[d] - 1)))
            r[d] = dev if not np.isfinite(r[d]) else max(r[d], dev)
            if wp.crossings.size:
                skipped.append(float(wp.crossings[min(settle, wp.crossings.size - 1)]
                                     - wp.start))
        note = (f"skips {settle} period(s) after each switch (the first used period starts "
                f"{np.mean(skipped) if skipped else math.nan:.3g} tau after it, mean); "
                f"{tx.symbol_errors} symbol errors")
        if missing:
            note += f"; {missing} window(s) without a usable period"
        rows.append(BudgetRow(f"transient, settle_periods={settle}", "transient", r,
                              r * np.abs(T_default / slope_own), note))

    notes = [f"simulated model: {own} (scene {scene.name}); decoder {decoder} (formula "
             f"weighting {weighting}). Strain errors are |dT|/|dT/dE| (linearised), with the "
             "slope of the formula (formula rows) or of the reference model's simulated "
             "T(E); compare with half the level spacing, "
             f"{np.min(np.diff(levels)) / 2 if levels.size > 1 else 0:g}."]
    if decoder == "calibrated":
        notes.append("The calibrated decoder inverts no formula: it learns each level's "
                     "period from the preamble, so the formula rows do not apply to it and "
                     "its bias is the transient and discretisation error of the preamble.")
    if own == "reduced":
        notes.append("The model error is the reduced scene against the full model of its "
                     f"physical groups (Q = {scene.physical_coupling:g}): different physics, "
                     "reported apart from the in-model errors.")
    trans = [r for r in rows if r.group == "transient"]
    worst = max((float(np.nanmax(r.rel)) for r in trans if np.any(np.isfinite(r.rel))),
                default=math.nan)
    if math.isfinite(worst) and worst < 1e-6:
        notes.append(f"Transients are negligible (at most {worst:.2g} even with "
                     "settle_periods = 0): the relaxation oscillation resets at each threshold "
                     "switch, so the first full period after a strain step (from one width "
                     "jump to the next) already has the new level's period.")
    periods = {"simulated (fine)": finite_list(T_fine),
               "simulated (default)": finite_list(T_default),
               "reduced": finite_list(T_red), "reduced + storage": finite_list(T_store),
               f"full ({full_cells} cells, rtol {full_rtol:g})": finite_list(T_full)}
    return Budget(scene, protocol, decoder, rows, periods, notes,
                  time.perf_counter() - t_start)
