r"""Hard cases of the channel models: one table, used by ``hgchan check-stability`` and by
``tests/hard/`` (one source of what each case is, why it is hard and what must hold).

Every case runs one channel (reduced or full) and checks, besides its own expectation:

1. *finite*: every concentration finite and non-negative (full model: every cell of every
   snapshot, not only the summary);
2. *polymer*: polymer conserved — full model: :math:`\int\Phi\,dx = 1` in gel 1 and
   :math:`1/(1-E)` in gel 2 at every snapshot (sums of the cell inventories, as
   ``tests/channel/test_full.py``); reduced model: at every sample each gel's
   :math:`\Phi_i` is the compression law's value of its state (:func:`polymer_fraction`,
   solved here independently of the model: :math:`1` or :math:`\Phi_\infty` for gel 1,
   :math:`\Phi_2^\pm(E)` for gel 2), deswollen exactly where :math:`Y_i > Y^*`, and
   :math:`a_1\Phi_1 = 1`, :math:`a_2\Phi_2(1-E) = 1`;
3. *switching*: no repeated switching at :math:`Y^*`: two switches of one gel closer than
   the case's ``min_switch_interval`` are allowed only where the second is the documented
   entry into sliding (full model, :class:`~hgchan.channel.full.FullChannel`: a switch
   back within ``slide_window`` starts sliding); sliding events at all only where
   ``sliding`` is documented for the case;
4. *steps*: the integrator's steps below ``max_steps``, rejected steps below half;
5. *refinement*: agreement with a converged reference. Reduced model at constant strain:
   an independent integration (:func:`reference_switches`: the paper's equations written
   out here, scipy's LSODA with event location at rtol 1e-10), every switch of both gels
   within 1e-4 periods and gel 1's period within ``period_rtol``; a reduced message: the
   same kernel at rtol 1e-9; full model: convergence to a limit in space and in time
   (:func:`check_convergence`): the receiver's period on three grids ``n, 2n, 4n`` (or the
   case's ``grids``) must converge (each halving of the spacing at least halves the change,
   i.e. observed order >= 1; the scheme is second order, measured 1.6-2.6), the case's
   grid within ``period_rtol`` of the Aitken-extrapolated limit, and the same grid at
   rtol 1e-8 (steps ~8x smaller) within ``period_rtol`` of the case's rtol;
6. *widths* (full model): the gel widths against the compression law, solved here
   (:func:`polymer_fraction`): gel 1 (polymer 1, no strain) stays within its equilibrium
   widths :math:`[1/\Phi_\infty, 1]` and reaches both (to 1e-6: the gel fully swells and
   deswells on short-gap-full, where poroelastic relaxation, ~Da, is fast against the
   period); gel 2 (polymer :math:`1/(1-E)`) within
   :math:`[1/((1-E)\Phi_2^+), 1/((1-E)\Phi_2^-)]`, a single value at m = inf
   (:math:`1/((1-E)(1+E)^3)`, the undrained and the drained width agree). Nonlinear
   diffusion of :math:`\Phi` with interface values between :math:`\Phi^\pm` keeps
   :math:`\Phi` between them (maximum principle), hence the width bounds;
7. the case's own expectation (``expect``).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Callable, Mapping

import numpy as np

from hgchan.errors import HgchanError
from hgchan.numeric import finite_or_none, steady_period

if TYPE_CHECKING:
    from hgchan.channel import ChannelTrace
    from hgchan.link import Transmission
    from hgchan.scenes import Scene

__all__ = ["CASES", "SLIDES", "SWITCHES", "CaseResult", "CaseRun", "Check", "HardCase",
           "case_named", "check_convergence", "check_reference", "check_widths", "check_switching", "polymer_fraction", "receiver_period", "reference_switches", "run_case", "run_suite"]

SWITCHES = ("deswell", "reswell")
SLIDES = ("slide-in", "slide-out")


@dataclass(frozen=True)
class Check:
    name: str
    ok: bool
    detail: str

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "ok": bool(self.ok), "detail": self.detail}


@dataclass
class CaseRun:
    """One run of a case: its scene, trace, and (for a message) the transmission."""

    scene: Scene
    trace: ChannelTrace
    tx: Transmission | None
    wall: float
    strain: float
    options: dict[str, Any]

    @property
    def observable(self) -> np.ndarray:
        """What must be stable under refinement: the receiver's steady period (constant
        strain) or the per-window periods of the message."""
        if self.tx is not None:
            return np.asarray(self.tx.window_periods.periods, float)
        T = receiver_period(self.trace)
        if not math.isfinite(T):  # the width shows nothing (a pulse too short): use Y1
            p = self.periods(0, "Y")
            T = float(np.median(p)) if p.size else math.nan
        return np.array([T])

    def periods(self, gel: int = 0, signal: str = "width") -> np.ndarray:
        from hgchan.receiver import find_upward_crossings

        x = self.trace.width[:, gel] if signal == "width" else self.trace.Y[:, gel]
        c = find_upward_crossings(self.trace.t, x)
        c = c[c > self.trace.t[-1] / 3]
        return np.diff(c)



def _median(values: Any) -> float:
    """The median of the finite values, NaN when there are none (no numpy warning)."""
    a = np.asarray(values, dtype=float)
    a = a[np.isfinite(a)]
    return float(np.median(a)) if a.size else float("nan")

def receiver_period(trace: ChannelTrace, settle: float | None = None) -> float:
    """Median spacing of the receiver width's upward crossings after ``settle`` (default
    a third of the run); nan without two crossings."""
    from hgchan.receiver import find_upward_crossings

    c = find_upward_crossings(trace.t, trace.receiver_width)
    return steady_period(c, trace.t[-1] / 3 if settle is None else settle)[0]


@dataclass(frozen=True)
class HardCase:
    """One hard case (module docstring). ``prepare`` may derive scene fields from runs
    (e.g. the threshold just below the oscillation's maximum)."""

    name: str
    what: str
    why_hard: str
    expected: str
    model: str = "reduced"
    scene: str = "paper-send-signal"
    changes: Mapping[str, Any] = field(default_factory=dict)
    strain: float = 0.2
    duration: float = 600.0
    message: str | None = None
    protocol_changes: Mapping[str, Any] = field(default_factory=dict)
    options: Mapping[str, Any] = field(default_factory=dict)
    period_rtol: float = 1e-4
    min_switch_interval: float = 1e-2
    sliding: bool = False
    max_steps: int = 100_000
    expect: Callable[[CaseRun], list[Check]] | None = None
    prepare: Callable[[Scene, HardCase], Scene] | None = None
    slow: bool = False
    grids: tuple[int, int, int] | None = None

    @property
    def cells(self) -> int:
        return int(self.options.get("cells", 24))

    @property
    def convergence_grids(self) -> tuple[int, int, int]:
        """The three grids of the full model's convergence check (default n, 2n, 4n)."""
        n = self.cells
        grids = self.grids or (n, 2 * n, 4 * n)
        assert n in grids, (self.name, grids)
        return grids

    @property
    def refine_what(self) -> str:
        if self.model == "full":
            g = self.convergence_grids
            return f"limit of the {g[0]}/{g[1]}/{g[2]}-cell grids and rtol 1e-8"
        return "message at rtol 1e-9" if self.message else "independent reference"

    def refined_options(self, cells: int | None = None, rtol: float | None = None
                        ) -> dict[str, Any]:
        """Options of a refined run: reduced message at rtol 1e-9; full model on
        ``cells`` (default 2n) and/or at ``rtol``."""
        opts = dict(self.options)
        if self.model == "full":
            opts["cells"] = 2 * self.cells if cells is None else int(cells)
            if rtol is not None:
                opts["rtol"], opts["atol"] = rtol, rtol * 1e-3
        else:
            opts["rtol"], opts["atol"] = 1e-9, 1e-12  # converged (reduced messages)
        return opts

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "what": self.what, "why_hard": self.why_hard,
                "expected": self.expected, "model": self.model, "scene": self.scene,
                "changes": dict(self.changes), "strain": self.strain,
                "duration": self.duration, "message": self.message,
                "options": dict(self.options), "period_rtol": self.period_rtol,
                "min_switch_interval": self.min_switch_interval, "sliding": self.sliding,
                "max_steps": self.max_steps, "slow": self.slow,
                "grids": list(self.convergence_grids) if self.model == "full" else None,
                "refined": self.refine_what}


