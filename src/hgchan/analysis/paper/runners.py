"""One runner per figure of the paper and its supplement (see the package docstring).

Each runner takes :class:`~hgchan.analysis.paper.claims.Settings` and returns a
:class:`~hgchan.analysis.paper.claims.FigureResult`. They reuse the existing analyses:
:mod:`hgchan.analysis.compare` (both models on one scene, the reduced fit),
:mod:`hgchan.analysis.oscillators` (locking, fixed points, spectra of coupled
Brusselators), :mod:`hgchan.physics.periods` (the strong-coupling formula) and
:mod:`hgchan.link` (sending text).

Every number and every detail string of a row is formatted from this run's measurements;
each tolerance says where it comes from (the paper's wording, a figure's resolution, or the
size of the terms a leading-order derivation drops, computed at the row's parameters by
:func:`dropped_terms`).
"""

from __future__ import annotations

import math
import time
from typing import Any, Callable

import numpy as np

from hgchan.analysis.paper.claims import (Claim, FigureResult, PaperReport, Settings,
                                          relative_verdict)


def _period_and_spread(t: np.ndarray, y: np.ndarray, settle: float) -> tuple[float, float]:
    """Mean period of upward mean crossings after ``settle`` and its relative spread."""
    from hgchan.receiver import find_upward_crossings

    c = find_upward_crossings(t, y)
    d = np.diff(c[c >= settle])
    if d.size < 2:
        return math.nan, math.nan
    return float(d.mean()), float(d.std() / d.mean())


def brusselator_period(A: float, B: float, duration: float) -> float:
    """The settled period of one Brusselator (A, B) at rate 1 (the supplement's
    coupled_system with Q = 0), from crossings after a third of ``duration``."""
    from hgchan.analysis.oscillators import coupled_system_scene, measure_periods, simulate_state

    tr = simulate_state(coupled_system_scene(A, B, 1.0, 0.0), duration)
    return float(measure_periods(tr.t, tr.Y, duration / 3)[0])


def dropped_terms(A: float, B: float, r_slow: float = 1.0, r_fast: float = 1.0) -> float:
    r"""Time the leading-order period of a relaxation Brusselator leaves out (supplement eq.
    ``time_period_calc``): the slow branch starts at :math:`Y = 2\varepsilon^{-1/2}`, not 0
    (:math:`2\varepsilon^{-1/2}/(A r_{slow})`), and the run down the Y nullcline from
    :math:`X_{max} = (1+B)^2/(4A)` to :math:`\varepsilon^{-1/2}` takes
    :math:`\ln((X_{max}-A)/(\varepsilon^{-1/2}-A))/r_{fast}` (the "logarithmic correction");
    :math:`\varepsilon = 1/B`. The sum of their sizes, a yardstick for the formula's error.

    >>> round(dropped_terms(1.0, 15.0), 3)  # 2 sqrt(15) + ln(63/(sqrt(15) - 1))
    10.834
    """
    root = math.sqrt(B)
    x_max = (1 + B) ** 2 / (4 * A)
    log = math.log((x_max - A) / (root - A)) if root > A else math.nan
    return 2 * root / (A * r_slow) + abs(log) / r_fast


def _tol(x: float) -> str:
    return f"{100 * x:.2g} %"


WIDTH_TOL = 0.02
"""A width at a0 or a0/Phi_inf within 2 % of a0: at Phi_inf = 2, 4 % of the axis from a0/2 to
a0, inside the 5 % of an axis a curve is read to (docs/paper.md)."""
LOCK_TOL = 0.01
"""A period ratio locked at an integer within 1 % (docs/paper.md: 1 % for periods, the
resolution of the figures' period axes; a locked ratio is an integer to the crossings'
accuracy, ~1e-4)."""
LOCK_TEXT = (f"|T1/T2 - n| < {LOCK_TOL:g} for an integer n >= 2 (1 % for periods: the "
             "figures' resolution)")


# --------------------------------------------------------------------- equations

def equations(settings: Settings) -> FigureResult:
    """Closed-form claims: the single-oscillator period, the Hopf point, Q of the caption,
    the strong-coupling period, the stiff limit of the compression law, the Q >> 1
    timescale."""
    from hgchan.analysis.steady import steady_state
    from hgchan.physics.compression import compressed_polymer_fraction
    from hgchan.physics.kinetics import brusselator_jacobian
    from hgchan.physics.periods import single_oscillator_period, strong_coupling_period
    from hgchan.scenes import load_scene

    claims = []
    sc = load_scene("uncoupled")
    st = steady_state(sc, 0.0, duration=settings.n(400, 1500))
    # the main text prints (1+B)^2/4rA, the supplement derives (1+B)^2/(4 r A^2) (eq.
    # time_period_calc): alike at A = 1, a factor A apart elsewhere, so also at A = 2 with
    # the same B/A
    A2, B2 = 2.0, 2.0 * sc.B / sc.A
    sims = {(sc.A, sc.B): st.gel1.mean,
            (A2, B2): brusselator_period(A2, B2, settings.n(20, 40) * (1 + B2) ** 2
                                         / (4 * A2 * A2))}
    parts, printed_ok, derived_ok = [], [], []
    for (A_, B_), T_sim in sims.items():
        printed, derived = (1 + B_) ** 2 / (4 * A_), single_oscillator_period(A_, B_)
        tol = dropped_terms(A_, B_) / derived
        v_p, d_p = relative_verdict(T_sim, printed, tol)
        v_d, d_d = relative_verdict(T_sim, derived, tol)
        printed_ok.append(v_p == "reproduced")
        derived_ok.append(v_d == "reproduced")
        parts.append((A_, B_, T_sim, printed, derived, tol, d_p, d_d))
    if all(printed_ok):
        verdict = "reproduced"
        detail = "; ".join(f"A = {p[0]:g}: simulated {p[6]} of the formula" for p in parts)
    else:
        verdict = "differs"
        bad = [p for p, ok in zip(parts, printed_ok) if not ok]
        detail = ("; ".join(f"at A = {p[0]:g} the simulated period differs from the printed "
                            f"(1+B)^2/4rA = {p[3]:.4g} {p[6]}" for p in bad)
                  + ("; (1+B)^2/(4 r A^2) (supp. eq. time_period_calc) holds at every A: "
                     + ", ".join(f"{p[7]} at A = {p[0]:g}" for p in parts)
                     if all(derived_ok) else ""))
    claims.append(Claim(
        "eq. (period)", "These oscillations take the form of limit cycles whose approximate "
        "period is T ≈ (1+B)^2/4rA, when B/A ≫ 1",
        "; ".join(f"A = {p[0]:g}, B = {p[1]:g}: (1+B)^2/4rA = {p[3]:.4g}, (1+B)^2/(4rA^2) = "
                  f"{p[4]:.4g}, simulated single gel {p[2]:.4g}" for p in parts),
        verdict, detail, parts[0][2] / parts[0][4],
        {"A": [p[0] for p in parts], "B": [p[1] for p in parts],
         "simulated": [p[2] for p in parts], "printed": [p[3] for p in parts],
         "derived": [p[4] for p in parts]},
        tolerance=", ".join(f"{_tol(p[5])} at A = {p[0]:g}" for p in parts)
        + ": the terms the leading-order derivation drops (slow branch from 2 eps^-1/2, "
          "the logarithmic correction; supp. eq. time_period_calc)"))
    A = 1.0
    signs = []
    for B in (1 + A * A - 0.01, 1 + A * A + 0.01):
        signs.append(float(np.max(np.linalg.eigvals(brusselator_jacobian(A, B / A, A, B))
                                  .real)))
    ok = signs[0] < 0 < signs[1]
    claims.append(Claim(
        "eq. (brusselator)", "with a Hopf bifurcation where B = 1 + A^2 and the single fixed "
        "point becomes unstable", f"max Re lambda at B = 1 + A^2 -/+ 0.01: {signs[0]:+.4f}, "
        f"{signs[1]:+.4f}", "reproduced" if ok else "differs",
        "the fixed point (A, B/A) loses stability there" if ok else
        "max Re lambda does not change sign across B = 1 + A^2", signs[1],
        tolerance="the sign of max Re lambda on either side (exact)"))
    send = load_scene("paper-send-signal")
    q_phys = send.physical_coupling
    verdict = "reproduced" if abs(q_phys / 40.0 - 1) < 1e-9 else "cannot follow"
    claims.append(Claim(
        "fig. send_signal caption", "When solving the full equations, we take Da_I = 1, "
        "L = 25 a0 with t_diff = 0.125 t_pore. This leads to Q = 40",
        f"Q = (L/a0)(t_react/t_diff) = ell/(delta Da) = {send.ell:g}/({send.delta:g} x "
        f"{send.Da:g}) = {q_phys:g}", verdict,
        f"eq. (brusselator_coupled) defines Q = (L/a0) t_react/t_diff; with t_react/t_pore "
        f"= 1/Da and t_diff = delta t_pore that is {q_phys:g}, not 40"
        if verdict != "reproduced" else "", q_phys,
        tolerance="arithmetic on the stated definitions (exact)"))
    st = steady_state(send, 0.0, duration=settings.n(600, 2000))
    T = strong_coupling_period(0.0, A=send.A, B=send.B, Y_star=send.Y_star,
                               Phi_inf=send.Phi_inf, m=send.m)
    # paper weighting, E = 0, stiff: r- = (1 + 1)/2 below Y*, r+ = (Phi_inf + 1)/2 above
    r_lo, r_hi = 1.0, (send.Phi_inf + 1.0) / 2
    tol = dropped_terms(send.A, send.B, r_slow=r_hi, r_fast=r_lo) / T
    verdict, detail = relative_verdict(T, st.gel1.mean, tol)
    claims.append(Claim(
        "eq. (coupled_period)", "In the limit of strong coupling, equation (coupled_period) "
        "gives the oscillation period that both gels settle to",
        f"paper-send-signal, E = 0, Q = {send.Q:g}: formula {T:.4g}, simulated "
        f"{st.gel1.mean:.4g}", verdict, "formula " + detail + " of the simulated period",
        T / st.gel1.mean,
        tolerance=f"{_tol(tol)}: the terms the leading-order derivation drops at B = "
                  f"{send.B:g} (supp. eq. time_period_calc, rates r- = {r_lo:g}, "
                  f"r+ = {r_hi:g})", key="eq. (coupled_period)"))
    E, m = 0.2, 1e6
    phi = compressed_polymer_fraction(E, 1.5, m)
    verdict, detail = relative_verdict(phi, (1 + E) ** 3, 10.0 / m)
    claims.append(Claim(
        "eq. (phi0_compress)", "we restrict our attention to stiff gels with mu_s/Pi_0 ≫ 1, "
        "where equation (phi0_compress) implies that Phi2± are both (1+E)^3",
        f"Phi2+ at E = {E:g}, Phi_inf = 1.5, mu_s/Pi_0 = {m:g}: {phi:.6g}", verdict,
        detail + f" of (1+E)^3 = {(1 + E) ** 3:.6g}", phi,
        tolerance=f"10 Pi_0/mu_s = {10 / m:g} (the correction is first order in "
                  "Pi_0/mu_s)"))
    # Q = (L/a0) t_react/t_diff with t_diff = L^2/D_w: Q = 1 at t_react = a0 L / D_w
    D_w = 1e-9
    cases = [(a0, a0) for a0 in (1e-3, 1e-2)]
    times = [a0 * L / D_w for a0, L in cases]
    words = ["minutes" if 60 <= s < 3600 else "hours" if 3600 <= s < 86400 * 3 else
             "seconds" if s < 60 else "days" for s in times]
    ok = words == ["minutes", "hours"]
    claims.append(Claim(
        "eq. (Q >> 1)", "Q ≫ 1 when reaction timescale ≫ (10^9 m^-2 a0 L) s. For "
        "millimetre-scale systems, this requires reactions to occur on a timescale of "
        "minutes, or hours in the case of centimetre-scale systems",
        f"Q = 1 at t_react = a0 L/D_w (D_w = {D_w:g} m^2/s): a0 = L = 1 mm: {times[0]:.4g} s "
        f"({times[0] / 60:.3g} min); a0 = L = 1 cm: {times[1]:.4g} s "
        f"({times[1] / 3600:.3g} h)", "reproduced" if ok else "differs",
        f"from Q = (L/a0) t_react/t_diff, t_diff = L^2/D_w: {words[0]} and {words[1]}"
        + ("" if ok else " (not minutes and hours)"), times[0],
        tolerance="the order of magnitude (the paper's 'minutes', 'hours')"))
    return FigureResult("equations", "Closed-form claims (eq. period, Hopf, Q, "
                        "coupled_period, compression, the Q >> 1 timescale)", claims)


