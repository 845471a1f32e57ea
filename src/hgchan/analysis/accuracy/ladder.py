r"""Accuracy against cost: one transmission at a ladder of fidelities, and an error budget.

:func:`accuracy_ladder` sends the same message through a ladder of *rungs*:

- the reduced model of the scene at several tolerances;
- the reduced scene with one effect (or one parameter) changed at a time
  (``water = "quasi-static-storage"``, ``gap = "exact"``, finite or infinite ``m``, the other
  rate law, measurement noise, ``Q`` from the physical groups); an effect that no channel
  model can represent is listed as *not available* with the engine's reason, never dropped;
- a *matched* reduced rung (lumped storage, exact gap, physical ``Q``): the reduced model
  closest to the full one;
- the full model of the scene's physical groups at several grid sizes and tolerances.

Rungs are grouped by *physics* (the scene they simulate and the model). Errors are reported
in two separate ways, because the reduced and the full model are different physics:

- ``disc``: discretisation/tolerance error, against the finest rung of the *same physics*
  (each effect rung gets a hidden run at the finest reduced tolerance for that purpose);
- ``vs_ref``: against the reference, the finest rung of the highest-fidelity physics
  (the full model, when the scene has one). For rungs of other physics this is the model
  difference plus their own discretisation error.

Metrics, in order of preference (the first one both runs support is used, and named):

- ``w``: per-window periods of the transmission, max relative difference;
- ``c``: the receiver's upward crossing times over the whole run (same count needed), max
  difference over the reference's median period (a phase error); used between rungs of
  the same physics, and between different physics only when ``s`` is missing;
- ``s``: steady periods at each protocol level (one constant-strain run per level), max
  relative difference. Measured for every deterministic reduced rung (cheap) and for
  the finest full rung and its neighbours in grid and tolerance, so the model difference
  is defined even when the symbol windows hold no full period (the paper's full-model
  parameters: T ~ 830 against dtau = 250).

Per rung: wall time of the channel (the integration inside :func:`hgchan.link.send`;
median of repeats while cheap, a single run (the one under tracemalloc) above 0.5 s; the
whole ``send`` with encoding, receiver and decoder is ``send_time``, a near-constant
overhead of a few ms), steps, rejected steps and rhs evaluations of the integrator, peak
memory (``tracemalloc`` of the first run: Python and numpy allocations, which include the
numba kernels' arrays), symbol errors and max :math:`|\hat E - E|`.
"""

from __future__ import annotations

import math
import statistics
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from hgchan.analysis.accuracy.cost import machine_info, measure_peak
from hgchan.analysis.accuracy.metrics import (crossing_error, pareto_front, steady_error,
                                              window_error)
from hgchan.analysis.accuracy.models import (DEFAULT_RTOL, effects_text, finite_list,
                                             simulated_period)
from hgchan.analysis.accuracy.rungs import RungSpec, ladder_specs, neighbours
from hgchan.errors import HgchanError, InputError
from hgchan.numeric import finite_or_none

if TYPE_CHECKING:
    from hgchan.link import Transmission
    from hgchan.protocols import Protocol
    from hgchan.scenes import Scene

__all__ = ["TARGET_ERROR", "TARGET_SPEEDUP", "Ladder", "RungResult", "accuracy_ladder",
           "run_rung"]

#: the 1 % target of the issue
TARGET_ERROR = 0.01
TARGET_SPEEDUP = 100.0
_TIME_BUDGET = 1.0  # s of repeats per rung
_MAX_REPEATS = 5