# --------------------------------------------------------------------------- reference

def polymer_fraction(E: float, Phi0: float, m: float) -> float:
    r"""Equilibrium polymer fraction of the sender gel under strain ``E``, solved here
    without :mod:`hgchan.physics.compression`: the compression law
    :math:`(\Phi - \Phi_0)/\Phi_0 = m\,(1 + E - \Phi^{1/3})` is, in
    :math:`s = \Phi^{1/3}`, the cubic :math:`s^3 + m\Phi_0 s - \Phi_0(1 + m(1+E)) = 0`
    (one real root: increasing in s). The stiff limit m -> inf holds the gel at
    :math:`(1+E)^3` whatever :math:`\Phi_0`.

    >>> round(polymer_fraction(0.5, 1.0, 1.0), 6), polymer_fraction(0.5, 1.5, math.inf)
    (1.385253, 3.375)
    """
    if math.isinf(m):
        return (1.0 + E) ** 3
    roots = np.roots([1.0, 0.0, m * Phi0, -Phi0 * (1.0 + m * (1.0 + E))])
    return float(max(r.real for r in roots if abs(r.imag) < 1e-9)) ** 3


def reference_switches(scene: Scene, E: float, duration: float,
                       rtol: float = 1e-10) -> list[tuple[float, int, int]]:
    r"""Switches ``(tau, gel, mode before)`` of the reduced model at constant strain,
    integrated independently of hgchan's kernel: the paper's equations
    :math:`\dot c_i = \kappa_i\Phi_i R_c(c_i) + (Q/a_i)(c_j - c_i)`,
    :math:`a_1 = 1/\Phi_1`, :math:`a_2 = 1/((1-E)\Phi_2)`, Brusselator
    :math:`R_X = A + X^2Y - (1+B)X`, :math:`R_Y = BX - X^2Y`, written out here, solved by
    scipy's LSODA with terminal events at :math:`Y_i = Y^*` (rtol ``rtol``). Instant
    swelling, gap ``ell``, no storage and no noise only."""
    from scipy.integrate import solve_ivp

    s = scene
    if (s.swelling != "instant" or s.gap != "ell" or s.water != "quasi-static"
            or s.chemical_noise):
        raise ValueError(f"no reference for scene {s.name!r}")
    phi = ((1.0, s.Phi_inf), (polymer_fraction(E, 1.0, s.m),
                              polymer_fraction(E, s.Phi_inf, s.m)))
    A, B, Ys, Q = s.A, s.B, s.Y_star, s.coupling
    kappa = (s.kappa1, s.kappa2)
    linear = s.rate_law == "linear"

    def field(modes: list[int]) -> tuple[Callable, Callable]:
        p1, p2 = phi[0][modes[0]], phi[1][modes[1]]
        r1, r2 = (kappa[0] * p1, kappa[1] * p2) if linear else kappa
        w1, w2 = Q * p1, Q * (1.0 - E) * p2  # Q / a_i

        def f(t: float, y: np.ndarray) -> list[float]:
            X1, Y1, X2, Y2 = y
            return [r1 * (A + X1 * X1 * Y1 - (1 + B) * X1) + w1 * (X2 - X1),
                    r1 * (B * X1 - X1 * X1 * Y1) + w1 * (Y2 - Y1),
                    r2 * (A + X2 * X2 * Y2 - (1 + B) * X2) + w2 * (X1 - X2),
                    r2 * (B * X2 - X2 * X2 * Y2) + w2 * (Y1 - Y2)]

        def jac(t: float, y: np.ndarray) -> list[list[float]]:
            X1, Y1, X2, Y2 = y
            return [[r1 * (2 * X1 * Y1 - 1 - B) - w1, r1 * X1 * X1, w1, 0.0],
                    [r1 * (B - 2 * X1 * Y1), -r1 * X1 * X1 - w1, 0.0, w1],
                    [w2, 0.0, r2 * (2 * X2 * Y2 - 1 - B) - w2, r2 * X2 * X2],
                    [0.0, w2, r2 * (B - 2 * X2 * Y2), -r2 * X2 * X2 - w2]]
        return f, jac

    def event(gel: int, mode: int) -> Callable:
        def ev(t: float, y: np.ndarray) -> float:
            return y[1 + 2 * gel] - Ys
        ev.terminal, ev.direction = True, (1.0 if mode == 0 else -1.0)  # type: ignore
        return ev

    y = np.array([s.X0, s.Y0, s.X0, s.Y0], float)
    modes = [1 if y[1 + 2 * g] > Ys else 0 for g in range(2)]
    t, out = 0.0, []
    while t < duration:
        f, jac = field(modes)
        sol = solve_ivp(f, (t, duration), y, method="LSODA", jac=jac, rtol=rtol,
                        atol=rtol * 1e-2, events=[event(g, modes[g]) for g in range(2)])
        if sol.status == -1:
            raise RuntimeError(f"reference integration failed: {sol.message}")
        hits = [(float(te[0]), g) for g, te in enumerate(sol.t_events) if te.size]
        if not hits:
            break
        t, g = min(hits)
        y = np.array(sol.y_events[g][0], float)
        for gel in (g, 1 - g):  # the other gel within round-off: switched together
            if gel == g or abs(y[1 + 2 * gel] - Ys) < 1e-9 * Ys:
                out.append((t, gel, modes[gel]))
                modes[gel] = 1 - modes[gel]
    return out