# --------------------------------------------------------------- figure 2 and compare

def peak_times(t: np.ndarray, y: np.ndarray, settle: float) -> np.ndarray:
    """Times of the maxima of ``y``, one per cycle: the largest sample between consecutive
    upward mean crossings after ``settle``, refined by a parabola through it and its
    neighbours.

    >>> t = np.linspace(0.0, 10.0, 2001)
    >>> np.round(peak_times(t, np.sin(2 * np.pi * t / 2.5), 0.0), 4).tolist()
    [3.125, 5.625]
    """
    from hgchan.receiver import find_upward_crossings

    c = find_upward_crossings(t, y)
    c = c[c >= settle]
    out = []
    for a, b in zip(c[:-1], c[1:]):
        idx = np.flatnonzero((t >= a) & (t < b))
        if idx.size == 0:
            continue
        i = int(idx[np.argmax(y[idx])])
        tp = float(t[i])
        if 0 < i < t.size - 1 and t[i - 1] < t[i] < t[i + 1]:
            x0, x1, x2 = t[i - 1:i + 2]
            y0, y1, y2 = y[i - 1:i + 2]
            den = (x0 - x1) * (x0 - x2) * (x1 - x2)
            a2 = (x2 * (y1 - y0) + x1 * (y0 - y2) + x0 * (y2 - y1)) / den
            a1 = (x2 * x2 * (y0 - y1) + x1 * x1 * (y2 - y0) + x0 * x0 * (y1 - y2)) / den
            if a2 < 0:
                tp = float(np.clip(-a1 / (2 * a2), x0, x2))
        out.append(tp)
    return np.asarray(out)


def downward_crossings(t: np.ndarray, y: np.ndarray, level: float) -> np.ndarray:
    """Times at which ``y`` falls through ``level`` (linear between samples).

    >>> downward_crossings(np.array([0.0, 1.0, 2.0, 3.0]), np.array([1.0, 0.0, 1.0, 0.0]),
    ...                    0.5).tolist()
    [0.5, 2.5]
    """
    above = y > level
    i = np.flatnonzero(above[:-1] & ~above[1:])
    dt, dy = t[i + 1] - t[i], y[i + 1] - y[i]
    with np.errstate(invalid="ignore", divide="ignore"):
        f = np.where(dy != 0, (level - y[i]) / dy, 0.0)
    return t[i] + f * dt


def phase_of(events: np.ndarray, reference: np.ndarray, period: float) -> float:
    """Mean lag of each event after the nearest reference event, in periods, wrapped to
    [-1/2, 1/2) (nan when either list is empty).

    >>> phase_of(np.array([1.2, 3.2]), np.array([1.0, 3.0]), 2.0)
    0.1
    """
    if events.size == 0 or reference.size == 0 or not period > 0:
        return math.nan
    lags = []
    for e in events:
        d = (e - reference) / period
        d = (d + 0.5) % 1.0 - 0.5
        lags.append(d[np.argmin(np.abs(d))])
    return float(np.round(np.mean(lags), 12))


def fundamental_lag(t: np.ndarray, a: np.ndarray, b: np.ndarray, period: float,
                    settle: float) -> float:
    """How far ``b`` lags ``a`` at the fundamental ``1/period``, in periods in [-1/2, 1/2):
    the phases of their Fourier coefficients over the whole periods after ``settle``
    (both resampled uniformly; nan without a whole period).

    >>> t = np.linspace(0.0, 50.0, 5001)
    >>> round(fundamental_lag(t, np.sin(t), np.sin(t - 1.0), 2 * np.pi, 0.0), 4)
    0.1592
    """
    from hgchan.analysis.oscillators import resample_uniform

    if not (period > 0 and math.isfinite(period)):
        return math.nan
    whole = math.floor((t[-1] - settle) / period)
    if whole < 1:
        return math.nan
    keep = (t >= settle) & (t <= settle + whole * period)
    tu, au = resample_uniform(t[keep], a[keep], n=4096 * whole)
    _, bu = resample_uniform(t[keep], b[keep], n=4096 * whole)
    e = np.exp(-2j * np.pi * tu / period)
    d = (np.angle(np.sum(au * e)) - np.angle(np.sum(bu * e))) / (2 * np.pi)
    return float((d + 0.5) % 1.0 - 0.5)


def line_spectrum(t: np.ndarray, y: np.ndarray, period: float, *, count: int = 12,
                  min_relative: float = 1e-2) -> dict[str, Any]:
    """The spectrum's strongest lines against the harmonics of ``1/period``.

    A Hann-windowed periodogram of ``y`` (one Welch segment: the finest resolution, the
    record's inverse length) and its ``count`` strongest maxima above ``min_relative`` of the
    largest; a line is *harmonic* when it lies within one frequency bin of an integer
    multiple of ``1/period``. A limit cycle has only harmonic lines; a quasi-periodic orbit
    has lines at combinations of two incommensurate frequencies, which are not all
    harmonics of one. ``conclusive``: the bin is at most a quarter of ``1/period`` (else
    every line lies near some harmonic).
    """
    from hgchan.analysis.oscillators import welch_psd

    s = welch_psd(t, y, segments=1)
    lines = s.dominant_periods(count, min_relative=min_relative)
    f0 = 1.0 / period
    df = s.resolution
    harmonic, other = [], []
    for p, w in lines:
        f = 1.0 / p if p > 0 and math.isfinite(p) else 0.0
        n = round(f / f0)
        (harmonic if n >= 1 and abs(f - n * f0) <= df else other).append((p, w))
    return {"spectrum": s, "lines": lines, "harmonic": harmonic, "other": other,
            "resolution": df, "conclusive": bool(df <= f0 / 4)}


def periodicity_verdict(spread: float, lines: dict[str, Any], period: float
                        ) -> tuple[str, str]:
    """The verdict on "quasiperiodicity in all cases" from the largest cycle-to-cycle
    spread of the located periods and the spectrum's lines (:func:`line_spectrum`):
    ``reproduced`` when a line lies off the harmonics of ``1/period``; ``differs`` (a limit
    cycle) when none does and the periods repeat to 1e-3; ``not reproduced yet`` when the
    spectrum's bin is too coarse to tell and the periods do not repeat that well."""
    other = lines["other"] if lines["conclusive"] else []
    limit = not other and math.isfinite(spread) and spread < 1e-3
    if not lines["conclusive"]:
        return ("differs" if limit else "not reproduced yet",
                f"the record is too short for the spectrum (bin {lines['resolution']:.2g} > "
                f"1/(4T)); the periods repeat to {spread:.1g}"
                + (": a limit cycle" if limit else ""))
    if other:
        return "reproduced", ("lines not at harmonics of 1/T: " + ", ".join(
            f"period {p:.4g} ({w:.1e})" for p, w in other) + ": quasi-periodic")
    if limit:
        return "differs", (f"a limit cycle, not quasi-periodicity: all "
                           f"{len(lines['harmonic'])} spectral lines of a1 are harmonics of "
                           f"1/T = 1/{period:.4g} within the resolution "
                           f"{lines['resolution']:.2g}, and the periods repeat to "
                           f"{spread:.1g}")
    return "differs", (f"near-periodic (spread {spread:.2g}) with only harmonic lines: "
                       "neither a clean limit cycle nor quasi-periodic on this record")