@dataclass
class RungResult:
    """What one rung measured (errors are filled in by :func:`accuracy_ladder`)."""

    spec: RungSpec
    wall: float = math.nan
    walls: list[float] = field(default_factory=list)
    total: float = math.nan
    steps: int = 0
    rejected: int = 0
    rhs_evals: int = 0
    peak_mib: float = math.nan
    periods: np.ndarray = field(default_factory=lambda: np.empty(0))
    crossings: np.ndarray = field(default_factory=lambda: np.empty(0))
    strain_estimate: np.ndarray = field(default_factory=lambda: np.empty(0))
    sent_levels: np.ndarray = field(default_factory=lambda: np.empty(0))
    symbol_errors: int = 0
    n_symbols: int = 0
    decoded_text: str = ""
    steady: np.ndarray | None = None
    warnings: list[str] = field(default_factory=list)
    error: str | None = None
    # filled in later
    disc: float = math.nan
    disc_metric: str = ""
    vs_ref: float = math.nan
    vs_ref_metric: str = ""
    window_vs_ref: float = math.nan
    steady_vs_ref: float = math.nan
    estimate_vs_ref: float = math.nan
    pareto: bool = False
    reference: bool = False

    @property
    def available(self) -> bool:
        return self.spec.reason is None and self.error is None

    @property
    def estimate_error(self) -> float:
        est = np.asarray(self.strain_estimate, float)
        ok = np.isfinite(est)
        if not ok.any():
            return math.nan
        return float(np.max(np.abs(est[ok] - self.sent_levels[ok])))

    @property
    def erasures(self) -> int:
        return int(np.sum(~np.isfinite(np.asarray(self.strain_estimate, float))))

    def to_dict(self) -> dict[str, Any]:
        s = self.spec
        return {
            "label": s.label, "physics": s.physics, "kind": s.kind, "model": s.model,
            "effects": effects_text(s.scene) if s.scene is not None else s.effect,
            "effect": s.effect, "options": s.options, "available": self.available,
            "reason": s.reason or self.error, "reference": self.reference,
            "wall_time": finite_or_none(self.wall), "wall_times": finite_list(self.walls),
            "send_time": finite_or_none(self.total),
            "steps": self.steps, "rejected": self.rejected, "rhs_evals": self.rhs_evals,
            "peak_memory_mib": finite_or_none(self.peak_mib),
            "window_periods": finite_list(self.periods), "crossings": finite_list(self.crossings),
            "strain_estimates": finite_list(self.strain_estimate),
            "steady_periods": None if self.steady is None else finite_list(self.steady),
            "symbol_errors": self.symbol_errors, "erasures": self.erasures,
            "symbols": self.n_symbols, "decoded_text": self.decoded_text,
            "estimate_error": finite_or_none(self.estimate_error),
            "estimate_vs_ref": finite_or_none(self.estimate_vs_ref),
            "disc_error": finite_or_none(self.disc), "disc_metric": self.disc_metric,
            "error_vs_ref": finite_or_none(self.vs_ref), "vs_ref_metric": self.vs_ref_metric,
            "window_error_vs_ref": finite_or_none(self.window_vs_ref),
            "steady_error_vs_ref": finite_or_none(self.steady_vs_ref),
            "pareto": self.pareto, "warnings": self.warnings,
        }


def _send(text: str, spec: RungSpec, protocol: Protocol, decoder: str,
          settle_periods: int = 1) -> Transmission:
    from hgchan.link import send

    return send(text, spec.scene, protocol, decoder=decoder, model=spec.model,
                settle_periods=settle_periods, **spec.options)


def run_rung(spec: RungSpec, text: str, protocol: Protocol, decoder: str = "formula", *,
             time_budget: float = _TIME_BUDGET, max_repeats: int = _MAX_REPEATS,
             memory: bool = True) -> RungResult:
    """Send ``text`` through one rung: timings (median of repeats while cheap), counters,
    peak memory (a separate run), periods, crossings, decode and steady periods."""
    res = RungResult(spec)
    if spec.reason is not None:
        return res
    try:
        # first run under tracemalloc (peak memory; it also warms the rung up); cheap rungs
        # are then timed again without it, expensive ones (> half the budget) keep it
        t0 = time.perf_counter()
        if memory:
            tx, res.peak_mib = measure_peak(lambda: _send(text, spec, protocol, decoder))
        else:
            tx = _send(text, spec, protocol, decoder)
        first = time.perf_counter() - t0
        walls = [float(tx.timings.get("channel", first))]
        totals = [first]
        if first <= time_budget / 2:
            walls, totals = [], []
            while True:
                t0 = time.perf_counter()
                tx = _send(text, spec, protocol, decoder)
                totals.append(time.perf_counter() - t0)
                walls.append(float(tx.timings.get("channel", totals[-1])))
                if len(walls) >= max_repeats or sum(totals) + totals[-1] > time_budget:
                    break
        if spec.steady:
            res.steady = np.array([simulated_period(spec.scene, float(e), model=spec.model,
                                                 **spec.options) for e in protocol.levels])
    except HgchanError as exc:
        res.error = str(exc)
        return res
    assert tx is not None
    res.walls = walls
    res.wall = statistics.median(walls)
    res.total = statistics.median(totals)
    st = tx.trace.stats
    res.steps, res.rejected = int(st.get("steps", 0)), int(st.get("rejected", 0))
    res.rhs_evals = int(st.get("rhs_evals", 0))
    pre = tx.schedule.preamble
    res.periods = np.asarray(tx.window_periods.periods[pre:], float)
    res.crossings = np.asarray(tx.window_periods.crossings, float)
    res.strain_estimate = np.asarray(tx.decoded.strain, float)
    res.sent_levels = np.asarray(protocol.levels, float)[tx.sent_symbols]
    res.symbol_errors, res.n_symbols = tx.symbol_errors, len(tx.sent_symbols)
    res.decoded_text = tx.decoded_text
    res.warnings = list(tx.warnings)
    return res