# --------------------------------------------------------------------------- expectations

def _ok(name: str, ok: bool, detail: str) -> Check:
    return Check(name, bool(ok), detail)


def _expect_synchronised(run: CaseRun) -> list[Check]:
    ev = run.trace.events
    m = np.isin(ev.kind, SWITCHES)
    t1, t2 = ev.t[m & (ev.gel == 0)], ev.t[m & (ev.gel == 1)]
    if t1.size < 2 or t2.size < 2:
        return [_ok("expect", False, "fewer than two switches per gel")]
    lag = float(max(np.min(np.abs(t2 - t)) for t in t1))
    return [_ok("expect", t1.size == t2.size and lag < 1e-3,
                f"gels synchronised: {t1.size} switches each, every one within {lag:.2g} tau "
                "of the other gel's (located as distinct events)")]


def _expect_independent(run: CaseRun) -> list[Check]:
    t1 = float(np.median(run.periods(0, "Y")))
    t2 = float(np.median(run.periods(1, "Y")))
    return [_ok("expect", t2 < 0.9 * t1,
                f"gel 2 (compressed, faster rate) period {t2:.4g} < gel 1's {t1:.4g}: "
                "the gels do not lock")]


def _rerun(run: CaseRun, **changes: Any) -> CaseRun:
    """The same channel and duration at another strain (``strain=``) or scene fields."""
    from hgchan.channel import channel_for
    from hgchan.transmitter import StrainSchedule

    E = changes.pop("strain", run.strain)
    scene = run.scene.replace(**changes) if changes else run.scene
    trace = channel_for(scene, run.trace.model, **run.options).transmit(
        StrainSchedule.constant(E, float(run.trace.t[-1])))
    return CaseRun(scene, trace, None, 0.0, E, run.options)


def _expect_uncoupled_ratio(tol: float) -> Callable[[CaseRun], list[Check]]:
    r"""Q = 0: the gels are two Brusselators, each with its rate multiplying the whole
    vector field, :math:`\dot c = r\,R(c)`, so the period scales as 1/r along the same
    orbit. Gel 2 (m = inf) is held at :math:`\Phi_2 = (1+E)^3` in both modes: a constant
    rate :math:`\kappa_2(1+E)^3`, hence :math:`T_2(E)/T_2(0) = (1+E)^3` exactly; gel 1
    does not feel gel 2: :math:`T_1(E) = T_1(0)`. ``tol``: Q = 0 exactly, or a small Q."""
    def check(run: CaseRun) -> list[Check]:
        base = _rerun(run, strain=0.0)
        T1, T2 = (float(np.median(run.periods(g, "Y"))) for g in (0, 1))
        B1, B2 = (float(np.median(base.periods(g, "Y"))) for g in (0, 1))
        want = (1 + run.strain) ** 3
        d2, d1 = abs(B2 / T2 / want - 1), abs(T1 / B1 - 1)
        return [_ok("expect", run.scene.m == math.inf and d2 < tol and d1 < tol,
                    f"T2(0)/T2(E) = {B2 / T2:.6g} vs (1+E)^3 = {want:.6g} ({d2:.2g}); "
                    f"T1 = {T1:.6g} vs {B1:.6g} at E = 0 ({d1:.2g}; <= {tol:g})")]
    return check


def _expect_compression_law(run: CaseRun) -> list[Check]:
    """Finite m: gel 2 switches between the compression law's Phi2- < Phi2+ (both seen;
    their values checked sample by sample in *polymer*), and a stiffer gel compresses
    further (Phi2 grows with m towards (1+E)^3), so its rate is higher and the locked
    period shorter: T(m) > T(10 m) > T(m = inf)."""
    s, E = run.scene, run.strain
    lo, hi = polymer_fraction(E, 1.0, s.m), polymer_fraction(E, s.Phi_inf, s.m)
    seen = np.unique(np.round(run.trace.Phi[:, 1], 9))
    both = seen.size == 2 and np.allclose(seen, [lo, hi], rtol=1e-9)
    T = [receiver_period(r.trace) for r in (run, _rerun(run, m=10 * s.m),
                                            _rerun(run, m=math.inf))]
    return [_ok("expect", both and lo < hi and T[0] > T[1] > T[2],
                f"Phi2 in {{{lo:.5g}, {hi:.5g}}} (law at m = {s.m:g}, E = {E:g}): "
                f"{'both seen' if both else f'seen {seen}'}; periods {T[0]:.5g} > "
                f"{T[1]:.5g} (10 m) > {T[2]:.5g} (m = inf)")]


def _expect_formula_band(lo: float, hi: float) -> Callable[[CaseRun], list[Check]]:
    def check(run: CaseRun) -> list[Check]:
        from hgchan.physics.periods import strong_coupling_period

        s = run.scene
        T = receiver_period(run.trace)
        f = strong_coupling_period(run.strain, A=s.A, B=s.B, Y_star=s.Y_star,
                                   Phi_inf=s.Phi_inf, m=s.m, weighting="volume")
        r = T / f - 1
        return [_ok("expect", lo < r < hi, f"period {T:.5g} vs volume-weighted formula "
                                           f"{f:.5g}: {r:+.2%} (expected {lo:+.0%}..{hi:+.0%})")]
    return check