def settling(t: np.ndarray, w: np.ndarray, level: float, rtol: float = 0.01
             ) -> dict[str, float]:
    """How long ``w`` takes to settle onto its cycle: the upward crossings of ``level``
    (linear between samples), their intervals, the settled period (the median of the later
    half of the intervals), and the crossing from which every later interval is within
    ``rtol`` of it. ``settle_time`` is that crossing's time, ``settle_cycles`` the same in
    settled periods, ``unsettled`` the number of intervals before it, ``first_excess`` the
    first interval over the settled period - 1 (all nan with fewer than four crossings or
    when the last intervals do not settle).

    >>> t = np.linspace(0.0, 100.0, 100001)
    >>> s = settling(t, np.sin(2 * np.pi * t / 10.0), 0.5)  # crossings at 10/12 + 10 j
    >>> round(s["settle_time"], 3), round(s["settle_cycles"], 4), s["unsettled"]
    (0.833, 0.0833, 0.0)
    """
    nan = {"period": math.nan, "settle_time": math.nan, "settle_cycles": math.nan,
           "unsettled": math.nan, "first_excess": math.nan, "crossings": 0.0}
    up = downward_crossings(t, -np.asarray(w, dtype=float), -level)
    d = np.diff(up)
    if d.size < 3:
        return {**nan, "crossings": float(up.size)}
    T = float(np.median(d[d.size // 2:]))
    off = np.flatnonzero(np.abs(d / T - 1) > rtol)
    i = int(off[-1]) + 1 if off.size else 0
    if i > d.size - 2:  # fewer than two settled intervals at the end
        return {**nan, "crossings": float(up.size)}
    return {"period": T, "settle_time": float(up[i]), "settle_cycles": float(up[i] / T),
            "unsettled": float(i), "first_excess": float(d[0] / T - 1),
            "crossings": float(up.size)}


TRANSIENT_RTOL = 0.01
"""A period has settled within 1 % of its final value (docs/paper.md: 1 % is the
resolution the period panels give)."""


def transient_row(models: dict[str, tuple[np.ndarray, np.ndarray]], level: float,
                  rtol: float = TRANSIENT_RTOL) -> Claim:
    """compare_full_model's "the transient behaviour differs significantly": each model's
    settling (:func:`settling` of each gel's width through ``level``, the later gel), in
    its own settled periods. ``models`` maps a name to ``(t, width)``: the full model
    first, then the paper's reduced model (which decides the verdict), then any other.
    The transients differ significantly when the full model and the paper's reduced model
    settle at least one cycle apart: a settling time is a crossing, so it is resolved to one
    period."""
    stats: dict[str, dict[str, float]] = {}
    for name, (t, w) in models.items():
        per_gel = [settling(t, w[:, g], level, rtol) for g in range(w.shape[1])]
        stats[name] = max(per_gel, key=lambda s: (s["settle_cycles"]
                                                  if math.isfinite(s["settle_cycles"])
                                                  else math.inf))
    names = list(models)
    full, paper = stats[names[0]], stats[names[1]]
    gap = full["settle_cycles"] - paper["settle_cycles"]
    measured = "; ".join(
        f"{name}: settles at tau {s['settle_time']:.4g} = {s['settle_cycles']:.3g} of its "
        f"periods {s['period']:.4g} ({s['unsettled']:.0f} unsettled period(s) before; "
        f"first period {100 * s['first_excess']:+.2g} % off)" for name, s in stats.items())
    if not math.isfinite(gap):
        verdict = "not reproduced yet"
        detail = ("a model does not settle on this record: " + ", ".join(
            f"{n} ({s['crossings']:.0f} crossings)" for n, s in stats.items()
            if not math.isfinite(s["settle_cycles"])))
    else:
        when = "later" if gap > 0 else "earlier"
        verdict = "reproduced" if abs(gap) >= 1 else "differs"
        detail = (f"the full model settles {abs(gap):.2g} of a cycle {when} than the paper's "
                  "reduced model" + ("" if abs(gap) >= 1 else
                                     f"; both run at their settled period from reswelling "
                                     f"#{max(full['unsettled'], paper['unsettled']) + 1:.0f} "
                                     "(no significant difference in the transient)"))
    return Claim(
        "fig. compare_full_model", "but the transient behaviour differs significantly owing "
        "to reconfiguration of the gel, not captured in the reduced model", measured,
        verdict, detail, gap, {n: dict(s) for n, s in stats.items()},
        tolerance=f"one cycle between the settling of the full and the paper's reduced model "
                  f"(settled: every later period within {_tol(rtol)} of the final one, from "
                  "located reswelling crossings; a settling time is a crossing, resolved to "
                  "one period)")


def fig2_runs(settings: Settings) -> dict[str, Any]:
    """The runs behind figure 2, compare_full_model and the supplement's full_plot: the full
    model and the paper's reduced model (Q = 40) of ``paper-fig2`` (both gels free), the
    full model's profiles at each snapshot, the reduced model with the gap's storage and the
    reduced fit (:func:`full_plots` measures on them; tests replace them)."""
    from hgchan.analysis.compare import as_full, as_reduced, compare_models, fit_reduced
    from hgchan.channel import channel_for
    from hgchan.channel.full import FullChannel
    from hgchan.scenes import load_scene
    from hgchan.transmitter import StrainSchedule

    sc = load_scene("paper-fig2")
    duration = settings.fig2_duration
    cmp = compare_models(sc, duration=duration, Q=40.0, cells=settings.cells,
                         snapshot_dt=duration / 400.0)
    ch = FullChannel(as_full(sc), cells=settings.cells)
    profiles = [ch.profiles(cmp.full, k) for k in range(len(cmp.full.extra["snapshot_t"]))]
    storage = channel_for(as_reduced(sc, storage=True, Q=40.0), "reduced").transmit(
        StrainSchedule.constant(0.0, duration))
    fit = fit_reduced(sc, cmp.full_period, strain=0.0, full_trace=cmp.full,
                      duration=max(6 * cmp.full_period, 300.0) if settings.quick else None)
    return {"scene": sc, "duration": duration, "compare": cmp, "profiles": profiles,
            "storage": storage, "fit": fit}


def full_plots(settings: Settings) -> list[FigureResult]:
    """Figure 2 (full_plots), compare_full_model and the supplement's full_plot: one
    full-model run of ``paper-fig2`` (both gels free) serves all three
    (:func:`fig2_runs`)."""
    from hgchan.analysis.compare import steady_period

    runs = fig2_runs(settings)
    sc, duration, cmp = runs["scene"], runs["duration"], runs["compare"]
    settle = duration / 3
    full = cmp.full
    snaps = full.extra["snapshot_t"]
    profiles = runs["profiles"]

    # --- figure 2
    claims = []
    visits = []
    lo_w = 1.0 / sc.Phi_inf
    for gel in (0, 1):
        w = full.width[:, gel]
        band = np.where(w > 1 - WIDTH_TOL, 1, np.where(w < (1 + WIDTH_TOL) * lo_w, -1, 0))
        visits.append(int(np.count_nonzero(np.diff(band[band != 0]))))
    both = min(visits) >= 4
    claims.append(Claim(
        "fig. 2 (full_plots)", "Plots of the length of the two gels ... showing how the two "
        "gels shrink and reswell",
        f"gel 1 width {full.width[:, 0].min():.3f}..{full.width[:, 0].max():.3f} "
        f"({visits[0]} switches), gel 2 {full.width[:, 1].min():.3f}.."
        f"{full.width[:, 1].max():.3f} ({visits[1]} switches) in {duration:g} tau",
        "reproduced" if both else "differs",
        f"free gels (m = {sc.m:g}, E = {sc.E:g}) between a0 and a0/Phi_inf = {lo_w:g}"
        if both else f"a gel reaches both free widths fewer than 4 times ({min(visits)})",
        float(min(visits)),
        tolerance=f"each gel within {_tol(WIDTH_TOL)} of a0 and of a0/Phi_inf "
                  f"({_tol(WIDTH_TOL / (1 - lo_w))} of the width axis, inside the 5 % a "
                  "curve is read to on a figure) at least 4 times (two shrink-reswell "
                  "cycles)"))
    T, spread = _period_and_spread(full.t, full.width[:, 0], settle)
    claims.append(Claim(
        "fig. 2, §II.B", "it is clear from figure 2 ... that at least near-periodic solutions "
        "persist for long times",
        f"period of a1 {T:.4g} tau, cycle-to-cycle spread {100 * spread:.2g} % over tau "
        f"{settle:g}..{duration:g} (crossings of every integrator step)",
        "reproduced" if spread < 0.01 else "differs",
        f"{int((duration - settle) / T) if T > 0 else 0} periods measured", T,
        values={"spread": spread},
        tolerance="1 %: a spread a plot of the widths over many periods would show"))
    # the gels' length change against the peaks of Y (not its crossings: the gel switches
    # at Y = Y* by construction): the middle of each shrunk spell against the nearest peak
    y0 = full.extra["Y_walls"][:, 0]
    peaks = peak_times(full.t, y0, settle)
    mid = 0.5 * (1.0 + lo_w)
    shrink = downward_crossings(full.t, full.width[:, 0], mid)
    swell = downward_crossings(full.t, -full.width[:, 0], -mid)
    spells = np.array([(d + swell[swell > d][0]) / 2 for d in shrink
                       if d >= settle and np.any(swell > d)])
    length = float(np.mean([swell[swell > d][0] - d for d in shrink
                            if d >= settle and np.any(swell > d)]) / T) if spells.size \
        else math.nan
    lag = phase_of(spells, peaks, T)
    lag_down = phase_of(shrink[shrink >= settle], peaks, T)
    lag_up = phase_of(swell[swell >= settle], peaks, T)
    lag_f = fundamental_lag(full.t, y0, -full.width[:, 0], T, settle)
    claims.append(Claim(
        "§II.B (Yoshida)", "this qualitative behaviour seen in a single gel is captured here, "
        "with length changes occurring in phase with chemical concentration peaks",
        f"a1 shrinks {length - lag_up:.3f} periods before a peak of Y(x = 0) and reswells "
        f"{lag_up:+.3f} periods after it; the middle of the shrunk spell at {lag:+.3f} "
        f"periods ({peaks.size} peaks, {spells.size} spells); at the fundamental, -a1 lags "
        f"Y(0) by {lag_f:+.3f}",
        "reproduced" if abs(lag) <= 0.1 else "differs",
        ("the gel is at its smallest at the peaks of Y" if abs(lag) <= 0.1 else
         f"the gel shrinks when Y crosses Y* = {sc.Y_star:g} on the way up and reswells as "
         f"Y falls from its peak: the shrunk spell is centred {abs(lag):.2f} periods "
         f"{'after' if lag > 0 else 'before'} the peak (only the fundamentals are in "
         f"phase, to {abs(lag_f):.2f})"), lag,
        {"lag_shrink": lag_down, "lag_reswell": lag_up, "lag_fundamental": lag_f},
        tolerance="0.1 period: 'in phase' (Yoshida: 'zero phase difference') read off "
                  "figure 2's traces"))
    fig2 = FigureResult("fig2_full_plots", "Figure 2 (full_plots): widths, composition, Y "
                        "at both walls", claims,
                        {"t": full.t, "width": full.width, "Y_walls": full.extra["Y_walls"],
                         "snapshot_t": np.asarray(snaps), "profiles": profiles,
                         "ell": sc.ell, "period": T, "peaks": peaks, "spells": spells})

    # --- compare_full_model
    claims = []
    ratio = cmp.reduced_period / cmp.full_period
    red = runs["storage"]
    T_sto, _ = steady_period(red.t, red.width[:, 0], settle)
    sto_verdict, sto_detail = relative_verdict(T_sto, cmp.full_period, 0.10)
    if abs(ratio - 1) <= 0.05:
        verdict, detail = "reproduced", f"ratio {ratio:.3g}"
    elif sto_verdict == "reproduced":
        verdict = "cannot follow"
        detail = (f"the reduced period is {1 / ratio:.3g}x shorter; the reduced model with "
                  f"the water gap's storage added agrees ({sto_detail}): in a closed "
                  "container the gap stores the species the gels make, which eq. "
                  "(brusselator_coupled) leaves out (docs/design.md §5.7)")
    else:
        verdict, detail = "differs", f"ratio {ratio:.3g}; with storage {sto_detail}"
    claims.append(Claim(
        "fig. compare_full_model", "showing strong agreement with the full numerical result, "
        "capturing the period of oscillations accurately",
        f"full {cmp.full_period:.4g}, reduced (Q = 40) {cmp.reduced_period:.4g} "
        f"(ratio {ratio:.3g})", verdict, detail, ratio,
        tolerance="5 %: 'accurately'"))
    claims.append(Claim(
        "fig. compare_full_model (hgchan)", "the reduced model with the water gap's storage "
        "lumped onto the gels (not in the paper)", f"reduced with storage {T_sto:.4g} vs full "
        f"{cmp.full_period:.4g}", sto_verdict, sto_detail, T_sto / cmp.full_period,
        tolerance="10 %: Da = 1 is not small, so the gels lag their equilibrium",
        source="hgchan"))
    # transients: how long each model takes to settle onto its limit cycle, from the
    # located reswelling of each gel (the width is what reconfigures)
    lo_w = 1.0 / sc.Phi_inf
    widths = {"full": (full.t, full.width),
              "reduced (Q = 40)": (cmp.reduced.t, cmp.reduced.width),
              "reduced with storage": (red.t, red.width)}
    level = 0.5 * (1.0 + lo_w)
    transient = transient_row(widths, level)
    claims.append(transient)
    reswell = {name: downward_crossings(t, -w[:, 1], -level)
               for name, (t, w) in widths.items()}
    fit = runs["fit"]
    claims.append(Claim(
        "fig. compare_full_model (fit)", "reduced model fitted to the full period (hgchan "
        "compare --fit)", f"{fit.Q_message}; rate multiplier {fit.rate_scale:.4g}; then Y2 "
        f"lags Y(x = ell) by {fit.phase_lag:+.3f} periods",
        "reproduced" if fit.Q is not None else "cannot follow",
        "a Q that matches exists" if fit.Q is not None else
        "no Q matches; only a rate multiplier does", fit.rate_scale,
        tolerance="the fit's own (hgchan compare --fit)", source="hgchan"))
    compare = FigureResult("compare_full_model", "compare_full_model: Y at x = ell (full) "
                           "against Y2 (reduced, Q = 40)", claims,
                           {"t_full": full.t, "Y_full": full.extra["Y_walls"][:, 1],
                            "t_red": cmp.reduced.t, "Y_red": cmp.reduced.Y[:, 1],
                            "t_sto": red.t, "Y_sto": red.Y[:, 1],
                            "periods": {"full": cmp.full_period,
                                        "reduced": cmp.reduced_period,
                                        "storage": T_sto},
                            "reswell": reswell, "settling": transient.values})

    # --- supplement full_plot: X-Y at three points per gel and mid-water
    n = settings.cells
    points = {"gel 1, x/a1 = 1/6": n // 6, "gel 1, 1/2": n // 2, "gel 1, 5/6": 5 * n // 6,
              "water midpoint": n + n // 2, "gel 2, 1/6": 2 * n + n // 6,
              "gel 2, 1/2": 2 * n + n // 2, "gel 2, 5/6": 2 * n + 5 * n // 6}
    series = {name: (np.array([p["X"][i] for p in profiles]),
                     np.array([p["Y"][i] for p in profiles])) for name, i in points.items()}
    periods = {name: _period_and_spread(np.asarray(snaps), y, settle)[0]
               for name, (_, y) in series.items()}
    # cycle-to-cycle: the crossings of every integrator step, not the snapshots
    located = {"a1": full.width[:, 0], "a2": full.width[:, 1],
               "Y(x = 0)": full.extra["Y_walls"][:, 0],
               "Y(x = ell)": full.extra["Y_walls"][:, 1]}
    spreads = {k: _period_and_spread(full.t, v, settle) for k, v in located.items()}
    worst = max((s for _, s in spreads.values()), default=math.nan)
    late = full.t >= settle
    lines = line_spectrum(full.t[late], full.width[late, 0], T, count=20, min_relative=1e-3)
    verdict, detail = periodicity_verdict(worst, lines, T)
    claims = [Claim(
        "supp. fig. full_plot", "phase-plane plots of the full numerical solution ... at "
        "three equally-spaced points in both left- and right-hand gels and at the midpoint "
        "in the fluid, showing quasiperiodicity in all cases",
        "periods at the seven points " + ", ".join(f"{p:.4g}" for p in periods.values())
        + f" tau; cycle-to-cycle spread of a1, a2, Y(0), Y(ell) at most {worst:.2g}; "
        f"{len(lines['harmonic'])} harmonic and {len(lines['other'])} other spectral lines "
        f"of a1 (bin {lines['resolution']:.2g}, 1/T = {1 / T:.3g})",
        verdict, detail, worst,
        {"points": list(periods), "periods": list(periods.values()),
         "spreads": {k: s for k, (_, s) in spreads.items()},
         "lines": [[p, w] for p, w in lines["lines"]],
         "other_lines": [[p, w] for p, w in lines["other"]]},
        tolerance="the 20 strongest lines above 1e-3 of the largest; harmonic within one "
                  "bin of n/T; a limit cycle repeats its period to 1e-3 or better"),
        Claim("supp. fig. full_plot (hgchan)", "one period shared by the seven points (the "
              "gels lock)", "periods " + ", ".join(f"{p:.4g}" for p in periods.values()),
              "reproduced" if max(periods.values()) / min(periods.values()) - 1 < 0.01
              else "differs", f"from the {len(snaps)} snapshots of the run",
              max(periods.values()) / min(periods.values()) - 1,
              tolerance=f"1 % (the snapshots are {duration / max(1, len(snaps)):.3g} tau "
                        f"apart, {duration / max(1, len(snaps)) / T:.2g} of a period)",
              source="hgchan")]
    s = lines["spectrum"]
    full_plot = FigureResult("supp_full_plot", "Supplement full_plot: phase planes of the "
                             "full model", claims, {"series": series, "t": full.t,
                                                    "width": full.width,
                                                    "psd_f": s.frequency, "psd": s.psd,
                                                    "period": T})
    return [fig2, compare, full_plot]


# ------------------------------------------------------------------------ vary_q

def vary_q(settings: Settings) -> FigureResult:
    """The reduced model of ``paper-vary-q`` over Q: independent, locked, shared periods."""
    from hgchan.analysis.oscillators import measure_periods, simulate_state
    from hgchan.physics.compression import compressed_polymer_fraction
    from hgchan.physics.periods import strong_coupling_period
    from hgchan.scenes import load_scene

    sc = load_scene("paper-vary-q")
    qs = ([0.0, 0.01, 0.1, 1.0, 10.0, 100.0] if settings.quick
          else [0.0, *np.logspace(-3, 2, 16).tolist()])
    duration = settings.n(400, 1500)
    rows = []
    traces = {}
    for q in qs:
        tr = simulate_state(sc.replace(Q=float(q)), duration)
        T1, T2, *_ = measure_periods(tr.t, tr.Y, duration / 3)
        rows.append((float(q), T1, T2))
        traces[float(q)] = tr
    T1_0, T2_0 = rows[0][1], rows[0][2]
    r0 = T1_0 / T2_0
    claims = [Claim(
        "fig. vary_q", "When Q = 0, both reactions occur independently, with the two "
        "systems exhibiting different periods", f"T1 = {T1_0:.4g}, T2 = {T2_0:.4g} "
        f"(T1/T2 = {r0:.3f})", "reproduced" if abs(r0 - 1) > 0.01 else "differs",
        f"the periods differ by {100 * abs(r0 - 1):.3g} %", r0,
        tolerance="differ by more than 1 % (the figure's resolution)")]
    locked = [(q, a / b) for q, a, b in rows[1:] if math.isfinite(a / b) and a / b > 1.5
              and abs(a / b - round(a / b)) < LOCK_TOL]
    claims.append(Claim(
        "fig. vary_q", "As the strength of coupling increases, the periods synchronise as "
        "integer multiples of each other",
        ", ".join(f"T1/T2 = {r:.3f} at Q = {q:g}" for q, r in locked)
        or "no integer ratio > 1 on the grid: " + ", ".join(
            f"{a / b:.3f} at Q = {q:g}" for q, a, b in rows[1:]),
        "reproduced" if locked else "differs",
        f"{len(locked)} grid point(s) locked at an integer n >= 2", locked[0][1] if locked
        else None, tolerance=LOCK_TEXT))
    qb, T1b, T2b = rows[-1]
    between = min(T1_0, T2_0) < T1b < max(T1_0, T2_0)
    eq = abs(T1b / T2b - 1) < 1e-3
    claims.append(Claim(
        "fig. vary_q", "before equalising at an intermediate value between the natural "
        "periods of each oscillator", f"Q = {qb:g}: T1 = {T1b:.4g}, T2 = {T2b:.4g}",
        "reproduced" if between and eq else "differs",
        f"natural periods {min(T1_0, T2_0):.4g}..{max(T1_0, T2_0):.4g}; the shared period "
        f"{'lies' if between else 'does not lie'} between them, T1/T2 - 1 = "
        f"{T1b / T2b - 1:.1e}", T1b,
        tolerance="T1 = T2 within 1e-3 (the located crossings' accuracy) and strictly "
                  "between the Q = 0 periods"))
    T = strong_coupling_period(sc.E, A=sc.A, B=sc.B, Y_star=sc.Y_star, Phi_inf=sc.Phi_inf,
                               m=sc.m)
    phi_lo, phi_hi = (compressed_polymer_fraction(sc.E, p0, sc.m) for p0 in (1.0, sc.Phi_inf))
    r_lo, r_hi = (1.0 + phi_lo) / 2, (sc.Phi_inf + phi_hi) / 2
    tol = dropped_terms(sc.A, sc.B, r_slow=r_hi, r_fast=r_lo) / T
    verdict, detail = relative_verdict(T, T1b, tol)
    claims.append(Claim(
        "eq. (coupled_period) at B = 5 (hgchan)", f"the strong-coupling formula where the "
        f"paper does not apply it (E = {sc.E:g}, m = {sc.m:g}, B = {sc.B:g} is not >> 1)",
        f"formula {T:.4g} (Phi2- = {phi_lo:.4g}, Phi2+ = {phi_hi:.4g}), simulated {T1b:.4g}",
        verdict, "formula " + detail, T / T1b, source="hgchan",
        tolerance=f"{_tol(tol)}: the terms the leading-order derivation drops at B = "
                  f"{sc.B:g}"))
    with np.errstate(divide="ignore"):
        a2 = 1.0 / ((1.0 - np.float64(1.0)) * phi_lo)
    claims.append(Claim(
        "fig. vary_q caption", "the second gel is compressed with E = 1 and mu_s/Pi_0 = 100",
        f"eq. (ai) at E = 1: a2 = a0/((1-E) Phi2) = {a2:g} a0", "cannot follow"
        if not math.isfinite(a2) else "reproduced",
        "a2 is infinite and the coupling into gel 2 (Q a0/a2) vanishes; this run uses "
        f"E = {sc.E:g} (docs/design.md §5.3)", tolerance="arithmetic on eq. (ai) (exact)"))
    return FigureResult("vary_q", f"vary_q: the reduced model over Q (paper-vary-q, E = "
                        f"{sc.E:g})", claims,
                        {"rows": rows, "traces": {q: (t.t, t.X, t.Y)
                                                  for q, t in traces.items()}})


# ------------------------------------------------------------------- send_signal

def send_signal(settings: Settings) -> FigureResult:
    """PRR through the reduced model, and through the full model at the paper's dtau and
    at the dtau the full model needs."""
    from hgchan.effects import counterpart
    from hgchan.link import send
    from hgchan.physics.periods import strong_coupling_period
    from hgchan.protocols import load_protocol
    from hgchan.scenes import load_scene

    sc = load_scene("paper-send-signal")
    pr = load_protocol("paper-ternary")
    levels = np.asarray(pr.levels, dtype=float)
    half = float(np.min(np.diff(np.sort(levels)))) / 2
    claims = []
    red = send("PRR", sc, pr)
    err = float(np.nanmax(np.abs(red.decoded.strain - levels[red.sent_symbols])))
    ok = red.symbol_errors == 0 and err < half
    claims.append(Claim(
        "fig. send_signal", "This signal is reproduced near-perfectly from a solution to the "
        "gel system modelled by coupled oscillators",
        f"{red.text} -> {red.decoded_text}, {red.symbol_errors}/{len(red.sent_symbols)} "
        f"symbol errors, max |E-hat - E| = {err:.3f}", "reproduced" if ok else "differs",
        f"largest strain error {err / half:.2g} of the half level spacing", err,
        {"decoded": red.decoded_text,
         "sent_levels": [float(levels[k]) for k in red.sent_symbols],
         "periods": [float(p) for p in red.decoded.periods]},
        tolerance=f"'near-perfectly': no symbol error and every estimate within half the "
                  f"level spacing ({half:g})"))
    full_sc, _ = counterpart(sc, "full")
    opts = {"cells": settings.cells}
    at250 = send("PRR", full_sc, pr, model="full", **opts)
    T_full = strong_coupling_period(0.0, A=sc.A, B=sc.B, Y_star=sc.Y_star,
                                    Phi_inf=sc.Phi_inf, m=sc.m, weighting="storage",
                                    ell=sc.ell)
    per_symbol = 3  # whole periods per symbol, so that each window settles and measures
    dtau = float(math.ceil(per_symbol * T_full / 100) * 100)
    slow_pr = load_protocol("paper-ternary", {"dtau": dtau})
    long = send("PRR", full_sc, slow_pr, model="full", decoder="formula-storage", **opts)
    # the full model's period at E = 0, measured in the long run's E = 0 windows
    sent = [float(levels[k]) for k in long.sent_symbols]
    zero = [float(p) for p, e in zip(long.decoded.periods, sent)
            if e == 0.0 and math.isfinite(p)]
    T_meas = float(np.mean(zero)) if zero else math.nan
    if at250.symbol_errors == 0:
        verdict, detail = "reproduced", "every symbol decoded"
    elif math.isfinite(T_meas) and T_meas > pr.dtau:
        verdict = "cannot follow"
        detail = (f"the full model's period at these groups is {T_meas:.4g} tau (measured "
                  f"in the E = 0 windows of the dtau = {dtau:g} run; storage-weighted "
                  f"formula {T_full:.4g}), longer than the {pr.dtau:g}-tau symbol: no "
                  "period fits in a symbol")
    else:
        verdict = "differs"
        detail = (f"{at250.symbol_errors} symbol errors though the full model's period "
                  f"({T_meas:.4g} tau) fits in a symbol")
    claims.append(Claim(
        "fig. send_signal", "this same expression, applied to a numerical solution of the "
        "full system of governing equations, is seen to give an accurate prediction of the "
        "forcing signal",
        f"dtau = {pr.dtau:g}: {at250.decoded_text!r}, {at250.symbol_errors}/"
        f"{len(at250.sent_symbols)} symbol errors", verdict, detail,
        float(at250.symbol_errors), {"full_period_measured": T_meas,
                                     "full_period_formula": T_full},
        tolerance="'accurate prediction': no symbol error"))
    claims.append(Claim(
        "fig. send_signal (hgchan)", f"full model at the dtau it needs ({per_symbol} "
        f"storage-weighted periods: dtau = {dtau:g}), formula-storage decoder",
        f"{long.text} -> {long.decoded_text}, {long.symbol_errors}/{len(long.sent_symbols)} "
        "symbol errors", "reproduced" if long.symbol_errors == 0 else "differs",
        "the paper's groups decode when each symbol holds full periods"
        if long.symbol_errors == 0 else f"symbols lost even at {per_symbol} periods per symbol",
        float(long.symbol_errors), tolerance="no symbol error", source="hgchan"))
    from hgchan.decoder import make_decoder

    data = {}
    for key, tx, decoder, scene, protocol in (
            ("reduced", red, "formula", sc, pr), ("full_250", at250, "formula", full_sc, pr),
            ("full_long", long, "formula-storage", full_sc, slow_pr)):
        # the period each window measured against the decoder's formula at the level sent
        formula = make_decoder(decoder, scene, protocol).period_of_strain
        sent = [float(levels[k]) for k in tx.sent_symbols]
        data[key] = {"t": tx.trace.t, "width": tx.trace.receiver_width,
                     "switch_times": np.asarray(tx.schedule.switch_times),
                     "levels": np.asarray(tx.schedule.levels),
                     "estimate": np.asarray(tx.decoded.strain), "dtau": tx.protocol.dtau,
                     "periods": np.asarray(tx.decoded.periods, dtype=float),
                     "sent": np.asarray(sent), "decoder": decoder,
                     "formula": {float(e): float(formula(float(e))) for e in levels}}
    return FigureResult("send_signal", "send_signal: PRR through the reduced and the full "
                        "model", claims, data)


# ------------------------------------------------------------- supplement figures

def phase_plot(settings: Settings) -> FigureResult:
    """The supplement's phase_plot (A = 1, B = 5: nullclines, the fixed point, sample
    trajectories) and the turning points of the relaxation cycle at B = 50."""
    from hgchan.analysis.oscillators import coupled_system_scene, simulate_state

    A, B = 1.0, 5.0
    sc = coupled_system_scene(A, B, 1.0, 0.0)
    starts = [(0.0, 0.0), (A, B / A + 0.5), (4.0, 0.5), (0.3, 7.0)]
    duration = 30.0
    trajectories = []
    for X0, Y0 in starts:
        tr = simulate_state(sc, duration, [X0, Y0, X0, Y0])
        trajectories.append((tr.X[:, 0], tr.Y[:, 0]))
    # the relaxation cycle's turning points (supplement §I, items 2-4), eps = 1/B
    Bb = 50.0
    eps = 1.0 / Bb
    T0 = (1 + Bb) ** 2 / (4 * A * A)
    tr = simulate_state(coupled_system_scene(A, Bb, 1.0, 0.0), 6 * T0, [A, Bb / A + 1, A,
                                                                          Bb / A + 1],
                        rtol=1e-9)
    late = tr.t >= 3 * T0
    t, X, Y = tr.t[late], tr.X[late, 0], tr.Y[late, 0]
    iy = int(np.argmax(Y))
    ix = int(np.argmax(X))
    # where the slow branch reaches the fold of the X nullcline, Y_fold = (1+B)^2/(4A)
    # (exact for the nullcline Y = ((1+B)X - A)/X^2): X as Y rises through it
    y_fold = (1 + Bb) ** 2 / (4 * A)
    up = np.flatnonzero((Y[:-1] < y_fold) & (Y[1:] >= y_fold))
    if up.size:
        i = int(up[0])
        x_fold = float(X[i] + (y_fold - Y[i]) / (Y[i + 1] - Y[i]) * (X[i + 1] - X[i]))
    else:
        x_fold = math.nan
    # the run down the Y nullcline leaves it at X = Y: the first X = Y after X's maximum
    after = np.arange(ix, X.size - 1)
    cross = after[(X[after] - Y[after] > 0) & (X[after + 1] - Y[after + 1] <= 0)]
    if cross.size:
        j = int(cross[0])
        f = (X[j] - Y[j]) / ((X[j] - Y[j]) - (X[j + 1] - Y[j + 1]))
        xy = float(X[j] + f * (X[j + 1] - X[j]))
        # where the fast jump lands on the X nullcline: the minimum of X after it
        k = j + int(np.argmin(X[j:j + max(2, (X.size - j) // 3)]))
        y_land = float(Y[k])
    else:
        xy, y_land = math.nan, math.nan
    rows = [("the cycle's largest Y (past the fold)", float(Y[iy]),
             (1 + eps) ** 2 / (4 * eps ** 2 * A), "(1+eps)^2/(4 eps^2 A)"),
            ("X as Y rises through the fold's height", x_fold, 2 * eps * A, "2 eps A"),
            ("X where the jump meets the Y nullcline (max X)", float(X[ix]),
             (1 + eps) ** 2 / (4 * eps ** 2 * A), "(1+eps)^2/(4 eps^2 A)"),
            ("X = Y where the path leaves the Y nullcline", xy, eps ** -0.5, "eps^-1/2"),
            ("Y where it rejoins the X nullcline", y_land, 2 * eps ** -0.5, "2 eps^-1/2")]
    tol = math.sqrt(eps)
    rel = [m / p - 1 for _, m, p, _ in rows]
    bad = [r for r, e in zip(rows, rel) if not (math.isfinite(e) and abs(e) <= tol)]
    claims = [Claim(
        "supp. §I (turning points)", "the turning point on the nullcline is reached, at "
        "X ≈ 2 eps A, Y ≈ (1+eps)^2/(4 eps^2 A) ... intersects the Y nullcline at "
        "X ≈ (1+eps)^2/(4 eps^2 A) ... no longer stable, at the point X = Y = eps^-1/2 ... "
        "we rejoin ... at approximately Y = 2 eps^-1/2",
        f"A = {A:g}, B = {Bb:g} (eps = {eps:g}): " + "; ".join(
            f"{name} {m:.4g} vs {expr} = {p:.4g} ({100 * e:+.1f} %)"
            for (name, m, p, expr), e in zip(rows, rel)),
        "reproduced" if not bad else "differs",
        "every turning point within the tolerance" if not bad else
        "outside the tolerance: " + "; ".join(
            f"{name} ({100 * (m / p - 1):+.1f} %)" for name, m, p, _ in bad),
        max(abs(e) for e in rel) if all(math.isfinite(e) for e in rel) else None,
        {"rows": [[name, m, p] for name, m, p, _ in rows]},
        tolerance=f"eps^1/2 = {_tol(tol)}: leading order in eps (the paper's '≈'; the "
                  "nullclines' corrections are O(eps^1/2) relative)")]
    return FigureResult("supp_phase_plot", f"Supplement phase_plot: the Brusselator, A = "
                        f"{A:g}, B = {B:g}", claims,
                        {"A": A, "B": B, "trajectories": trajectories,
                         "cycle": (X, Y), "cycle_B": Bb})


SYNC_EXPONENT = 0.5
"""The gap X1 - X2 must fall at least as Q^-1/2 over the largest couplings: on the
synchronised manifold it is O(1/Q) (the coupling 2Q(X1 - X2) balances the rate difference
of order one), so half that exponent."""


def single_oscillator_row(rows: list[tuple], sync: dict[float, float]) -> Claim:
    """chaos_plot's "at large Q, a single oscillator with X1 = X2 and Y1 = Y2": one shared
    period at the largest Q (T1 = T2 within 1e-3), and the largest gap between the gels
    (relative to gel 1's swing, from ``sync``) falling toward zero: its exponent over the
    two largest Q at least :data:`SYNC_EXPONENT`."""
    claim = ("At large Q, the system functions as a single oscillator with X1 = X2 and "
             "Y1 = Y2")
    tolerance = (f"T1 = T2 within 1e-3 (the located crossings' accuracy); the gap falling "
                 f"at least as Q^-{SYNC_EXPONENT:g} over the two largest Q (it is O(1/Q) on "
                 "the synchronised manifold)")
    q, T1, T2 = rows[-1][:3]
    if not math.isfinite(T1 / T2):
        return Claim("supp. fig. chaos_plot", claim, f"Q = {q:g}: no oscillation", "differs",
                     "the oscillation has died at the largest Q", tolerance=tolerance)
    q0 = rows[-2][0]
    g0, g1 = sync.get(q0, math.nan), sync.get(q, math.nan)
    p = (-math.log(g1 / g0) / math.log(q / q0) if g0 > 0 and g1 > 0 and q > q0 > 0
         else math.nan)
    shared = abs(T1 / T2 - 1) < 1e-3
    falling = math.isfinite(p) and p >= SYNC_EXPONENT
    gaps = ", ".join(f"{100 * g:.2g} % at Q = {x:g}" for x, g in sync.items() if x >= 1)
    return Claim(
        "supp. fig. chaos_plot", claim,
        f"Q = {q:g}: T1 = {T1:.4g}, T2 = {T2:.4g}; largest |X1 - X2|, |Y1 - Y2| over gel 1's "
        f"swing: {gaps}", "reproduced" if shared and falling else "differs",
        (f"T1/T2 - 1 = {T1 / T2 - 1:.1e}; the gap falls as Q^-{p:.2g} from Q = {q0:g} to "
         f"{q:g} (at Q = {q:g} still {100 * g1:.2g} % of the swing: X1 = X2 only as "
         "Q -> infinity)") if shared and falling else
        (f"T1/T2 - 1 = {T1 / T2 - 1:.1e}" if not shared else
         f"the gap does not fall toward zero (exponent {p:.2g} from Q = {q0:g} to {q:g})"),
        T1 / T2, {"Q": list(sync), "gap": list(sync.values()), "exponent": p},
        tolerance=tolerance)


def chaos_plot(settings: Settings) -> FigureResult:
    """The supplement's coupled_system (A = 1, B = 3, k = 5) as Q grows, with the PSD."""
    from hgchan.analysis.oscillators import (coupled_system_scene, measure_periods,
                                             simulate_state, welch_psd)

    k = 5.0
    qs = [0.0, 0.1, 0.5, 2.0, 10.0, 30.0] if settings.quick else [
        0.0, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 100.0]
    duration = settings.n(300, 1000)
    settle = duration / 2
    rows, traces, spectra, sync = [], {}, {}, {}
    for q in qs:
        tr = simulate_state(coupled_system_scene(1.0, 3.0, k, q), duration)
        T1, T2, *_ = measure_periods(tr.t, tr.Y, settle)
        late = tr.t >= settle
        broad, off = math.nan, math.nan
        if np.ptp(tr.Y[late, 0]) > 1e-6:
            s = welch_psd(tr.t[late], tr.Y[late, 0], segments=4)
            broad = s.broadband_fraction()
            spectra[q] = (s.period, s.psd)
            if math.isfinite(T1):
                ls = line_spectrum(tr.t[late], tr.Y[late, 0], T1, count=20,
                                   min_relative=1e-3)
                off = len(ls["other"]) if ls["conclusive"] else math.nan
        rows.append((q, T1, T2, broad, off))
        traces[q] = (tr.t, tr.X, tr.Y)
        # how far the gels are from X1 = X2, Y1 = Y2: the largest gap over the settled
        # record, relative to gel 1's swing
        sync[q] = max(float(np.max(np.abs(V[late, 0] - V[late, 1])) / np.ptp(V[late, 0]))
                      if np.ptp(V[late, 0]) > 0 else math.nan for V in (tr.X, tr.Y))
    r0 = rows[0][1] / rows[0][2]
    claims = [Claim(
        "supp. fig. chaos_plot", "When Q = 0 the two oscillators behave independently as "
        "separate Brusselators each in R^2, with corresponding limit cycles traversed at "
        "different rates", f"T1/T2 = {r0:.4f}",
        "reproduced" if abs(r0 / k - 1) < 1e-3 else "differs",
        f"the rate ratio k = {k:g} sets T1/T2 (time rescaling)", r0,
        tolerance="T1/T2 = k to 1e-3 (a rate only rescales time; crossing interpolation)")]
    middle = [(q, T1 / T2, b) for q, T1, T2, b, _ in rows[1:-1]]
    integer = [(q, r) for q, r, _ in middle if math.isfinite(r) and r > 1.5
               and abs(r - round(r)) < LOCK_TOL]
    unlocked = [(q, r) for q, r, _ in middle if math.isfinite(r) and r > 1.5]
    claims.append(Claim(
        "supp. fig. chaos_plot", "As Q is increased, there is apparent quasiperiodicity for "
        "each oscillator, with the periods of each being in a fixed integer ratio",
        ", ".join(f"T1/T2 = {r:.3f} at Q = {q:g}" for q, r, _ in middle),
        "reproduced" if integer else "differs",
        (f"integer ratios at Q = {', '.join(f'{q:g}' for q, _ in integer)}" if integer
         else "no integer ratio >= 2 between Q = 0 and the largest Q" + (
             f": T1/T2 runs from {max(r for _, r in unlocked):.3f} to "
             f"{min(r for _, r in unlocked):.3f} over Q = {unlocked[0][0]:g}.."
             f"{unlocked[-1][0]:g} before the periods equalise" if unlocked else "")),
        float(len(integer)), tolerance=LOCK_TEXT))
    broad = [(q, b, o) for q, _, _, b, o in rows[1:-1] if math.isfinite(b)]
    worst = max(broad, key=lambda x: x[1]) if broad else (math.nan, math.nan, math.nan)
    chaotic = math.isfinite(worst[1]) and worst[1] > 0.05
    quasi = [q for q, _, o in broad if math.isfinite(o) and o > 0]
    if chaotic:
        verdict = "reproduced"
        detail = f"a continuum at Q = {worst[0]:g} ({worst[1]:.2g} of the power off the lines)"
    elif quasi:
        verdict = "reproduced"
        detail = (f"quasi-periodic at Q = {', '.join(f'{q:g}' for q in quasi)} (lines off the "
                  f"harmonics of 1/T1); no continuum at any Q (at most {worst[1]:.2g} of the "
                  "power off the 20 strongest lines): the chaos stays 'potential'")
    else:
        verdict = "differs"
        detail = (f"line spectra of one period at every Q of the grid (at most "
                  f"{worst[1]:.2g} of the power off the lines): neither quasi-periodic nor "
                  "chaotic")
    claims.append(Claim(
        "supp. fig. chaos_plot caption", "a power spectral density plot ... showing the "
        "breakdown of periodic limit cycle dynamics when Q = 0 into quasiperiodicity with "
        "potential chaos in the form of a strange attractor as Q is increased",
        "PSD of Y1, lines off the harmonics of 1/T1 and broadband share: " + ", ".join(
            f"{o:g} and {b:.2g} at Q = {q:g}" for q, b, o in broad), verdict, detail,
        worst[1], {"Q": [q for q, _, _ in broad], "broadband": [b for _, b, _ in broad],
                   "other_lines": [o for _, _, o in broad]},
        tolerance="quasi-periodic: a line (above 1e-3 of the strongest) more than one bin "
                  "off every harmonic of 1/T1 (the spectrum's resolution); a continuum: over "
                  "5 % of the power farther than 3 bins from the 20 strongest lines (hgchan's "
                  "threshold: the paper gives no measure of chaos; the limit cycle at Q = 0 "
                  f"has {rows[0][3]:.2g} there)"))
    claims.append(single_oscillator_row(rows, sync))
    return FigureResult("supp_chaos_plot", "Supplement chaos_plot: coupled_system, A = 1, "
                        "B = 3, k = 5", claims,
                        {"rows": rows, "traces": traces, "spectra": spectra})


def approx_compare(settings: Settings) -> FigureResult:
    r"""The supplement's approx_compare_plot: eq. ``y10y20`` (gel 1's slow branch and gel 2's
    successive fast periods, each from :math:`2\varepsilon^{-1/2}`) against the simulated
    Y1, Y2 over one period T1 at Q = 2.5 eps^2 (A = 1, eps = 1/50, k = 10)."""
    from hgchan.analysis.oscillators import coupled_system_scene, simulate_state
    from hgchan.physics.locking import fast_period, locking_ratio, slow_branch, y_hat, y_max

    A, B, k = 1.0, 50.0, 10.0
    eps = 1.0 / B
    Q = 2.5 * eps ** 2
    duration = settings.n(4000, 15000)
    tr = simulate_state(coupled_system_scene(A, B, k, Q), duration, rtol=1e-7)
    t, X, Y = tr.t, tr.X, tr.Y
    start = 2.0 / math.sqrt(eps)
    # gel 1 joins its slow branch where Y1 rises through 2 eps^-1/2 (the approximation's
    # start): the last whole cycle between two such times
    up = np.flatnonzero((Y[:-1, 0] < start) & (Y[1:, 0] >= start) & (t[1:] > duration / 3))
    pred = locking_ratio(Q, k, A, eps)
    T2 = fast_period(Q, k, A, eps)
    ymax = y_max(A, eps)
    if up.size < 2:
        claim = Claim(
            "supp. fig. approx_compare_plot", "some sample solutions are plotted in figure "
            "approx_compare_plot, showing good agreement with the full solutions",
            "fewer than two settled cycles of gel 1", "differs", "no cycle to compare",
            tolerance="5 % of Y_max")
        return FigureResult("supp_approx_compare", "Supplement approx_compare_plot", [claim])
    i0, i1 = int(up[-2]), int(up[-1])
    t0 = float(t[i0] + (start - Y[i0, 0]) / (Y[i0 + 1, 0] - Y[i0, 0]) * (t[i0 + 1] - t[i0]))
    t1 = float(t[i1] + (start - Y[i1, 0]) / (Y[i1 + 1, 0] - Y[i1, 0]) * (t[i1 + 1] - t[i1]))
    T1 = t1 - t0
    n = int(pred.n) if math.isfinite(pred.n) else 1
    span = min(T1, n * T2)
    keep = (t >= t0) & (t <= t0 + span)
    tt = t[keep] - t0
    m = np.minimum(np.floor(tt / T2), n - 1).astype(int)
    y1a, y2a = np.empty_like(tt), np.empty_like(tt)
    for j in range(n):  # the j-th fast period starts from Y^(j) and 2 eps^-1/2
        seg = m == j
        y1a[seg], y2a[seg] = slow_branch(tt[seg] - j * T2, Q, k, A,
                                         float(y_hat(j, Q, k, A, eps, T2)), start)
    # on the slow branches only (X ~ eps A there), and away from the approximation's jumps
    # (within 5 % of T2 of a segment's end the two jump at slightly different times)
    phase = tt / T2 - m
    clear = (phase > 0.05) & (phase < 0.95)
    slow1 = (X[keep, 0] < 4 * eps * A) & clear
    slow2 = (X[keep, 1] < 4 * eps * A) & clear
    dev1 = float(np.max(np.abs(Y[keep, 0] - y1a)[slow1])) / ymax if slow1.any() else math.nan
    dev2 = float(np.max(np.abs(Y[keep, 1] - y2a)[slow2])) / ymax if slow2.any() else math.nan
    # gel 2's jumps (Y2 falling through Y_max/2) against j T2
    jumps = downward_crossings(tt, Y[keep, 1], ymax / 2)
    shift = float(np.max(np.abs(jumps - T2 * np.round(jumps / T2)))) / T2 if jumps.size \
        else math.nan
    tol = 0.05
    ok = dev1 <= tol and math.isfinite(dev2) and dev2 <= tol
    claim = Claim(
        "supp. fig. approx_compare_plot", "some sample solutions are plotted in figure "
        "approx_compare_plot, showing good agreement with the full solutions",
        f"Q = 2.5 eps^2 = {Q:g}: over one T1 = {T1:.4g} (predicted n T2 = {n} x {T2:.4g} = "
        f"{n * T2:.4g}), on the slow branches max |Y1 - Y10| = {100 * dev1:.2g} % and "
        f"max |Y2 - Y20| = {100 * dev2:.2g} % of Y_max; gel 2 jumps within "
        f"{shift:.2g} T2 of j T2 ({jumps.size} jumps)", "reproduced" if ok
        else "differs", "within the tolerance" if ok else
        f"the approximation is off by {100 * max(dev1, dev2):.2g} % of Y_max "
        f"(Y_max = {ymax:.4g})", max(dev1, dev2),
        {"T1": T1, "T2_approx": T2, "n": n, "dev_Y1": dev1, "dev_Y2": dev2,
         "jump_shift": shift},
        tolerance="5 % of Y_max on the slow branches (a curve visibly off on a plot whose "
                  "axis spans Y_max), 5 % of T2 left out about each predicted jump")
    return FigureResult("supp_approx_compare", "Supplement approx_compare_plot: eq. y10y20 "
                        "against the simulation, Q = 2.5 eps^2", [claim],
                        {"t": tt, "Y": Y[keep], "Y1a": y1a, "Y2a": y2a,
                         "T2": T2, "n": n, "Q": Q})


def _oscillates(trace: Any, settle: float) -> bool:
    from hgchan.analysis.oscillators import measure_periods

    T1, T2, *_ = measure_periods(trace.t, trace.Y, settle)
    return math.isfinite(T1) and math.isfinite(T2)


def death_bracket(A: float, B: float, k: float, q_alive: float, q_dead: float,
                  duration: float, *, rtol: float = 1e-2) -> tuple[float, float, np.ndarray]:
    """Bisect where the oscillation of ``coupled_system`` dies, sweeping up with
    continuation (each run starts from the last oscillating end state, as
    :func:`~hgchan.analysis.oscillators.locking_analysis` does): ``(alive, dead, rest)``
    with ``dead/alive - 1 <= rtol`` and ``rest`` the end state of the last resting run."""
    from hgchan.analysis.oscillators import coupled_system_scene, simulate_state

    sc = coupled_system_scene(A, B, k)
    settle = duration / 3
    tr = simulate_state(sc.replace(Q=q_alive), duration)
    state = np.array([tr.X[-1, 0], tr.Y[-1, 0], tr.X[-1, 1], tr.Y[-1, 1]])
    rest = None
    lo, hi = q_alive, q_dead
    while hi / lo - 1 > rtol:
        mid = math.sqrt(lo * hi)
        tr = simulate_state(sc.replace(Q=mid), duration, state)
        end = np.array([tr.X[-1, 0], tr.Y[-1, 0], tr.X[-1, 1], tr.Y[-1, 1]])
        if _oscillates(tr, settle):
            lo, state = mid, end
        else:
            hi, rest = mid, end
    if rest is None:
        tr = simulate_state(sc.replace(Q=hi), duration, state)
        rest = np.array([tr.X[-1, 0], tr.Y[-1, 0], tr.X[-1, 1], tr.Y[-1, 1]])
    return lo, hi, rest


def t1_t2_plot(settings: Settings) -> FigureResult:
    """The supplement's t1_t2_plot: T1, T2 over Q (A = 1, eps = 1/50, k = 10), the locking
    prediction T1 = n T2, the death of the oscillation and where it comes to rest."""
    from hgchan.analysis.oscillators import (ModelSystem, coupled_jacobian,
                                             coupled_system_scene, locking_analysis,
                                             state_distance)

    A, B, k = 1.0, 50.0, 10.0
    eps = 1.0 / B
    qs = ([0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.15, 0.2] if settings.quick
          else np.logspace(np.log10(0.001), np.log10(0.3), 22).tolist())
    duration = settings.n(4000, 15000)
    la = locking_analysis(qs, A=A, B=B, k=k, duration=duration)
    osc = [p for p in la.points if p.oscillating and math.isfinite(p.T2)]
    rel = [abs(p.prediction.T2 / p.T2 - 1) for p in osc]
    worst = max(rel) if rel else math.nan
    tol = math.sqrt(eps)
    claims = [Claim(
        "supp. fig. t1_t2_plot", "These expressions allow us to find a more accurate "
        "estimate for the period of the faster oscillator by solving Y20(T2) = "
        "(1+eps)^2/(4 A eps^2) implicitly for T2, with good agreement",
        f"largest |T2 approx/T2 - 1| = {100 * worst:.2g} % over {len(osc)} Q values",
        "reproduced" if worst <= tol else "differs",
        f"at Q = {osc[int(np.argmax(rel))].Q:.3g}" if rel else "no oscillating point",
        worst, tolerance=f"eps^1/2 = {_tol(tol)}: 'good agreement' is not quantified; the "
                         "expansion starts the slow branch at 2 eps^-1/2")]
    # T1 = n T2: the predicted n against the simulated T1/T2, point by point
    pts = [p for p in osc if math.isfinite(p.ratio)]
    pairs = [(p.Q, int(p.prediction.n) if math.isfinite(p.prediction.n) else None,
              int(round(p.ratio)), p.ratio) for p in pts]
    locked = [x for x in pairs if x[2] >= 2 or (x[1] or 0) >= 2]
    agree = [x for x in pairs if x[1] == x[2]]
    claims.append(Claim(
        "supp. eq. (inequality), fig. t1_t2_plot", "the period of the slower oscillator, "
        "T1, is given by T1 = n T2 for the lowest n that satisfies inequality (inequality) "
        "... Figure t1_t2_plot shows how well these predictions correspond to the full "
        "numerical solutions",
        "n predicted / simulated T1/T2: " + ", ".join(
            f"{pn}/{r:.3g} at Q = {q:.3g}" for q, pn, _, r in locked)
        + f"; equal at {len(agree)} of {len(pairs)} oscillating Q",
        "reproduced" if len(agree) == len(pairs) and pairs else "differs",
        "every predicted n is the simulated ratio" if len(agree) == len(pairs) else
        "predicted n " + ", ".join(str(pn) for _, pn, sn, _ in pairs if pn != sn)
        + " where the simulation locks at " + ", ".join(
            str(sn) for _, pn, sn, _ in pairs if pn != sn) + " (Q = " + ", ".join(
            f"{q:.3g}" for q, pn, sn, _ in pairs if pn != sn) + ")",
        float(len(agree)) / len(pairs) if pairs else None,
        {"Q": [q for q, *_ in pairs], "n_predicted": [pn for _, pn, _, _ in pairs],
         "n_simulated": [sn for _, _, sn, _ in pairs], "ratio": [r for *_, r in pairs]},
        tolerance="n is an integer: exact (one n off moves T1 by a whole T2)"))
    plateaus = [pl for pl in la.plateaus if pl.n >= 2]
    claims.append(Claim(
        "supp. fig. t1_t2_plot", "illustrating how the periods reach a regime where they are "
        "integer multiples of one another before settling towards T1 = T2",
        ", ".join(f"n = {pl.n} for Q {pl.Q_lo:.3g}..{pl.Q_hi:.3g}" for pl in la.plateaus)
        or "no plateau", "reproduced" if plateaus and la.plateaus[-1].n == 1 else "differs",
        f"{len(plateaus)} plateau(s) at n >= 2, then n = 1" if plateaus and
        la.plateaus[-1].n == 1 else "no integer plateau followed by T1 = T2",
        float(len(plateaus)), tolerance=f"|T1/T2 - n| < {la.plateau_tol:g}"))
    dead = [p.Q for p in la.points if not p.oscillating]
    alive = [p.Q for p in la.points if p.oscillating]
    rest = None
    if dead and alive and max(alive) < min(dead):
        lo, hi, rest = death_bracket(A, B, k, max(alive), min(dead), duration)
        q_d = math.sqrt(lo * hi)
        verdict, detail = relative_verdict(q_d, 0.12, 0.10)
        measured = (f"oscillating up to Q = {lo:.4g}, resting from Q = {hi:.4g} (bisected "
                    f"from the grid's {max(alive):.3g}..{min(dead):.3g}, sweeping up)")
        detail = "the death " + detail + " of 0.12"
    else:
        verdict, measured, lo, hi, q_d = "differs", "no single threshold on the grid", \
            math.nan, math.nan, math.nan
        detail = "the oscillation does not die once on the grid"
    claims.append(Claim(
        "supp. fig. t1_t2_plot caption", "Beyond Q ≈ 0.12, the numerical solutions become "
        "stable and coupling damps away any periodic behaviour", measured, verdict, detail,
        q_d if math.isfinite(q_d) else None,
        tolerance="10 %: the caption's '≈', a value read off the figure's Q axis"))
    # supplement §III: does increasing Q stabilise the fixed point (A, B/A)?
    sym = np.array([A, B / A, A, B / A])
    sym_re = [float(np.max(np.linalg.eigvals(coupled_jacobian(sym, A, B, k, q)).real))
              for q in qs]
    values: dict[str, Any] = {"Q": list(map(float, qs)), "symmetric_max_re": sym_re}
    if rest is not None:
        fps = ModelSystem(coupled_system_scene(A, B, k)).fixed_points(hi)
        near = min(fps, key=lambda f: state_distance(f.state, rest))
        values["rest_state"] = [float(v) for v in rest]
        values["rest_fixed_point"] = near.to_dict()
        sym_stable = [q for q, r in zip(qs, sym_re) if r < 0 and q >= hi]
        if near.symmetric and near.stable:
            verdict = "reproduced"
            detail = f"the oscillation dies onto (A, B/A), stable at Q = {hi:.4g}"
        elif sym_stable:
            verdict = "reproduced"
            detail = f"(A, B/A) is stable from Q = {min(sym_stable):.3g}"
        else:
            verdict = "differs"
            X1, Y1, X2, Y2 = near.state
            detail = (f"(A, B/A) = ({A:g}, {B / A:g}) is unstable at every Q of the grid "
                      f"(max Re lambda {min(sym_re):.4g}..{max(sym_re):.4g}); the "
                      f"oscillation dies at Q = {q_d:.4g} onto a different, "
                      f"{'symmetric' if near.symmetric else 'asymmetric'} fixed point, "
                      f"(X1, Y1, X2, Y2) = ({X1:.4g}, {Y1:.4g}, {X2:.4g}, {Y2:.4g}), "
                      f"{'stable' if near.stable else 'unstable'} (max Re lambda "
                      f"{near.max_re:.3g})")
        measured = (f"max Re lambda of (A, B/A): {min(sym_re):.4g}..{max(sym_re):.4g} over "
                    f"Q {min(qs):.3g}..{max(qs):.3g}; at rest beyond Q = {hi:.4g}: "
                    f"{near.describe()}")
    else:
        verdict, detail = "differs", "no death of the oscillation on the grid to look at"
        measured = f"max Re lambda of (A, B/A): {min(sym_re):.4g}..{max(sym_re):.4g}"
    claims.append(Claim(
        "supp. §III", "In some cases, we ... notice that increasing Q completely stabilises "
        "the fixed point and there is no periodic behaviour. Returning our attention to the "
        "fixed point (Xi, Yi) = (A, B/A), which remains a steady-state solution",
        measured, verdict, detail, max(sym_re), values,
        tolerance="the sign of max Re lambda (exact); the rest state matched to the nearest "
                  "fixed point"))
    rows = [(p.Q, p.T1, p.T2, p.prediction.T2, p.prediction.n * p.prediction.T2)
            for p in la.points]
    return FigureResult("supp_t1_t2_plot", "Supplement t1_t2_plot: A = 1, eps = 1/50, k = 10",
                        claims, {"rows": rows, "death": (lo, hi)})


def coupled_system_phi(settings: Settings) -> FigureResult:
    """The supplement's eq. ``coupled_system_phi`` at strong coupling
    (:mod:`hgchan.analysis.paper.coupled_phi`)."""
    from hgchan.analysis.paper.coupled_phi import coupled_system_phi as run

    return run(settings)


RUNNERS: dict[str, Callable[[Settings], Any]] = {
    "equations": equations, "full_plots": full_plots, "vary_q": vary_q,
    "send_signal": send_signal, "phase_plot": phase_plot, "chaos_plot": chaos_plot,
    "t1_t2_plot": t1_t2_plot, "approx_compare": approx_compare,
    "coupled_system_phi": coupled_system_phi}
"""Every runner, by name (``full_plots`` returns three figures)."""


def runner_names(only: str) -> list[str]:
    """The runner names of a comma-separated list, checked against :data:`RUNNERS`.

    >>> runner_names("vary_q, equations")
    ['vary_q', 'equations']
    """
    from hgchan.errors import InputError

    names = [n.strip() for n in only.split(",") if n.strip()]
    if not names:
        raise InputError("only", only, "must name at least one runner")
    for name in names:
        if name not in RUNNERS:
            raise InputError("only", name, f"unknown runner; known: {', '.join(RUNNERS)}")
    return names


def run_paper(quick: bool = False, only: list[str] | None = None,
              on_runner: Callable[[str, list[FigureResult], float, float], None] | None = None
              ) -> PaperReport:
    """Run the runners (all, or ``only``, names of :data:`RUNNERS`) and collect their
    figures; ``on_runner(name, figures, wall, cpu)`` after each runner (the CLI's progress
    line)."""
    if only is not None:
        runner_names(",".join(only))
    settings = Settings(quick=quick)
    t0, c0 = time.perf_counter(), time.process_time()
    figures: list[FigureResult] = []
    for name, runner in RUNNERS.items():
        if only and name not in only:
            continue
        t1, c1 = time.perf_counter(), time.process_time()
        out = runner(settings)
        results = out if isinstance(out, list) else [out]
        wall, cpu = time.perf_counter() - t1, time.process_time() - c1
        for f in results:
            if not math.isfinite(f.wall_time):
                f.wall_time = wall / len(results)
                f.cpu_time = cpu / len(results)
        figures.extend(results)
        if on_runner is not None:
            on_runner(name, results, wall, cpu)
    return PaperReport(figures, quick, time.perf_counter() - t0, time.process_time() - c0)