def _warm_up(scene: Scene, model: str, options: dict[str, Any]) -> float:
    """Load (or compile) a model's numba kernels once, outside every timing."""
    from hgchan.channel import channel_for
    from hgchan.transmitter import StrainSchedule

    t0 = time.perf_counter()
    try:
        channel_for(scene, model, **options).transmit(StrainSchedule.constant(0.0, 5.0))
    except HgchanError:
        pass
    return time.perf_counter() - t0


@dataclass
class Ladder:
    """Result of :func:`accuracy_ladder`."""

    scene: Scene
    protocol: Protocol
    text: str
    decoder: str
    rungs: list[RungResult]
    hidden: list[RungResult]
    reference: int
    second: int | None
    convergence: dict[str, Any]
    target: dict[str, Any]
    notes: list[str]
    warm_up: dict[str, float]
    machine: dict[str, Any]

    @property
    def shown(self) -> list[RungResult]:
        return self.rungs

    @property
    def not_available(self) -> list[RungResult]:
        return [r for r in self.rungs if not r.available]

    def to_dict(self) -> dict[str, Any]:
        ref = self.rungs[self.reference]
        return {
            "scene": self.scene.name, "protocol": self.protocol.name, "text": self.text,
            "decoder": self.decoder, "levels": list(self.protocol.levels),
            "dtau": self.protocol.dtau,
            "reference": {"index": self.reference, "physics": ref.spec.physics,
                          "label": ref.spec.label},
            "reference_convergence": self.convergence,
            "rungs": [r.to_dict() for r in self.rungs],
            "not_available": [{"effect": r.spec.effect or r.spec.physics,
                               "reason": r.spec.reason or r.error}
                              for r in self.not_available],
            "pareto": [i for i, r in enumerate(self.rungs) if r.pareto],
            "target": self.target, "notes": self.notes, "warm_up": self.warm_up,
            "machine": self.machine,
        }