def _expect_oscillates_faster_than(E0: float) -> Callable[[CaseRun], list[Check]]:
    def check(run: CaseRun) -> list[Check]:
        from hgchan.channel import channel_for
        from hgchan.transmitter import StrainSchedule

        T = receiver_period(run.trace)
        base = receiver_period(channel_for(run.scene, run.trace.model, **run.options)
                               .transmit(StrainSchedule.constant(E0, run.trace.t[-1])))
        return [_ok("expect", math.isfinite(T) and T < base,
                    f"period {T:.4g} at E = {run.strain:g} < {base:.4g} at E = {E0:g}")]
    return check


def _expect_soft_gel(run: CaseRun) -> list[Check]:
    ev = run.trace.events
    n2 = int(np.sum((ev.gel == 1) & np.isin(ev.kind, SWITCHES)))
    phi2 = np.unique(np.round(run.trace.Phi[:, 1], 12))
    return [_ok("expect", n2 >= 4 and phi2.size >= 2,
                f"gel 2 switches ({n2} events) between Phi2 = {phi2.min():.4g} and "
                f"{phi2.max():.4g}: finite m keeps the sender's response")]


def _expect_soft_sender(run: CaseRun) -> list[Check]:
    return _expect_soft_gel(run) + _expect_compression_law(run)


def _expect_stiff_limit(run: CaseRun) -> list[Check]:
    from hgchan.channel import channel_for
    from hgchan.transmitter import StrainSchedule

    phi2 = run.trace.Phi[:, 1]
    target = (1 + run.strain) ** 3
    T = receiver_period(run.trace)
    T_inf = receiver_period(channel_for(run.scene.replace(m=math.inf), **run.options)
                            .transmit(StrainSchedule.constant(run.strain, run.trace.t[-1])))
    dev = float(np.max(np.abs(phi2 / target - 1)))
    return [_ok("expect", dev < 2e-3 and abs(T / T_inf - 1) < 2e-3,
                f"Phi2 within {dev:.2g} of (1+E)^3, period {T:.5g} vs {T_inf:.5g} at m = inf")]


def _expect_erasures(run: CaseRun) -> list[Check]:
    tx = run.tx
    assert tx is not None
    st = tx.window_periods.status
    n = st.count("no-oscillation") + st.count("unsettled")
    warned = any("shorter than about two periods" in w for w in tx.warnings)
    return [_ok("expect", warned and n >= 1 and len(tx.decoded.symbols) == 9,
                f"{n} of {len(st)} windows without a settled period, warning "
                f"{'given' if warned else 'MISSING'}, {tx.symbol_errors} symbol errors "
                "(erasures, not a crash)")]


def _expect_long_run(run: CaseRun) -> list[Check]:
    tx = run.tx
    assert tx is not None
    p = np.asarray(tx.window_periods.periods, float)
    sym = np.asarray(tx.schedule.symbols)
    drift = 0.0
    for d in np.unique(sym):
        v = p[(sym == d) & np.isfinite(p)]
        if v.size > 1:
            drift = max(drift, float((v.max() - v.min()) / v.mean()))
    return [_ok("expect", tx.symbol_errors == 0 and drift < 1e-4,
                f"{tx.text!r} -> {tx.decoded_text!r} ({tx.symbol_errors} errors), periods of "
                f"equal levels agree to {drift:.2g} over {tx.schedule.duration:g} tau")]


def _expect_grazing(run: CaseRun) -> list[Check]:
    ev = run.trace.events
    n1 = int(np.sum((ev.gel == 0) & (ev.kind == "deswell")))
    above = _time_above(run)
    seen = math.isfinite(receiver_period(run.trace))
    return [_ok("expect", n1 >= 2 and above < 0.5,
                f"gel 1 still deswells ({n1} times) but stays above Y* only {above:.3g} tau "
                f"per switch (Y* = {run.scene.Y_star:.6g}); the receiver "
                + ("sees the width pulses" if seen else
                   "sees no width crossing (pulses < 0.1 % of the time): period from Y1"))]


def _time_above(run: CaseRun) -> float:
    ev = run.trace.events
    m = (ev.gel == 0) & np.isin(ev.kind, SWITCHES)
    t, k = ev.t[m], ev.kind[m]
    spans = [t[i + 1] - t[i] for i in range(len(t) - 1)
             if k[i] == "deswell" and k[i + 1] == "reswell"]
    return float(np.median(spans)) if spans else math.nan


def _grazing_threshold(margin: float) -> Callable[[Scene, HardCase], Scene]:
    """Y* just below the maximum Y of the oscillation (of the non-responsive gels, whose
    orbit the responsive one follows up to the first switch)."""
    def prepare(scene: Scene, case: HardCase) -> Scene:
        from hgchan.channel import channel_for
        from hgchan.transmitter import StrainSchedule

        probe = channel_for(scene.replace(Phi_inf=1.0), case.model, **case.options).transmit(
            StrainSchedule.constant(case.strain, case.duration))
        late = probe.t > case.duration / 3
        y = (probe.extra["Y_interfaces"][late, 0] if case.model == "full"
             else probe.Y[late, 0])
        return scene.replace(Y_star=float(np.max(y)) * (1 - margin))
    return prepare


# --------------------------------------------------------------------------- the cases

_FULL = "short-gap-full"
_FULL_WHY = "; on short-gap-full (ell = 4, Da = 0.1), where gels slide (documented)"

