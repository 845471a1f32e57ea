r"""The supplement's rate-dependent system, eq. ``coupled_system_phi``, at strong coupling.

Eq. ``coupled_system_phi`` is the reduced model of the main text with the linear rate law:
:math:`\dot X_1 = \Phi_1[A + X_1^2 Y_1 - (1+B) X_1 + Q (X_2 - X_1)]`,
:math:`\dot X_2 = \Phi_2[\dots + Q (1-E)(X_1 - X_2)]` (and the same for Y), which is
:class:`~hgchan.channel.reduced.ReducedChannel` with ``rate_law = "linear"``, quasi-static
water, the gels switching at Y*. The paper (main text §II and the supplement) says that for
Q → ∞ it is one Brusselator at the rate :math:`(\Phi_1+\Phi_2)/2`. Adding
:math:`(1-E)/\Phi_1` times gel 1's equation to :math:`1/\Phi_2` times gel 2's cancels the
coupling, so the synchronised pair runs at :math:`(2-E)/((1-E)/\Phi_1 + 1/\Phi_2)`, the
volume-weighted mean :math:`(a_1\Phi_1 + a_2\Phi_2)/(a_1+a_2)` (docs/design.md §5.5).

The runner measures the period of ``paper-send-signal`` at the paper-ternary levels over a
ladder of Q and compares it with the exact period of one Brusselator run at each rate,
:math:`S_-/r_- + S_+/r_+` (:math:`S_\mp` the unit-rate Brusselator's times below and above
Y*, measured here), for both rates; and the leading-order formula (eq. ``coupled_period``,
derived again in the supplement) against the same periods.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from hgchan.analysis.paper.claims import Claim, FigureResult, Settings, relative_verdict


def unit_rate_times(A: float, B: float, Y_star: float) -> tuple[float, float]:
    """``(S_lo, S_hi)``: the time one Brusselator (A, B) at rate 1 spends below and above
    ``Y_star`` per cycle, from crossings of its settled cycle located at rtol 1e-10 (three
    leading-order periods to settle, then one cycle)."""
    from hgchan.analysis.oscillators import coupled_system_scene, simulate_state
    from hgchan.analysis.paper.runners import downward_crossings

    T0 = (1 + B) ** 2 / (4 * A * A)
    tr = simulate_state(coupled_system_scene(A, B, 1.0, 0.0), 6 * T0, rtol=1e-10)
    t, Y = tr.t, tr.Y[:, 0]
    up = downward_crossings(t, -Y, -Y_star)
    down = downward_crossings(t, Y, Y_star)
    up = up[up > 3 * T0]
    if up.size < 2:
        return math.nan, math.nan
    after = down[(down > up[0]) & (down < up[1])]
    if after.size != 1:
        return math.nan, math.nan
    return float(up[1] - after[0]), float(after[0] - up[0])


def rate_verdict(measured: dict[float, float], paper: dict[float, float],
                 volume: dict[float, float], tol: float) -> tuple[str, str]:
    """The verdict on "a single oscillator with rate (Phi1+Phi2)/2" from the simulated
    periods at the largest Q and the exact periods at the paper's and at the
    volume-weighted rate, per strain: ``reproduced`` when the paper's rate gives every
    period within ``tol``; ``cannot follow`` when it does not and the volume-weighted rate
    (what eq. coupled_system_phi implies) does; else ``differs``.

    >>> rate_verdict({0.0: 1.2}, {0.0: 1.25}, {0.0: 1.2}, 1e-3)[0]
    'cannot follow'
    >>> rate_verdict({0.0: 1.25}, {0.0: 1.25}, {0.0: 1.2}, 1e-3)[0]
    'reproduced'
    """
    dev_p = {E: measured[E] / paper[E] - 1 for E in measured}
    dev_v = {E: measured[E] / volume[E] - 1 for E in measured}
    ok_p = all(math.isfinite(d) and abs(d) <= tol for d in dev_p.values())
    ok_v = all(math.isfinite(d) and abs(d) <= tol for d in dev_v.values())
    worst = max(dev_p, key=lambda E: abs(dev_p[E]) if math.isfinite(dev_p[E]) else math.inf)
    if ok_p:
        return "reproduced", (f"the period at the paper's rate is within {tol:.1g} at every "
                              f"E (at most {100 * abs(dev_p[worst]):.2g} %)")
    if ok_v:
        return "cannot follow", (
            f"the synchronised pair of eq. coupled_system_phi runs at the volume-weighted "
            f"rate (a1 Phi1 + a2 Phi2)/(a1 + a2) = (2-E)/((1-E)/Phi1 + 1/Phi2), which the "
            f"run matches to {max(abs(d) for d in dev_v.values()):.1g}: adding (1-E)/Phi1 x "
            f"gel 1's equation and 1/Phi2 x gel 2's cancels the coupling. The simulated "
            f"period is {100 * abs(dev_p[worst]):.2g} % "
            f"{'longer' if dev_p[worst] > 0 else 'shorter'} than one Brusselator's at "
            f"(Phi1+Phi2)/2 at E = {worst:g}")
    return "differs", ("neither rate gives the simulated periods: off the paper's by "
                       + ", ".join(f"{100 * d:+.2g} % (E = {E:g})" for E, d in dev_p.items())
                       + "; off the volume-weighted by " + ", ".join(
                           f"{100 * d:+.2g} % (E = {E:g})" for E, d in dev_v.items()))


def coupled_system_phi(settings: Settings) -> FigureResult:
    """Eq. ``coupled_system_phi`` (``paper-send-signal``, the reduced model) at the
    paper-ternary levels over a ladder of Q, against the exact periods at the paper's and
    the volume-weighted rates and against eq. ``coupled_period``."""
    from hgchan.analysis.oscillators import measure_periods, simulate_state
    from hgchan.analysis.paper.runners import dropped_terms
    from hgchan.physics.periods import strong_coupling_period, strong_coupling_rates
    from hgchan.protocols import load_protocol
    from hgchan.scenes import load_scene

    sc = load_scene("paper-send-signal")
    levels = [float(e) for e in load_protocol("paper-ternary").levels]
    qs = [400.0, 4000.0] if settings.quick else [40.0, 400.0, 4000.0, 40000.0]
    S_lo, S_hi = unit_rate_times(sc.A, sc.B, sc.Y_star)
    duration = 12 * (1 + sc.B) ** 2 / (4 * sc.A * sc.A)
    periods: dict[float, list[float]] = {}
    exact: dict[str, dict[float, float]] = {"paper": {}, "volume": {}}
    rates: dict[str, dict[float, tuple[float, float]]] = {"paper": {}, "volume": {}}
    formula = {}
    for E in levels:
        row = []
        for q in qs:
            tr = simulate_state(sc.replace(Q=q), duration, strain=E, rtol=1e-8)
            T1, T2, *_ = measure_periods(tr.t, tr.Y, duration / 3)
            row.append(T1)
        periods[E] = row
        for w in exact:
            r = strong_coupling_rates(E, Phi_inf=sc.Phi_inf, m=sc.m, weighting=w)
            rates[w][E] = r
            exact[w][E] = S_lo / r[0] + S_hi / r[1]
        formula[E] = strong_coupling_period(E, A=sc.A, B=sc.B, Y_star=sc.Y_star,
                                            Phi_inf=sc.Phi_inf, m=sc.m)
    last = {E: p[-1] for E, p in periods.items()}
    # the finite-Q correction is O(1/Q): what is left beyond the largest Q is about a
    # ninth of the change over its last decade, so ten times that change bounds it
    # (floored at 1e-4, the crossings' interpolation at rtol 1e-8)
    changes = [abs(p[-1] / p[-2] - 1) for p in periods.values()]
    change = max(changes) if all(math.isfinite(c) for c in changes) else math.nan
    tol = max(1e-4, 10 * change) if math.isfinite(change) else math.nan
    verdict, detail = rate_verdict(last, exact["paper"], exact["volume"], tol)
    claims = [Claim(
        "§II (large Q), supp. eq. (coupled_system_phi)", "Working in the Q → ∞ limit where "
        "X1 = X2 and Y1 = Y2, this system becomes equivalent to a single oscillator in R^2 "
        "with a rate constant given by (Phi1+Phi2)/2",
        f"paper-send-signal at Q = {qs[-1]:g}: " + "; ".join(
            f"E = {E:g}: simulated {last[E]:.6g}, one Brusselator at (Phi1+Phi2)/2 = "
            f"{rates['paper'][E][0]:.4g}/{rates['paper'][E][1]:.4g} (below/above Y*) "
            f"{exact['paper'][E]:.6g}, at the volume-weighted rate "
            f"{rates['volume'][E][0]:.4g}/{rates['volume'][E][1]:.4g} "
            f"{exact['volume'][E]:.6g}" for E in levels)
        + f" (unit-rate Brusselator: {S_lo:.4g} tau below Y*, {S_hi:.4g} above)",
        verdict, detail, max(abs(last[E] / exact["paper"][E] - 1) for E in levels),
        {"E": levels, "Q": qs, "periods": [periods[E] for E in levels],
         "exact_paper": [exact["paper"][E] for E in levels],
         "exact_volume": [exact["volume"][E] for E in levels], "S_lo": S_lo, "S_hi": S_hi,
         "convergence": change},
        tolerance=f"{tol:.1g}: the limit is exact; ten times the largest change of the "
                  f"period from Q = {qs[-2]:g} to {qs[-1]:g} ({change:.1g}; the correction "
                  "is O(1/Q)), at least 1e-4 (crossing interpolation)",
        key="strong-coupling rate")]
    # the leading-order formula at Q -> infinity, each level against its dropped terms
    rows = []
    for E in levels:
        r_lo, r_hi = rates["paper"][E]
        tol_E = dropped_terms(sc.A, sc.B, r_slow=r_hi, r_fast=r_lo) / formula[E]
        v, d = relative_verdict(formula[E], last[E], tol_E)
        rows.append((E, formula[E], v, d, tol_E))
    bad = [r for r in rows if r[2] != "reproduced"]
    root = math.sqrt(sc.B)
    claims.append(Claim(
        "supp. §II (coupled_system_phi period)", "An equivalent calculation to equation "
        "(time_period_calc) thus allows us to deduce T ≈ (1+eps)^2/(2 A^2 eps^2 "
        "(Phi_inf+Phi2+)) + (2Y*/A)(1/(1+Phi2-) - 1/(Phi_inf+Phi2+)), whenever eps = 1/B ≪ 1 "
        "and eps^-1/2 ≪ Y*",
        f"Q = {qs[-1]:g}: " + "; ".join(f"E = {E:g}: formula {f:.4g}, simulated "
                                       f"{last[E]:.4g}" for E, f, *_ in rows),
        "reproduced" if not bad else "differs",
        "; ".join(f"E = {E:g}: formula {d}" for E, _, _, d, _ in rows)
        + f" of the simulated period (the condition eps^-1/2 = {root:.3g} << Y* = "
          f"{sc.Y_star:g} does not hold at B = {sc.B:g})",
        max(abs(f / last[E] - 1) for E, f, *_ in rows),
        {"E": levels, "formula": [f for _, f, *_ in rows]},
        tolerance="the terms the leading-order derivation drops, per E: " + ", ".join(
            f"{100 * t:.2g} %" for *_, t in rows) + " (supp. eq. time_period_calc at the "
            "paper's rates)",
        key="eq. (coupled_period)"))
    return FigureResult("supp_coupled_system_phi", "Supplement eq. coupled_system_phi: the "
                        "rate of the synchronised pair (paper-send-signal, reduced model)",
                        claims, {"Q": qs, "periods": periods, "exact": exact,
                                 "formula": formula})