def _compare(r: RungResult, ref: RungResult, *, same_physics: bool) -> tuple[float, str]:
    """Error of ``r`` against ``ref`` with the first metric both support (module doc)."""
    w, n = window_error(r.periods, ref.periods)
    if n and n >= max(1, int(np.sum(np.isfinite(ref.periods))) // 2):
        return w, "w"
    c = crossing_error(r.crossings, ref.crossings)
    if math.isfinite(c) and (same_physics or r.steady is None or ref.steady is None):
        return c, "c"
    s = steady_error(r.steady, ref.steady)
    if math.isfinite(s):
        return s, "s"
    if math.isfinite(c):
        return c, "c"
    return math.nan, ""


def accuracy_ladder(scene: Scene, protocol: Protocol, text: str = "PRR", *,
                    decoder: str = "formula", quick: bool = False, full: bool = True,
                    progress: Any = None) -> Ladder:
    """Send ``text`` at a ladder of fidelities and compare (module docstring).

    Args:
        scene, protocol, text, decoder: the transmission.
        quick: fewer rungs (3 tolerances, 3 grids) and no full-model effect rungs.
        full: include the full-model rungs.
        progress: ``callback(done, total, label)`` after each rung.
    """
    protocol.encode(text)  # bad text fails before any simulation
    specs = ladder_specs(scene, quick=quick, full=full)
    warm: dict[str, float] = {}
    for spec in specs:
        if spec.reason is None and spec.model not in warm:
            warm[spec.model] = _warm_up(spec.scene, spec.model, spec.options)
    results: list[RungResult] = []
    for k, spec in enumerate(specs):
        results.append(run_rung(spec, text, protocol, decoder, memory=not spec.hidden,
                                time_budget=0.0 if spec.hidden else _TIME_BUDGET))
        if progress is not None:
            progress(k + 1, len(specs), f"{spec.physics} {spec.label}")
    shown = [r for r in results if not r.spec.hidden]
    hidden = [r for r in results if r.spec.hidden]

    # the finest rung of each physics is that physics' own reference
    by_physics: dict[str, list[RungResult]] = {}
    for r in results:
        if r.available:
            by_physics.setdefault(r.spec.physics, []).append(r)
    finest = {p: max(rs, key=lambda r: r.spec.fineness) for p, rs in by_physics.items()}

    # the reference: the finest rung of the full physics (highest fidelity), else reduced
    def rank(r: RungResult) -> tuple[int, int, tuple[int, float]]:
        return (r.spec.model == "full", r.spec.kind in ("grid", "tolerance"), r.spec.fineness)

    avail = [r for r in shown if r.available]
    if not avail:
        raise InputError("scene", scene.name, "no rung of the ladder could run")
    ref = max(avail, key=rank)
    ref.reference = True
    ref_i = shown.index(ref)
    _, by_grid, by_tol = neighbours([r for r in shown if r.available
                                     and r.spec.physics == ref.spec.physics])

    for r in shown:
        if not r.available:
            continue
        fam_ref = finest[r.spec.physics]
        if fam_ref is not r:
            r.disc, r.disc_metric = _compare(r, fam_ref, same_physics=True)
        same = r.spec.physics == ref.spec.physics
        if r is not ref:
            r.vs_ref, r.vs_ref_metric = _compare(r, ref, same_physics=same)
        r.window_vs_ref = window_error(r.periods, ref.periods)[0]
        r.steady_vs_ref = steady_error(r.steady, ref.steady)
        est, est_ref = np.asarray(r.strain_estimate, float), np.asarray(ref.strain_estimate,
                                                                          float)
        if est.shape == est_ref.shape and np.any(np.isfinite(est) & np.isfinite(est_ref)):
            ok = np.isfinite(est) & np.isfinite(est_ref)
            r.estimate_vs_ref = float(np.max(np.abs(est[ok] - est_ref[ok])))

    # the reference's own convergence: against its neighbours in grid and in tolerance
    convergence: dict[str, Any] = {"reference": f"{ref.spec.physics}, {ref.spec.label}"}
    second = None
    for what, other in (("grid", by_grid), ("tolerance", by_tol)):
        if other is None:
            continue
        conv, metric = _compare(other, ref, same_physics=True)
        convergence[what] = {
            "rung": other.spec.label, "error": finite_or_none(conv), "metric": metric,
            "window": finite_or_none(window_error(other.periods, ref.periods)[0]),
            "crossings": finite_or_none(crossing_error(other.crossings, ref.crossings)),
            "steady": finite_or_none(steady_error(other.steady, ref.steady))}
        if math.isfinite(conv) and (second is None or conv > convergence.get("error", -1)):
            second = other
            convergence.update({"second": f"{other.spec.physics}, {other.spec.label}",
                                "error": conv, "metric": metric})

    # Pareto front over (wall time, error vs reference) of the rungs other than the
    # reference (whose error is only bounded by its convergence estimate)
    times = [r.wall if r.available and r is not ref else math.nan for r in shown]
    errs = [r.vs_ref if r.available else math.nan for r in shown]
    for i in pareto_front(times, errs):
        shown[i].pareto = True

    notes, target = _verdict(scene, protocol, shown, ref, second)
    return Ladder(scene, protocol, text, decoder, shown, hidden, ref_i,
                  shown.index(second) if second is not None else None, convergence,
                  target, notes, warm, machine_info())


def _verdict(scene: Scene, protocol: Protocol, shown: list[RungResult], ref: RungResult,
             second: RungResult | None) -> tuple[list[str], dict[str, Any]]:
    notes: list[str] = []
    target: dict[str, Any] = {"error": TARGET_ERROR, "speedup": TARGET_SPEEDUP}
    if ref.spec.model == "full" and scene.is_reduced:
        notes.append(
            "The full-model rungs simulate the scene's physical groups (Da, delta, ell; "
            f"Q = ell/(delta Da) = {scene.physical_coupling:g}) with the full effects on: "
            "different physics from the reduced rungs, which converge to their own limit, "
            "not to the full model. 'disc' is each physics' discretisation error against "
            "its own finest rung; 'vs ref' adds the model difference.")
    if not np.any(np.isfinite(ref.periods)):
        steady = ref.steady
        what = (f"steady T = {', '.join(f'{x:.4g}' for x in steady)} at E = "
                f"{', '.join(f'{e:g}' for e in protocol.levels)}"
                if steady is not None else "no period")
        notes.append(f"No symbol window of the reference holds a full period ({what}; "
                     f"dtau = {protocol.dtau:g}): the message does not decode there, and "
                     "errors against it use the receiver's crossing times (same physics) "
                     "or the steady periods per level (other physics).")
    reduced = [r for r in shown if r.available and r.spec.model == "reduced"]
    within = [r for r in reduced if math.isfinite(r.vs_ref) and r.vs_ref <= TARGET_ERROR]
    full_ok = [r for r in shown if r.available and r.spec.physics == ref.spec.physics
               and (r is ref or (math.isfinite(r.vs_ref) and r.vs_ref <= TARGET_ERROR))]
    cheapest_full = min(full_ok, key=lambda r: r.wall) if full_ok else ref
    target["reference_wall"] = finite_or_none(ref.wall)
    target["cheapest_reference_physics_within"] = (
        f"{cheapest_full.spec.physics}, {cheapest_full.spec.label}")
    target["cheapest_reference_physics_wall"] = finite_or_none(cheapest_full.wall)
    if ref.spec.model != "full":
        target["met"] = None
        notes.append("No full-model rung: the target (a reduced rung within 1 % of the full "
                     "model's finest rung) cannot be checked.")
        return notes, target
    if within:
        best = min(within, key=lambda r: r.wall)
        speed = ref.wall / best.wall
        speed_eq = cheapest_full.wall / best.wall
        target.update({"met": bool(speed >= TARGET_SPEEDUP), "rung": best.spec.physics
                       + ", " + best.spec.label, "rung_error": best.vs_ref,
                       "speedup_vs_finest": speed, "speedup_vs_equal_accuracy": speed_eq})
        notes.append(
            f"Target: the cheapest reduced rung within {TARGET_ERROR:.0%} of the reference is "
            f"'{best.spec.physics}, {best.spec.label}' ({best.vs_ref:.2g} {best.vs_ref_metric}"
            f"), {speed:.0f}x faster than the finest full rung and {speed_eq:.0f}x faster "
            f"than the cheapest full rung within {TARGET_ERROR:.0%} "
            f"({cheapest_full.spec.label}): "
            + ("met." if speed >= TARGET_SPEEDUP else f"NOT met (< {TARGET_SPEEDUP:.0f}x)."))
    else:
        finite = [r for r in reduced if math.isfinite(r.vs_ref)]
        target["met"] = False
        if finite:
            best = min(finite, key=lambda r: r.vs_ref)
            target.update({"rung": best.spec.physics + ", " + best.spec.label,
                           "rung_error": best.vs_ref})
            line = (f"Target: NO reduced rung comes within {TARGET_ERROR:.0%} of the full "
                    f"model's finest rung. The closest is '{best.spec.physics}, "
                    f"{best.spec.label}' at {best.vs_ref:.2%} ({best.vs_ref_metric}), "
                    f"{ref.wall / best.wall:.0f}x faster.")
            tols = [r for r in reduced if r.spec.kind == "tolerance"]
            base = min(tols, key=lambda r: abs(math.log(r.spec.rtol / DEFAULT_RTOL)),
                       default=None)
            if base is not None and base.steady is not None and ref.steady is not None:
                ratio = np.asarray(ref.steady) / np.asarray(base.steady)
                line += (f" The scene's reduced model differs by a factor "
                         f"{np.nanmin(ratio):.3g}-{np.nanmax(ratio):.3g} in period "
                         f"(T_full/T_reduced per level)")
                store = next((r for r in reduced if r.spec.effect ==
                              "water=quasi-static-storage"), None)
                if store is not None and math.isfinite(store.vs_ref):
                    line += (f"; lumping the gap's storage brings it to "
                             f"{store.vs_ref:.2%} ({store.vs_ref_metric})")
                line += "."
            notes.append(line)
        else:
            notes.append("Target: no reduced rung could be compared with the reference.")
    return notes, target