CASES: tuple[HardCase, ...] = (
    HardCase(
        "B=50", "relaxation oscillation with eps = 1/B = 1/50 (reduced)",
        "jumps of X and Y a factor ~B faster than the slow branch: stiff, steep fronts at "
        "each switch, step size must shrink by orders of magnitude and recover",
        "periods 316-550 tau, a few % above the volume-weighted formula; no chattering",
        changes={"B": 50.0}, duration=2500.0, period_rtol=1e-5, max_steps=10_000,
        expect=_expect_formula_band(0.0, 0.06)),
    HardCase(
        "Q=1000", "very strong coupling Q = 1000 (reduced)",
        "the coupling term is stiff (eigenvalue ~ -2Q a0/a_i): an explicit method needs "
        "~10^5 steps; both gels cross Y* within ~1e-4 tau of each other (within round-off "
        "at E = 0, where they are merged)",
        "implicit RODAS4 stays cheap; the gels switch within 1e-3 tau of each other, each "
        "switch located on its own",
        changes={"Q": 1000.0}, period_rtol=1e-5, max_steps=12_000,
        expect=_expect_synchronised),
    HardCase(
        "Q=0", "no coupling, Q = 0 (reduced)",
        "two independent oscillators at different rates: switches of the two gels never "
        "coincide, gel 2 oscillates ~2x faster (E = 0.3)",
        "each gel at its own period: T2(0)/T2(E) = (1+E)^3 exactly (gel 2's rate, m = inf), "
        "T1 independent of E",
        changes={"Q": 0.0}, strain=0.3, period_rtol=1e-5, max_steps=20_000,
        expect=_expect_uncoupled_ratio(1e-5)),
    HardCase(
        "Q=1e-3", "vanishing coupling Q -> 0, Q = 1e-3 (reduced)",
        "the coupling is a tiny perturbation: near-coincident crossings drift slowly past "
        "each other, testing event location at distinct but close times",
        "behaves as Q = 0: the gels do not lock, and the Q = 0 ratios hold to Q T ~ 0.05 "
        "(the coupling's rate times a period bounds its effect on one period)",
        changes={"Q": 1e-3}, strain=0.3, period_rtol=1e-5, max_steps=20_000,
        expect=lambda run: _expect_independent(run) + _expect_uncoupled_ratio(0.05)(run)),
    HardCase(
        "E=0.99", "extreme compression E = 0.99 (reduced)",
        "a2 = a0/((1-E) Phi2) ~ 12.7 a0: the coupling into gel 2 is 13x weaker, gel 2's "
        "rate 7.9x higher; the paper's formula fails here",
        "still oscillates, faster than at E = 0; finite and bounded",
        strain=0.99, period_rtol=1e-5, max_steps=60_000,
        expect=_expect_oscillates_faster_than(0.0)),
    HardCase(
        "m=1", "soft sender gel, m = 1, E = 0.5 (reduced)",
        "the compression law's root moves far from (1+E)^3 and Phi2- != Phi2+: the sender "
        "switches too, with a larger jump of its rate",
        "gel 2 switches between the law's Phi2- = 1.385 and Phi2+ = 1.894; the period "
        "longer than at m = 10 and m = inf (less compression, slower sender); no chattering",
        changes={"m": 1.0}, strain=0.5, period_rtol=1e-5, max_steps=15_000,
        expect=_expect_soft_sender),
    HardCase(
        "m=10", "moderately soft sender gel, m = 10, E = 0.5 (reduced)",
        "between the soft and the stiff limit: Phi2+ - Phi2- ~ 0.1, the sender's small "
        "switches shift its crossings slightly off the receiver's",
        "gel 2 switches between the compression law's two fractions; the period longer "
        "than at m = 100 and m = inf; no chattering",
        changes={"m": 10.0}, strain=0.5, period_rtol=1e-5, max_steps=20_000,
        expect=_expect_soft_sender),
    HardCase(
        "m=1e4", "nearly stiff sender gel, m = 1e4 -> inf, E = 0.5 (reduced)",
        "Phi2+ - Phi2- ~ 1/m: a tiny jump of gel 2 at each switch, the stiff limit "
        "approached continuously",
        "Phi2 within 2e-3 of (1+E)^3 and the period within 2e-3 of m = inf",
        changes={"m": 1e4}, strain=0.5, period_rtol=1e-5, max_steps=20_000,
        expect=_expect_stiff_limit),
    HardCase(
        "Phi_inf=3", "large deswelling Phi_inf = 3 (reduced)",
        "the rate triples at each switch: the right-hand side jumps hard at Y*",
        "finite, alternating switches, period stable", changes={"Phi_inf": 3.0},
        period_rtol=1e-5, max_steps=16_000),
    HardCase(
        "dtau<T", "symbols shorter than one period: PRR with dtau = 30 (reduced)",
        "windows hold at most one crossing: the receiver must report 'no period' rather "
        "than invent one",
        "erasures and a warning, no exception; results stable", message="PRR",
        protocol_changes={"dtau": 30.0}, period_rtol=1e-5, max_steps=6_000,
        expect=_expect_erasures),
    HardCase(
        "graze Y*", "threshold just below the oscillation's Y maximum (reduced)",
        "Y touches Y* tangentially: the switching function has a double root, the up and "
        "the down crossing are ~0.05 tau apart, event location is ill-conditioned",
        "gel 1 still switches, briefly, each period; no chattering",
        prepare=_grazing_threshold(1e-4), duration=900.0, period_rtol=1e-4,
        min_switch_interval=1e-3, max_steps=16_000, expect=_expect_grazing),
    HardCase(
        "long run", "10^4 tau: a 14-character message, 42 symbols (reduced)",
        "error accumulation and drift over ~250 periods and 41 strain steps",
        "decodes without error; periods at equal levels agree to 1e-4",
        message="HYDROGEL LINKS", period_rtol=1e-5, max_steps=200_000,
        expect=_expect_long_run),
    HardCase(
        "full fast water", "very fast water delta = 0.01 (full)",
        "water diffusivity ell^2/(delta Da) = 16000 against 10 in the gels: a stiffness ratio "
        "of 1600 across each interface" + _FULL_WHY,
        "finite, polymer conserved, widths within the compression law's equilibrium widths; period within 1e-4 of its limit in grid and time", model="full",
        scene=_FULL, changes={"delta": 0.01}, options={"cells": 12, "snapshot_dt": 10.0},
        period_rtol=1e-4, sliding=True, max_steps=6_000),
    HardCase(
        "full coarse grid", "coarsest grid, 8 cells per subdomain (full)",
        "interfaces resolved by few cells: flux continuity and the moving-boundary map at "
        "their roughest" + _FULL_WHY,
        "period within 1e-4 of its limit over the 8/16/32-cell grids (second-order "
        "convergence), and of rtol 1e-8", model="full", scene=_FULL,
        options={"cells": 8, "snapshot_dt": 10.0}, period_rtol=1e-4, sliding=True,
        min_switch_interval=1e-2, max_steps=6_000),
    HardCase(
        "full fine grid", "fine grid, 96 cells per subdomain (full)",
        "the stiffness grows with cells^2 (Jacobian up to 3*3*96 rows): step control and "
        "the sliding detection at fine resolution" + _FULL_WHY,
        "period within 1e-5 of its limit over the 24/48/96-cell grids, and of rtol 1e-8",
        model="full", scene=_FULL, options={"cells": 96, "snapshot_dt": 10.0},
        period_rtol=1e-5, sliding=True, max_steps=6_000, slow=True, grids=(24, 48, 96)),
    HardCase(
        "full Phi_inf=3", "large deswelling Phi_inf = 3 (full)",
        "large interface jumps of Phi and fast shrinking fronts" + _FULL_WHY,
        "finite, polymer conserved; gel 1 between its equilibrium widths 1/3 and 1 and "
        "reaching both; period within 1e-4 of its limit in grid and time", model="full",
        scene=_FULL, changes={"Phi_inf": 3.0}, options={"cells": 12, "snapshot_dt": 10.0},
        period_rtol=1e-4, sliding=True, max_steps=6_000),
    HardCase(
        "full B=50", "relaxation oscillation eps = 1/50 (full)",
        "steep fronts in time on top of the spatial stiffness" + _FULL_WHY,
        "finite, polymer conserved, widths within the compression law's equilibrium widths; period within 1e-4 of its limit in grid and "
        "time", model="full", scene=_FULL, changes={"B": 50.0}, duration=3000.0, options={"cells": 12, "snapshot_dt": 50.0},
        period_rtol=1e-4, sliding=True, max_steps=8_000),
    HardCase(
        "full E=0.9", "strong compression E = 0.9 (full)",
        "gel 2 holds 10x the polymer (a0/(1-E)) and reacts 6.9x faster (Phi2 = 1.9^3): "
        "~150 switches and ~50 sliding episodes in 600 tau" + _FULL_WHY,
        "finite, polymer conserved, sliding only as documented, widths within the compression law's equilibrium widths; period within "
        "1e-4 of its limit in grid and time", model="full", scene=_FULL,
        strain=0.9, options={"cells": 12, "snapshot_dt": 10.0}, period_rtol=1e-4,
        sliding=True, max_steps=45_000, slow=True),
    HardCase(
        "full graze Y*", "threshold 0.15 % below the interface's Y maximum (full)",
        "the deswell level Y*(1 + 1e-3) of the Schmitt band sits 0.05 % below the maximum: "
        "a tangential crossing of the interface value"
        + _FULL_WHY,
        "gel 1 still switches each period, no chattering; period within 1e-4 of its "
        "limit in grid and time", model="full", scene=_FULL,
        options={"cells": 12, "snapshot_dt": 10.0}, prepare=_grazing_threshold(1.5e-3),
        period_rtol=1e-4, sliding=True, max_steps=6_000, expect=_expect_grazing),
)


