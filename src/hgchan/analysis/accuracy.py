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

:func:`error_budget` splits the decode error of a scene into formula error, model error
(reduced against full, with and without lumped storage), discretisation/tolerance error and
transients (the receiver's ``settle_periods`` 0, 1, 2).
"""

from __future__ import annotations

import math
import os
import platform
import statistics
import time
import tracemalloc
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from hgchan.errors import HgchanError, InputError

if TYPE_CHECKING:
    from hgchan.link import Transmission
    from hgchan.protocols import Protocol
    from hgchan.scenes import Scene

#: tolerances of the reduced-model ladder (atol = ATOL_FACTOR * rtol, as the CLI)
REDUCED_RTOLS = (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-9)
REDUCED_RTOLS_QUICK = (1e-3, 1e-5, 1e-7)
DEFAULT_RTOL = 1e-5
ATOL_FACTOR = 1e-3
#: full-model rungs (cells per subdomain, rtol); the last one is the finest
FULL_RUNGS = ((8, 1e-5), (16, 1e-5), (32, 1e-3), (32, 1e-4), (32, 1e-5), (64, 1e-5),
              (32, 1e-6), (64, 1e-6))
FULL_RUNGS_QUICK = ((8, 1e-5), (16, 1e-5), (32, 1e-5))
#: the reduced model's fields (DESIGN.md §3): the reduced counterpart of a full scene
REDUCED_EFFECTS = dict(gel_interior="well-mixed", swelling="instant", water="quasi-static",
                       advection=False, catalyst_in_water=False)
FULL_EFFECTS = dict(gel_interior="resolved", swelling="poroelastic", water="diffusive",
                    advection=True)
#: the 1 % target of the issue
TARGET_ERROR = 0.01
TARGET_SPEEDUP = 100.0
_TIME_BUDGET = 1.0  # s of repeats per rung
_MAX_REPEATS = 5


# --------------------------------------------------------------------------- helpers

def _num(x: Any) -> float | None:
    try:
        x = float(x)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def _nums(xs: Any) -> list[float | None]:
    return [_num(x) for x in np.ravel(np.asarray(xs, dtype=float))]


def machine_info() -> dict[str, Any]:
    """Where a measurement ran: date, platform, CPU, cores, load, library versions."""
    import numba
    import scipy

    cpu = platform.processor() or ""
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        load = [round(x, 2) for x in os.getloadavg()]
    except OSError:
        load = []
    from hgchan import __version__

    return {"date": time.strftime("%Y-%m-%d %H:%M:%S %z"), "platform": platform.platform(),
            "python": platform.python_version(), "cpu": cpu, "nproc": os.cpu_count(),
            "loadavg": load, "numpy": np.__version__, "scipy": scipy.__version__,
            "numba": numba.__version__, "hgchan": __version__}


def reduced_counterpart(scene: Scene) -> Scene:
    """The scene with the reduced model's effects (a reduced scene is returned unchanged)."""
    if scene.is_reduced:
        return scene
    changes: dict[str, Any] = dict(REDUCED_EFFECTS)
    if scene.gel_interior == "resolved" and scene.water == "diffusive":
        changes["Q"] = None  # the physical groups give Q
    return scene.replace(**changes)


def full_counterpart(scene: Scene) -> Scene:
    """The scene's physical groups with the full model's effects switched on."""
    if scene.gel_interior == "resolved":
        return scene
    return scene.replace(Q=None, **FULL_EFFECTS)


def effects_text(scene: Scene) -> str:
    """Effects that differ from the paper's reduced model, ``"none"`` for that model."""
    from hgchan.scenes import Scene as _Scene

    base = _Scene()
    keys = ("gel_interior", "swelling", "water", "catalyst_in_water", "advection", "gap",
            "rate_law", "measurement_noise", "chemical_noise")
    out = []
    for key in keys:
        value = getattr(scene, key)
        if value != getattr(base, key):
            if isinstance(value, bool):
                out.append(key if value else f"no {key}")
            else:
                out.append(f"{key}={value}")
    return ", ".join(out) or "none (paper's reduced model)"


def estimated_period(scene: Scene, strain: float) -> float:
    """A rough period (for run lengths): storage weighting where the gap stores species."""
    from hgchan.physics.periods import single_oscillator_period, strong_coupling_period

    stores = scene.gel_interior == "resolved" or scene.water == "quasi-static-storage"
    try:
        return strong_coupling_period(
            strain, A=scene.A, B=scene.B, Y_star=scene.Y_star, Phi_inf=scene.Phi_inf,
            m=scene.m, weighting="storage" if stores else "volume", kappa1=scene.kappa1,
            kappa2=scene.kappa2, rate_law=scene.rate_law, ell=scene.ell)
    except InputError:
        return single_oscillator_period(scene.A, scene.B, min(scene.kappa1, scene.kappa2))


def steady_period(scene: Scene, strain: float, *, model: str | None = None,
                  periods: int = 3, **options: Any) -> float:
    """Steady period of the receiver's width at one strain (nan if it does not oscillate).

    Runs ``periods + 1.5`` estimated periods from the scene's initial state, drops the first
    period after the first upward crossing and returns the median of the rest; the run is
    doubled (twice at most) while fewer than two periods are seen.
    """
    from hgchan.channel import channel_for
    from hgchan.receiver import find_upward_crossings
    from hgchan.transmitter import StrainSchedule

    duration = 1.15 * (periods + 1.5) * estimated_period(scene, strain)
    for _ in range(3):
        trace = channel_for(scene, model, **options).transmit(
            StrainSchedule.constant(strain, duration))
        c = find_upward_crossings(trace.t, trace.receiver_width)
        p = np.diff(c)[1:]
        if p.size >= 1 and (p.size >= 2 or _ == 2):
            return float(np.median(p))
        duration *= 2.0
    return math.nan


def window_error(p: np.ndarray, ref: np.ndarray) -> tuple[float, int]:
    """Max relative difference of per-window periods where both are finite; count compared."""
    p, ref = np.asarray(p, float), np.asarray(ref, float)
    if p.shape != ref.shape:
        return math.nan, 0
    ok = np.isfinite(p) & np.isfinite(ref)
    if not ok.any():
        return math.nan, 0
    return float(np.max(np.abs(p[ok] / ref[ok] - 1.0))), int(ok.sum())


def crossing_error(c: np.ndarray, ref: np.ndarray) -> float:
    """Max difference of upward crossing times over the reference's median period (nan if
    the counts differ or the reference has fewer than two crossings)."""
    c, ref = np.asarray(c, float), np.asarray(ref, float)
    if c.size != ref.size or ref.size < 2:
        return math.nan
    return float(np.max(np.abs(c - ref)) / np.median(np.diff(ref)))


def pareto_front(times: list[float], errors: list[float]) -> list[int]:
    """Indices of the points no other point beats in both time and error (finite only)."""
    pts = [(t, e, i) for i, (t, e) in enumerate(zip(times, errors))
           if t is not None and e is not None and math.isfinite(t) and math.isfinite(e)]
    front = []
    for t, e, i in pts:
        dominated = any((t2 <= t and e2 <= e) and (t2 < t or e2 < e) for t2, e2, _ in pts)
        if not dominated:
            front.append(i)
    return sorted(front, key=lambda i: times[i])


# --------------------------------------------------------------------------- rungs

@dataclass
class RungSpec:
    """One rung to run: a scene, a model and its options.

    Attributes:
        label: short name shown in the table (settings, e.g. ``rtol 1e-05``).
        physics: the physics the rung simulates (rungs with the same physics differ only
            in discretisation); its finest rung is the physics' own reference.
        kind: ``tolerance``, ``grid``, ``effect``, ``parameter``, ``matched``.
        reason: why the rung is not available (then nothing is run).
        steady: also measure the steady period at each protocol level.
        hidden: run only as the physics' reference, not shown as a rung.
    """

    label: str
    physics: str
    kind: str
    scene: Scene | None
    model: str | None = None
    options: dict[str, Any] = field(default_factory=dict)
    reason: str | None = None
    steady: bool = False
    hidden: bool = False
    effect: str = ""

    @property
    def rtol(self) -> float:
        return float(self.options.get("rtol", DEFAULT_RTOL))

    @property
    def cells(self) -> int:
        return int(self.options.get("cells", 0))

    @property
    def fineness(self) -> tuple[int, float]:
        return (self.cells, -self.rtol)


def neighbours(specs: list[Any]) -> tuple[Any, Any, Any]:
    """``(finest, grid, tolerance)`` of rungs of one physics (:class:`RungSpec` or objects
    with a ``spec``): the finest one, the rung at half its cells and the same tolerance,
    and the rung at the same cells and the next looser tolerance (None where missing)."""
    def sp(x: Any) -> RungSpec:
        return x.spec if hasattr(x, "spec") else x

    if not specs:
        return None, None, None
    finest = max(specs, key=lambda x: sp(x).fineness)
    f = sp(finest)
    grid = [x for x in specs if sp(x).rtol == f.rtol and sp(x).cells < f.cells]
    tol = [x for x in specs if sp(x).cells == f.cells and sp(x).rtol > f.rtol]
    return (finest, max(grid, key=lambda x: sp(x).cells) if grid else None,
            min(tol, key=lambda x: sp(x).rtol) if tol else None)


def _opts(rtol: float, **extra: Any) -> dict[str, Any]:
    return {"rtol": rtol, "atol": rtol * ATOL_FACTOR, **extra}


def _effect_changes(reduced: Scene) -> list[tuple[str, str, dict[str, Any]]]:
    """``(kind, what, changes)``: one effect (or parameter) switched at a time."""
    out: list[tuple[str, str, dict[str, Any]]] = []
    if reduced.water == "quasi-static":
        out.append(("effect", "water=quasi-static-storage", {"water": "quasi-static-storage"}))
    out.append(("effect", "gap=" + ("exact" if reduced.gap == "ell" else "ell"),
                {"gap": "exact" if reduced.gap == "ell" else "ell"}))
    if math.isinf(reduced.m):
        out.append(("effect", "m=100 (finite stiffness)", {"m": 100.0}))
    else:
        out.append(("effect", "m=inf (stiff gels)", {"m": math.inf}))
    other = "constant" if reduced.rate_law == "linear" else "linear"
    out.append(("effect", f"rate_law={other}", {"rate_law": other}))
    if reduced.measurement_noise == 0:
        out.append(("effect", "measurement_noise=0.01", {"measurement_noise": 0.01}))
    # effects the reduced model has no term for: listed with the engine's reason
    out.append(("effect", "swelling=lumped", {"swelling": "lumped"}))
    out.append(("effect", "catalyst_in_water", {"catalyst_in_water": True}))
    out.append(("effect", "advection", {"advection": True}))
    out.append(("effect", "chemical_noise=0.01", {"chemical_noise": 0.01}))
    out.append(("effect", "gel_interior=resolved", {"gel_interior": "resolved"}))
    out.append(("effect", "swelling=poroelastic", {"swelling": "poroelastic"}))
    out.append(("effect", "water=diffusive", {"water": "diffusive"}))
    if reduced.Q is not None and not math.isclose(reduced.Q, reduced.physical_coupling):
        out.append(("parameter", f"Q=ell/(delta Da)={reduced.physical_coupling:g}",
                    {"Q": None}))
    return out


def _availability(scene_changes: dict[str, Any], base: Scene) -> tuple[Scene | None, str | None,
                                                                         str | None]:
    """The changed scene and the model that runs it, or the reason none can."""
    from pydantic import ValidationError

    from hgchan.channel import channel_for

    try:
        scene = base.replace(**scene_changes)
    except ValidationError as exc:
        msg = "; ".join(str(e.get("msg", "")).removeprefix("Value error, ")
                        for e in exc.errors())
        return None, None, f"invalid alone: {msg}"
    try:
        model = channel_for(scene).name
    except InputError as exc:
        return scene, None, exc.message
    return scene, model, None


def ladder_specs(scene: Scene, *, quick: bool = False, full: bool = True) -> list[RungSpec]:
    """The rungs of :func:`accuracy_ladder` for a scene (module docstring)."""
    reduced = reduced_counterpart(scene)
    fine_rtol = (REDUCED_RTOLS_QUICK if quick else REDUCED_RTOLS)[-1]
    specs: list[RungSpec] = []
    base_physics = "reduced (scene)" if scene.is_reduced else "reduced counterpart"
    for rtol in (REDUCED_RTOLS_QUICK if quick else REDUCED_RTOLS):
        specs.append(RungSpec(f"rtol {rtol:.0e}", base_physics, "tolerance", reduced,
                              "reduced", _opts(rtol), steady=True))
    for kind, what, changes in _effect_changes(reduced):
        sc, model, reason = _availability(changes, reduced)
        physics = f"+ {what}"
        if reason is not None:
            specs.append(RungSpec("-", physics, kind, sc, None, reason=reason, effect=what))
            continue
        # a stochastic integrator's step is bounded by its noise step, not the tolerance:
        # no tolerance ladder and no steady runs (cost and decoding only)
        stochastic = sc is not None and sc.chemical_noise > 0
        specs.append(RungSpec(f"rtol {DEFAULT_RTOL:.0e}", physics, kind, sc, model,
                              _opts(DEFAULT_RTOL), steady=not stochastic, effect=what))
        if not stochastic:
            specs.append(RungSpec(f"rtol {fine_rtol:.0e}", physics, kind, sc, model,
                                  _opts(fine_rtol), hidden=True, effect=what))
    matched = reduced.replace(water="quasi-static-storage", gap="exact", Q=None)
    what = "storage, exact gap, physical Q"
    specs.append(RungSpec(f"rtol {DEFAULT_RTOL:.0e}", f"matched: {what}", "matched", matched,
                          "reduced", _opts(DEFAULT_RTOL), steady=True, effect=what))
    specs.append(RungSpec(f"rtol {fine_rtol:.0e}", f"matched: {what}", "matched", matched,
                          "reduced", _opts(fine_rtol), hidden=True, effect=what))
    if full:
        from hgchan.channel.full import FullChannel

        fscene = full_counterpart(scene)
        reason = FullChannel.supports(fscene)
        rungs = FULL_RUNGS_QUICK if quick else FULL_RUNGS
        physics = "full (scene)" if not scene.is_reduced else "full (physical groups)"
        if reason is not None:
            specs.append(RungSpec("-", physics, "grid", fscene, None, reason=reason))
        else:
            grid = [RungSpec(f"cells {cells} rtol {rtol:.0e}", physics, "grid", fscene,
                             "full", _opts(rtol, cells=cells)) for cells, rtol in rungs]
            for spec in neighbours(grid):  # steady periods: the reference and neighbours
                if spec is not None:
                    spec.steady = True
            specs.extend(grid)
            if not quick:
                for what, changes in (("no advection" if fscene.advection else "advection",
                                       {"advection": not fscene.advection}),
                                      ("catalyst_in_water", {"catalyst_in_water": True})):
                    sc, model, why = _availability(changes, fscene)
                    specs.append(RungSpec("cells 24 rtol 1e-05" if why is None else "-",
                                          f"full + {what}", "effect", sc, model,
                                          _opts(1e-5, cells=24), reason=why, effect=what))
    return specs


# --------------------------------------------------------------------------- running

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
            "wall_time": _num(self.wall), "wall_times": _nums(self.walls),
            "send_time": _num(self.total),
            "steps": self.steps, "rejected": self.rejected, "rhs_evals": self.rhs_evals,
            "peak_memory_mib": _num(self.peak_mib),
            "window_periods": _nums(self.periods), "crossings": _nums(self.crossings),
            "strain_estimates": _nums(self.strain_estimate),
            "steady_periods": None if self.steady is None else _nums(self.steady),
            "symbol_errors": self.symbol_errors, "erasures": self.erasures,
            "symbols": self.n_symbols, "decoded_text": self.decoded_text,
            "estimate_error": _num(self.estimate_error),
            "estimate_vs_ref": _num(self.estimate_vs_ref),
            "disc_error": _num(self.disc), "disc_metric": self.disc_metric,
            "error_vs_ref": _num(self.vs_ref), "vs_ref_metric": self.vs_ref_metric,
            "window_error_vs_ref": _num(self.window_vs_ref),
            "steady_error_vs_ref": _num(self.steady_vs_ref),
            "pareto": self.pareto, "warnings": self.warnings,
        }