def case_named(name: str) -> HardCase:
    for case in CASES:
        if case.name == name:
            return case
    raise KeyError(name)


# --------------------------------------------------------------------------- running

@dataclass
class CaseResult:
    case: HardCase
    checks: list[Check]
    wall: float
    steps: int
    period: float
    refined_period: float
    error: str | None = None

    @property
    def passed(self) -> bool:
        return self.error is None and all(c.ok for c in self.checks)

    @property
    def failures(self) -> list[str]:
        out = [f"{c.name}: {c.detail}" for c in self.checks if not c.ok]
        return ([f"error: {self.error}"] if self.error else []) + out

    @property
    def summary(self) -> str:
        if self.error:
            return f"FAIL: {self.error}"
        if not self.passed:
            return "FAIL: " + "; ".join(self.failures)
        return "pass: " + "; ".join(c.detail for c in self.checks
                                    if c.name in ("refinement", "expect"))

    def to_dict(self) -> dict[str, Any]:
        return {"case": self.case.to_dict(), "passed": self.passed,
                "checks": [c.to_dict() for c in self.checks], "wall_time": self.wall,
                "steps": self.steps,
                "period": finite_or_none(self.period),
                "refined_period": finite_or_none(self.refined_period),
                "error": self.error, "summary": self.summary}


def _build_scene(case: HardCase) -> Scene:
    from hgchan.scenes import load_scene

    scene = load_scene(case.scene, dict(case.changes))
    if case.prepare is not None:
        scene = case.prepare(scene, case)
    return scene


def _run(case: HardCase, scene: Scene, options: dict[str, Any]) -> CaseRun:
    from hgchan.channel import channel_for
    from hgchan.transmitter import StrainSchedule

    t0 = time.perf_counter()
    if case.message is not None:
        from hgchan.link import send
        from hgchan.protocols import load_protocol

        protocol = load_protocol("paper-ternary", dict(case.protocol_changes))
        tx = send(case.message, scene, protocol, model=case.model, **options)
        return CaseRun(scene, tx.trace, tx, time.perf_counter() - t0, math.nan, options)
    trace = channel_for(scene, case.model, **options).transmit(
        StrainSchedule.constant(case.strain, case.duration))
    return CaseRun(scene, trace, None, time.perf_counter() - t0, case.strain, options)


def _check_finite(run: CaseRun) -> Check:
    tr = run.trace
    arrays = [tr.X, tr.Y]
    if tr.model == "full" and tr.extra.get("snapshots") is not None and len(
            tr.extra["snapshots"]):
        n = int(tr.extra["cells"])
        snaps = tr.extra["snapshots"]
        arrays += [snaps[:, 0:9 * n:3], snaps[:, 1:9 * n:3]]
    finite = all(np.all(np.isfinite(a)) for a in arrays)
    low = min(float(np.min(a)) for a in arrays)
    scale = max(float(np.max(np.abs(a))) for a in arrays)
    return _ok("finite", finite and low >= -1e-9 * max(scale, 1.0),
               f"finite, min concentration {low:.3g}"
               + (f" over {len(tr.extra['snapshots'])} snapshots" if tr.model == "full" else ""))


def _check_polymer(run: CaseRun) -> Check:
    tr = run.trace
    if tr.model == "full":
        n = int(tr.extra["cells"])
        snaps, ts = tr.extra["snapshots"], tr.extra["snapshot_t"]
        if len(ts) == 0:
            return _ok("polymer", False, "no snapshots (set snapshot_dt)")
        E = np.interp(ts, tr.t, tr.strain)  # strain is piecewise constant; snapshots
        # between strain steps see the slot's level
        g1 = snaps[:, 2:3 * n:3].sum(axis=1)
        g2 = snaps[:, 6 * n + 2:9 * n:3].sum(axis=1) * (1 - E)
        dev = float(max(np.max(np.abs(g1 - 1)), np.max(np.abs(g2 - 1))))
        return _ok("polymer", dev < 1e-9, f"polymer per gel conserved to {dev:.2g} "
                                          f"({len(ts)} snapshots)")
    E = tr.strain
    g1 = tr.width[:, 0] * tr.Phi[:, 0]
    g2 = tr.width[:, 1] * tr.Phi[:, 1] * (1 - E)
    dev = float(max(np.max(np.abs(g1 - 1)), np.max(np.abs(g2 - 1))))
    s = run.scene
    if s.swelling != "instant":
        return _ok("polymer", dev < 1e-12, f"a_i Phi_i conserved to {dev:.2g}")
    # each gel's Phi is the compression law's value of its state, deswollen where Y > Y*
    # (samples at an event are left out: recorded before and after the switch, with Y
    # within the event location's tolerance of Y*)
    at_event = np.isin(tr.t, tr.events.t)
    law = {e: ((1.0, s.Phi_inf), (polymer_fraction(e, 1.0, s.m),
                                  polymer_fraction(e, s.Phi_inf, s.m))) for e in np.unique(E)}
    worst = 0.0
    for gel in (0, 1):
        Y = tr.Y[:, gel]
        clear = ~at_event & (np.abs(Y - s.Y_star) > 1e-9 * s.Y_star)
        want = np.array([law[e][gel][int(y > s.Y_star)] for e, y in zip(E, Y)])
        worst = max(worst, float(np.max(np.abs(tr.Phi[clear, gel] / want[clear] - 1),
                                        initial=0.0)))
    return _ok("polymer", dev < 1e-12 and worst < 1e-9,
               f"a_i Phi_i conserved to {dev:.2g}; Phi_i the compression law's value of "
               f"each gel's state to {worst:.2g}")


def check_switching(case: HardCase, run: CaseRun) -> Check:
    """Check 3 of the module docstring: no repeated switching at Y* (sliding only where
    documented)."""
    ev = run.trace.events
    worst = math.inf
    bad = []
    n_slides = int(np.sum(np.isin(ev.kind, SLIDES)))
    for gel in (0, 1):
        m = (ev.gel == gel) & np.isin(ev.kind, SWITCHES)
        t = ev.t[m]
        slide_in = ev.t[(ev.gel == gel) & (ev.kind == "slide-in")]
        for i in range(1, t.size):
            dt = t[i] - t[i - 1]
            documented = case.sliding and slide_in.size and np.min(np.abs(slide_in - t[i])
                                                                     ) <= 1e-12
            if dt < case.min_switch_interval and not documented:
                bad.append((gel + 1, float(t[i]), float(dt)))
            if not documented:
                worst = min(worst, dt)
    if n_slides and not case.sliding:
        return _ok("switching", False, f"{n_slides} sliding events where none is documented")
    if bad:
        g, t, dt = bad[0]
        return _ok("switching", False, f"{len(bad)} repeated switches, first gel {g} at "
                                       f"tau = {t:.6g} after {dt:.3g}")
    n_sw = int(np.sum(np.isin(ev.kind, SWITCHES)))
    return _ok("switching", True, f"{n_sw} switches, min interval {worst:.3g} "
               f"(>= {case.min_switch_interval:g}); {n_slides} sliding events"
               + (" (documented)" if n_slides else ""))


def _check_steps(case: HardCase, run: CaseRun) -> Check:
    st = run.trace.stats
    steps, rej = int(st.get("steps", 0)), int(st.get("rejected", 0))
    return _ok("steps", steps <= case.max_steps and rej <= 0.5 * max(steps, 1),
               f"{steps} steps (<= {case.max_steps}), {rej} rejected")


def _check_refinement(case: HardCase, a: CaseRun, b: CaseRun) -> Check:
    pa, pb = a.observable, b.observable
    fa, fb = np.isfinite(pa), np.isfinite(pb)
    if not np.array_equal(fa, fb):
        return _ok("refinement", False, f"periods measured in different windows "
                                        f"({case.refine_what})")
    if not fa.any():
        from hgchan.receiver import find_upward_crossings

        ca = find_upward_crossings(a.trace.t, a.trace.receiver_width)
        cb = find_upward_crossings(b.trace.t, b.trace.receiver_width)
        ok = ca.size == cb.size and (ca.size == 0 or np.max(np.abs(ca - cb)) < 1e-3)
        return _ok("refinement", ok, f"no period; {ca.size} crossings, the same in the "
                                     f"{case.refine_what}")
    dev = float(np.max(np.abs(pb[fa] / pa[fa] - 1)))
    what = "period" if a.tx is None else f"{int(fa.sum())} window periods"
    return _ok("refinement", dev <= case.period_rtol,
               f"{what} {_median(pa):.6g}: changes {dev:.2g} against the "
               f"{case.refine_what} (<= {case.period_rtol:g})")


def check_convergence(case: HardCase, runs: Mapping[int, CaseRun], tight: CaseRun
                      ) -> Check:
    """Check 5 for the full model (module docstring): ``runs`` the case's grids at its
    rtol by cell count, ``tight`` its own grid at rtol 1e-8."""
    g = case.convergence_grids
    T = [_median(runs[c].observable) for c in g]
    T_case = _median(runs[case.cells].observable)
    T_tight = _median(tight.observable)
    if not all(math.isfinite(x) for x in (*T, T_tight)):
        return _ok("refinement", False, f"no period on every grid: {T}, {T_tight}")
    d1, d2 = abs(T[1] - T[0]), abs(T[2] - T[1])
    order = math.log2(d1 / d2) if d1 > 0 and d2 > 0 else math.inf
    # Aitken: with T_k = T_inf + C h_k^p the differences shrink by a constant factor
    denom = (T[2] - T[1]) - (T[1] - T[0])
    limit = T[2] - (T[2] - T[1]) ** 2 / denom if denom != 0 else T[2]
    space = abs(T_case / limit - 1)
    time_dev = abs(T_tight / T_case - 1)
    ok = d2 <= 0.5 * d1 and space <= case.period_rtol and time_dev <= case.period_rtol
    return _ok("refinement", ok,
               f"period {T_case:.7g} on {case.cells} cells; grids {g[0]}/{g[1]}/{g[2]}: "
               f"{T[0]:.8g}, {T[1]:.8g}, {T[2]:.8g} (order {order:.2g}, needs >= 1), "
               f"limit {limit:.8g}: {space:.2g} off; rtol 1e-8: {time_dev:.2g} off "
               f"(<= {case.period_rtol:g})")