def _send(text: str, spec: RungSpec, protocol: Protocol, decoder: str,
          settle_periods: int = 1) -> Transmission:
    from hgchan.link import send

    return send(text, spec.scene, protocol, decoder=decoder, model=spec.model,
                settle_periods=settle_periods, **spec.options)


def measure_peak(func: Any) -> tuple[Any, float]:
    """``func()`` under tracemalloc: its result and the peak traced memory in MiB."""
    was = tracemalloc.is_tracing()
    if was:
        tracemalloc.reset_peak()
        before = tracemalloc.get_traced_memory()[0]
    else:
        tracemalloc.start()
        before = 0
    try:
        out = func()
        peak = tracemalloc.get_traced_memory()[1] - before
    finally:
        if not was:
            tracemalloc.stop()
    return out, peak / 2**20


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
            res.steady = np.array([steady_period(spec.scene, float(e), model=spec.model,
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


# --------------------------------------------------------------------------- the ladder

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


def _steady_error(a: np.ndarray | None, b: np.ndarray | None) -> float:
    if a is None or b is None:
        return math.nan
    return window_error(a, b)[0]


def _compare(r: RungResult, ref: RungResult, *, same_physics: bool) -> tuple[float, str]:
    """Error of ``r`` against ``ref`` with the first metric both support (module doc)."""
    w, n = window_error(r.periods, ref.periods)
    if n and n >= max(1, int(np.sum(np.isfinite(ref.periods))) // 2):
        return w, "w"
    c = crossing_error(r.crossings, ref.crossings)
    if math.isfinite(c) and (same_physics or r.steady is None or ref.steady is None):
        return c, "c"
    s = _steady_error(r.steady, ref.steady)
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
        r.steady_vs_ref = _steady_error(r.steady, ref.steady)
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
            "rung": other.spec.label, "error": _num(conv), "metric": metric,
            "window": _num(window_error(other.periods, ref.periods)[0]),
            "crossings": _num(crossing_error(other.crossings, ref.crossings)),
            "steady": _num(_steady_error(other.steady, ref.steady))}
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
    target["reference_wall"] = _num(ref.wall)
    target["cheapest_reference_physics_within"] = (
        f"{cheapest_full.spec.physics}, {cheapest_full.spec.label}")
    target["cheapest_reference_physics_wall"] = _num(cheapest_full.wall)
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


# --------------------------------------------------------------------------- error budget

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
        return {"component": self.component, "group": self.group, "relative": _nums(self.rel),
                "strain": _nums(self.strain), "note": self.note}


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
                "half_spacing": _num(self.half_spacing),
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
    weighting = {"formula": "paper", "formula-volume": "volume",
                 "formula-storage": "storage"}.get(decoder, "paper")
    full_cells, full_rtol = ((32, 1e-5) if quick else (64, 1e-6))
    own_default = _opts(DEFAULT_RTOL, **({"cells": 24} if own == "full" else {}))
    own_fine = (_opts(full_rtol, cells=full_cells) if own == "full"
                else _opts(1e-7 if quick else 1e-9))

    def steady(sc: Scene, opts: dict[str, Any], model: str | None = None) -> np.ndarray:
        return np.array([steady_period(sc, float(e), model=model, **opts) for e in levels])

    T_fine = steady(scene, own_fine)
    T_default = steady(scene, own_default)
    reduced = reduced_counterpart(scene)
    fscene = full_counterpart(scene)
    T_full = (T_fine if own == "full"
              else steady(fscene, _opts(full_rtol, cells=full_cells), "full"))
    T_red = T_fine if own == "reduced" else steady(reduced, _opts(1e-9))
    storage = reduced.replace(water="quasi-static-storage")
    T_store = steady(storage, _opts(1e-9))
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
                          f"{own} default ({_label(own_default)}) vs fine "
                          f"({_label(own_fine)})"))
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
    periods = {"simulated (fine)": _nums(T_fine), "simulated (default)": _nums(T_default),
               "reduced": _nums(T_red), "reduced + storage": _nums(T_store),
               f"full ({full_cells} cells, rtol {full_rtol:g})": _nums(T_full)}
    return Budget(scene, protocol, decoder, rows, periods, notes,
                  time.perf_counter() - t_start)


def _label(opts: dict[str, Any]) -> str:
    parts = []
    if "cells" in opts:
        parts.append(f"cells {opts['cells']}")
    parts.append(f"rtol {opts.get('rtol', DEFAULT_RTOL):.0e}")
    return " ".join(parts)


# --------------------------------------------------------------------------- figures

def plot_ladder(ladder: Ladder, path: Any) -> Any:
    """Error against reference vs wall time (log-log), one marker per physics, the Pareto
    front as a step line, the reference at its own convergence estimate."""
    from hgchan.plotting import pyplot as _pyplot, save_figure as _save

    plt = _pyplot()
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
    return _save(fig, path)


def plot_budget(budget: Budget, path: Any) -> Any:
    """Stacked bars of the decoded-strain error per level: formula, discretisation,
    transient (settle 1) and model error, one bar without and one with lumped storage;
    beside it the relative period errors (log axis)."""
    from hgchan.plotting import pyplot as _pyplot, save_figure as _save

    plt = _pyplot()
    levels = np.asarray(budget.protocol.levels, float)
    weighting = {"formula": "paper", "formula-volume": "volume",
                 "formula-storage": "storage"}.get(budget.decoder, "paper")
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
    return _save(fig, path)