def check_widths(run: CaseRun) -> Check:
    """Check 6 for the full model (module docstring): gel widths within the compression
    law's equilibrium widths, gel 1 reaching both."""
    s, E = run.scene, run.strain
    w = run.trace.width
    lo1, hi1 = 1.0 / s.Phi_inf, 1.0
    lo2 = 1.0 / ((1.0 - E) * polymer_fraction(E, s.Phi_inf, s.m))
    hi2 = 1.0 / ((1.0 - E) * polymer_fraction(E, 1.0, s.m))
    tol = 1e-9
    inside = (np.all((w[:, 0] >= lo1 * (1 - tol)) & (w[:, 0] <= hi1 * (1 + tol)))
              and np.all((w[:, 1] >= lo2 * (1 - tol)) & (w[:, 1] <= hi2 * (1 + tol))))
    late = run.trace.t > run.trace.t[-1] / 3
    reach = max(abs(w[late, 0].min() / lo1 - 1), abs(w[late, 0].max() / hi1 - 1))
    return _ok("widths", bool(inside) and reach < 1e-6,
               f"gel 1 width {w[:, 0].min():.7g}..{w[:, 0].max():.7g} in [1/Phi_inf, 1] = "
               f"[{lo1:.7g}, {hi1:g}] (both reached to {reach:.2g}); gel 2 "
               f"{w[:, 1].min():.7g}..{w[:, 1].max():.7g} in the law's [{lo2:.7g}, "
               f"{hi2:.7g}] at E = {E:g}")


def _gel_period(times: np.ndarray, duration: float) -> float:
    late = times[times > duration / 3]
    return float(np.median(np.diff(late))) if late.size > 1 else math.nan


def check_reference(case: HardCase, run: CaseRun) -> tuple[Check, float]:
    """Check 5 for a reduced run at constant strain: every switch of both gels against
    :func:`reference_switches` (same count, each within 1e-4 of gel 1's period) and gel
    1's period within ``period_rtol``; returns the check and the reference period."""
    ev = run.trace.events
    duration = float(run.trace.t[-1])
    ref = reference_switches(run.scene, run.strain, duration)
    worst, counts, T_ref, T = 0.0, [], math.nan, math.nan
    for gel in (0, 1):
        for mode, kind in enumerate(SWITCHES):
            mine = ev.t[(ev.gel == gel) & (ev.kind == kind)]
            theirs = np.array([t for t, g, m in ref if g == gel and m == mode])
            counts.append((mine.size, theirs.size))
            if mine.size == theirs.size and mine.size:
                worst = max(worst, float(np.max(np.abs(mine - theirs))))
            if gel == 0 and mode == 0:
                T, T_ref = _gel_period(mine, duration), _gel_period(theirs, duration)
    same = all(a == b for a, b in counts)
    dev = abs(T / T_ref - 1) if math.isfinite(T) and math.isfinite(T_ref) else math.inf
    ok = same and worst < 1e-4 * T_ref and dev <= case.period_rtol
    n = sum(b for _, b in counts)
    return _ok("refinement", ok,
               f"{n} switches vs the independent reference (scipy LSODA, rtol 1e-10): "
               + (f"each within {worst:.2g} tau, gel 1 period {T:.7g} vs {T_ref:.7g} "
                  f"({dev:.2g} <= {case.period_rtol:g})" if same else
                  f"counts differ {counts}")), T_ref


def run_case(case: HardCase, *, refine: bool = True) -> CaseResult:
    """Run one case and all its checks (module docstring); never raises a channel error."""
    try:
        scene = _build_scene(case)
        run = _run(case, scene, dict(case.options))
        checks = [_check_finite(run), _check_polymer(run), check_switching(case, run),
                  _check_steps(case, run)]
        refined_period = math.nan
        if case.model == "full":
            checks.append(check_widths(run))
        if refine and case.model == "reduced" and case.message is None:
            check, refined_period = check_reference(case, run)
            checks.append(check)
        elif refine and case.model == "full":
            runs = {case.cells: run}
            for cells in case.convergence_grids:
                if cells != case.cells:
                    runs[cells] = _run(case, scene, case.refined_options(cells))
            tight = _run(case, scene, case.refined_options(case.cells, 1e-8))
            checks.append(check_convergence(case, runs, tight))
            refined_period = _median(tight.observable)
        elif refine:
            run2 = _run(case, scene, case.refined_options())
            checks.append(_check_refinement(case, run, run2))
            refined_period = float(np.nanmedian(run2.observable)) if np.any(
                np.isfinite(run2.observable)) else math.nan
        if case.expect is not None:
            checks.extend(case.expect(run))
    except HgchanError as exc:
        return CaseResult(case, [], math.nan, 0, math.nan, math.nan, error=str(exc))
    period = float(np.nanmedian(run.observable)) if np.any(np.isfinite(run.observable)) \
        else math.nan
    return CaseResult(case, checks, run.wall, int(run.trace.stats.get("steps", 0)), period,
                      refined_period)


def _warm_up(cases: list[HardCase]) -> None:
    """Load (or compile) each model's kernels once, so no case's wall time includes it."""
    from hgchan.channel import channel_for
    from hgchan.scenes import load_scene
    from hgchan.transmitter import StrainSchedule

    for model, scene in {c.model: c.scene for c in cases}.items():
        try:
            channel_for(load_scene(scene), model).transmit(StrainSchedule.constant(0.0, 5.0))
        except HgchanError:
            pass


def run_suite(*, slow: bool = False, names: list[str] | None = None,
              progress: Callable[[int, int, str], None] | None = None) -> list[CaseResult]:
    """Run the cases (fast ones, or all with ``slow``; or the ``names`` given)."""
    if names:
        unknown = [n for n in names if n not in {c.name for c in CASES}]
        if unknown:
            from hgchan.errors import InputError

            raise InputError("case", unknown[0], "unknown case; known: "
                             + ", ".join(c.name for c in CASES))
        cases = [c for c in CASES if c.name in names]
    else:
        cases = [c for c in CASES if slow or not c.slow]
    _warm_up(cases)
    out = []
    for k, case in enumerate(cases):
        out.append(run_case(case))
        if progress is not None:
            progress(k + 1, len(cases), case.name)
    return out
