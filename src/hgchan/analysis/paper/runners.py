"""One runner per figure of the paper and its supplement (see the package docstring).

Each runner takes :class:`~hgchan.analysis.paper.claims.Settings` and returns a
:class:`~hgchan.analysis.paper.claims.FigureResult`. They reuse the existing analyses:
:mod:`hgchan.analysis.compare` (both models on one scene, the reduced fit),
:mod:`hgchan.analysis.oscillators` (locking, periods of coupled Brusselators),
:mod:`hgchan.physics.periods` (the strong-coupling formula) and :mod:`hgchan.link` (sending
text).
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


# --------------------------------------------------------------------- equations

def equations(settings: Settings) -> FigureResult:
    """Closed-form claims: the single-oscillator period, the Hopf point, Q of the caption,
    the strong-coupling period, the stiff limit of the compression law."""
    from hgchan.analysis.steady import steady_state
    from hgchan.physics.compression import compressed_polymer_fraction
    from hgchan.physics.kinetics import brusselator_jacobian
    from hgchan.physics.periods import single_oscillator_period, strong_coupling_period
    from hgchan.scenes import load_scene

    claims = []
    sc = load_scene("uncoupled")
    st = steady_state(sc, 0.0, duration=settings.n(400, 1500))
    T0 = single_oscillator_period(sc.A, sc.B)
    verdict, detail = relative_verdict(st.gel1.mean, T0, 0.10)
    claims.append(Claim("eq. (period)", f"T ~ (1+B)^2/(4 r A) for B/A >> 1 (A = {sc.A:g}, "
                        f"B = {sc.B:g}: {T0:.4g})", f"simulated single gel: {st.gel1.mean:.4g}",
                        verdict, detail + " (leading order: a logarithmic correction is "
                        "dropped; tolerance 10 %)", st.gel1.mean / T0))
    A = 1.0
    signs = []
    for B in (1 + A * A - 0.01, 1 + A * A + 0.01):
        signs.append(float(np.max(np.linalg.eigvals(brusselator_jacobian(A, B / A, A, B))
                                  .real)))
    ok = signs[0] < 0 < signs[1]
    claims.append(Claim("supp. eq. (Jacobian)", "Hopf bifurcation where B = 1 + A^2",
                        f"max Re lambda at B = 1 + A^2 -/+ 0.01: {signs[0]:+.4f}, "
                        f"{signs[1]:+.4f}", "reproduced" if ok else "differs",
                        "the fixed point (A, B/A) loses stability there", signs[1]))
    send = load_scene("paper-send-signal")
    q_phys = send.physical_coupling
    claims.append(Claim("fig. send_signal caption", "Da_I = 1, L = 25 a0, t_diff = 0.125 "
                        "t_pore lead to Q = 40", f"Q = (L/a0)(t_react/t_diff) = ell/(delta Da)"
                        f" = {q_phys:g}", "cannot follow",
                        f"eq. (brusselator_coupled) defines Q = (L/a0) t_react/t_diff; with "
                        f"t_react/t_pore = 1/Da and t_diff = delta t_pore that is "
                        f"{send.ell:g}/({send.delta:g} x {send.Da:g}) = {q_phys:g}, not 40",
                        q_phys))
    st = steady_state(send, 0.0, duration=settings.n(600, 2000))
    T = strong_coupling_period(0.0, A=send.A, B=send.B, Y_star=send.Y_star,
                               Phi_inf=send.Phi_inf, m=send.m)
    verdict, detail = relative_verdict(T, st.gel1.mean, 0.10)
    claims.append(Claim("eq. (coupled_period)", "strong-coupling period of both gels "
                        "(paper-send-signal, E = 0, Q = 40)", f"formula {T:.4g}, simulated "
                        f"{st.gel1.mean:.4g}", verdict, "formula " + detail +
                        " of the simulated period (leading order; tolerance 10 %)",
                        T / st.gel1.mean))
    E = 0.2
    phi = compressed_polymer_fraction(E, 1.5, 1e6)
    verdict, detail = relative_verdict(phi, (1 + E) ** 3, 1e-4)
    claims.append(Claim("eq. (phi0_compress)", "stiff gels (mu_s/Pi_0 >> 1): Phi2+- = "
                        "(1+E)^3", f"Phi2+ at E = 0.2, Phi_inf = 1.5, m = 1e6: {phi:.6g}",
                        verdict, detail + " of (1+E)^3 = 1.728", phi))
    return FigureResult("equations", "Closed-form claims (eq. period, Hopf, Q, "
                        "coupled_period, compression)", claims)


# --------------------------------------------------------------- figure 2 and compare

def full_plots(settings: Settings) -> list[FigureResult]:
    """Figure 2 (full_plots), compare_full_model and the supplement's full_plot: one
    full-model run of ``paper-fig2`` (both gels free) serves all three."""
    from hgchan.analysis.compare import (as_full, as_reduced, compare_models, fit_reduced,
                                         phase_lag, steady_period)
    from hgchan.channel import channel_for
    from hgchan.channel.full import FullChannel
    from hgchan.scenes import load_scene
    from hgchan.transmitter import StrainSchedule

    sc = load_scene("paper-fig2")
    duration = settings.fig2_duration
    settle = duration / 3
    t0 = time.perf_counter()
    cmp = compare_models(sc, duration=duration, Q=40.0, cells=settings.cells,
                         snapshot_dt=duration / 400.0)
    full = cmp.full
    t_full = time.perf_counter() - t0
    ch = FullChannel(as_full(sc), cells=settings.cells)
    snaps = full.extra["snapshot_t"]
    profiles = [ch.profiles(full, k) for k in range(len(snaps))]

    # --- figure 2
    claims = []
    visits = []
    for gel in (0, 1):
        w = full.width[:, gel]
        band = np.where(w > 0.98, 1, np.where(w < 1.02 / sc.Phi_inf, -1, 0))
        visits.append(int(np.count_nonzero(np.diff(band[band != 0]))))
    both = min(visits) >= 4
    claims.append(Claim("fig. 2 (full_plots)", "the two gels shrink and reswell",
                        f"gel 1 width {full.width[:, 0].min():.3f}..{full.width[:, 0].max():.3f}"
                        f" ({visits[0]} switches), gel 2 {full.width[:, 1].min():.3f}.."
                        f"{full.width[:, 1].max():.3f} ({visits[1]} switches)",
                        "reproduced" if both else "differs",
                        "free gels (m = 0) between a0 and a0/Phi_inf = "
                        f"{1 / sc.Phi_inf:g}", float(min(visits))))
    T, spread = _period_and_spread(full.t, full.width[:, 0], settle)
    claims.append(Claim("fig. 2, §II.B", "near-periodic solutions persist for long times",
                        f"period of a1 {T:.4g} tau, spread {100 * spread:.2g} % over "
                        f"tau {settle:g}..{duration:g}",
                        "reproduced" if spread < 0.05 else "differs",
                        "tolerance: spread < 5 % of the period", T))
    lag = phase_lag(full.t, full.extra["Y_walls"][:, 0], full.t, -full.width[:, 0], T, settle)
    claims.append(Claim("§II.B (Yoshida)", "length changes occur in phase with the chemical "
                        "concentration peaks", f"shrinking of a1 lags Y(x = 0) by "
                        f"{lag:+.3f} periods", "reproduced" if abs(lag) < 0.15 else "differs",
                        "upward crossings of -a1 against those of Y(0); tolerance 0.15 "
                        "periods", lag))
    fig2 = FigureResult("fig2_full_plots", "Figure 2 (full_plots): widths, composition, Y "
                        "at both walls", claims,
                        {"t": full.t, "width": full.width, "Y_walls": full.extra["Y_walls"],
                         "snapshot_t": snaps, "profiles": profiles, "ell": sc.ell,
                         "period": T},
                        t_full)

    # --- compare_full_model
    claims = []
    ratio = cmp.reduced_period / cmp.full_period
    claims.append(Claim("fig. compare_full_model", "the reduced model (Q = 40) captures the "
                        "period of the full model accurately", f"full {cmp.full_period:.4g}, "
                        f"reduced {cmp.reduced_period:.4g} (ratio {ratio:.3g})",
                        "reproduced" if abs(ratio - 1) < 0.1 else "cannot follow",
                        "in a closed container the water gap stores the species the gels "
                        "make, so the shared concentration fills the container and the full "
                        "period scales with ell (docs/design.md §5.7); the reduced equations "
                        "leave that storage out", ratio))
    red_sc = as_reduced(sc, storage=True, Q=40.0)
    red = channel_for(red_sc, "reduced").transmit(StrainSchedule.constant(0.0, duration))
    T_sto, _ = steady_period(red.t, red.width[:, 0], settle)
    verdict, detail = relative_verdict(T_sto, cmp.full_period, 0.10)
    claims.append(Claim("fig. compare_full_model (hgchan)", "with the gap's storage lumped "
                        "onto the gels (not in the paper)", f"reduced with storage "
                        f"{T_sto:.4g} vs full {cmp.full_period:.4g}", verdict, detail +
                        " (tolerance 10 %: Da = 1 is not small)", T_sto / cmp.full_period))
    fit = fit_reduced(sc, cmp.full_period, strain=0.0, full_trace=full,
                      duration=max(6 * cmp.full_period, 300.0) if settings.quick else None)
    claims.append(Claim("fig. compare_full_model (fit)", "reduced model fitted to the full "
                        "period (hgchan compare --fit)", f"{fit.Q_message}; rate multiplier "
                        f"{fit.rate_scale:.4g}; then Y2 lags Y(x = ell) by "
                        f"{fit.phase_lag:+.3f} periods", "reproduced" if fit.Q is not None
                        else "cannot follow", "a Q that matches exists" if fit.Q is not None
                        else "no Q matches: the reduced period barely depends on Q above "
                        "Q ~ 1; only a rate multiplier does", fit.rate_scale))
    compare = FigureResult("compare_full_model", "compare_full_model: Y at x = ell (full) "
                           "against Y2 (reduced, Q = 40)", claims,
                           {"t_full": full.t, "Y_full": full.extra["Y_walls"][:, 1],
                            "t_red": cmp.reduced.t, "Y_red": cmp.reduced.Y[:, 1],
                            "t_sto": red.t, "Y_sto": red.Y[:, 1]})

    # --- supplement full_plot: X-Y at three points per gel and mid-water
    n = settings.cells
    points = {"gel 1, x/a1 = 1/6": n // 6, "gel 1, 1/2": n // 2, "gel 1, 5/6": 5 * n // 6,
              "water midpoint": n + n // 2, "gel 2, 1/6": 2 * n + n // 6,
              "gel 2, 1/2": 2 * n + n // 2, "gel 2, 5/6": 2 * n + 5 * n // 6}
    series = {name: (np.array([p["X"][i] for p in profiles]),
                     np.array([p["Y"][i] for p in profiles])) for name, i in points.items()}
    spreads = {}
    for name, (_, y) in series.items():
        spreads[name] = _period_and_spread(np.asarray(snaps), y, settle)
    worst = max((s for _, s in spreads.values()), default=math.nan)
    finite = all(math.isfinite(s) for _, s in spreads.values())
    claims = [Claim("supp. fig. full_plot", "quasi-periodic X-Y trajectories at three points "
                    "in each gel and at the water's midpoint", "periods " + ", ".join(
                        f"{T:.3g}" for T, _ in spreads.values()) + f" tau; largest spread "
                    f"{100 * worst:.2g} %", "reproduced" if finite and worst < 0.1
                    else "differs", "near-periodic at every point (tolerance: spread < 10 %"
                    "; the paper cannot tell quasi-periodicity from limit cycles either)",
                    worst, {"points": list(spreads),
                            "periods": [T for T, _ in spreads.values()]})]
    full_plot = FigureResult("supp_full_plot", "Supplement full_plot: phase planes of the "
                             "full model", claims, {"series": series, "t": full.t,
                                                    "width": full.width})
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
    claims = [Claim("fig. vary_q", "Q = 0: both reactions run independently with different "
                    "periods", f"T1 = {T1_0:.4g}, T2 = {T2_0:.4g}", "reproduced"
                    if abs(T1_0 / T2_0 - 1) > 0.05 else "differs", "", T1_0 / T2_0)]
    locked = [(q, a / b) for q, a, b in rows[1:] if math.isfinite(a / b) and a / b > 1.5
              and abs(a / b - round(a / b)) < 0.02]
    claims.append(Claim("fig. vary_q", "as Q grows the periods lock as integer multiples",
                        ", ".join(f"T1/T2 = {r:.3f} at Q = {q:g}" for q, r in locked)
                        or "no integer ratio > 1 on the grid",
                        "reproduced" if locked else "differs",
                        "|T1/T2 - n| < 0.02 for an integer n >= 2",
                        locked[0][1] if locked else None))
    qb, T1b, T2b = rows[-1]
    between = min(T1_0, T2_0) < T1b < max(T1_0, T2_0)
    claims.append(Claim("fig. vary_q", "before equalising at an intermediate value between "
                        "the natural periods", f"Q = {qb:g}: T1 = {T1b:.4g}, T2 = {T2b:.4g}",
                        "reproduced" if between and abs(T1b / T2b - 1) < 1e-3 else "differs",
                        f"natural periods {min(T1_0, T2_0):.4g}..{max(T1_0, T2_0):.4g}",
                        T1b))
    T = strong_coupling_period(sc.E, A=sc.A, B=sc.B, Y_star=sc.Y_star, Phi_inf=sc.Phi_inf,
                               m=sc.m)
    phi_lo, phi_hi = (compressed_polymer_fraction(sc.E, p0, sc.m) for p0 in (1.0, sc.Phi_inf))
    verdict, detail = relative_verdict(T, T1b, 0.15)
    claims.append(Claim("eq. (coupled_period)", f"shared period at large Q (E = {sc.E:g}, "
                        f"m = {sc.m:g})", f"formula {T:.4g} (Phi2- = {phi_lo:.4g}, Phi2+ = "
                        f"{phi_hi:.4g}), simulated {T1b:.4g}", verdict,
                        "formula " + detail + " (B = 5 is not >> 1; tolerance 15 %)",
                        T / T1b))
    claims.append(Claim("fig. vary_q caption", "the second gel is compressed with E = 1",
                        "E = 0.5 used", "cannot follow", "E = 1 makes a2 = a0/((1-E) Phi2) "
                        "infinite and cuts the coupling into gel 2 (docs/design.md §5.3)"))
    return FigureResult("vary_q", "vary_q: the reduced model over Q (paper-vary-q, E = 0.5)",
                        claims, {"rows": rows, "traces": {q: (t.t, t.X, t.Y)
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
    claims = []
    red = send("PRR", sc, pr)
    err = float(np.nanmax(np.abs(red.decoded.strain - np.asarray(pr.levels)[red.sent_symbols])))
    claims.append(Claim("fig. send_signal", "PRR (ternary 121 200 200, dtau = 250) is "
                        "reproduced near-perfectly by the coupled oscillator model",
                        f"{red.text} -> {red.decoded_text}, {red.symbol_errors}/9 symbol "
                        f"errors, max |E-hat - E| = {err:.3f}",
                        "reproduced" if red.symbol_errors == 0 else "differs", "", err,
                        {"decoded": red.decoded_text,
                         "sent_levels": [float(pr.levels[k]) for k in red.sent_symbols],
                         "periods": [float(p) for p in red.decoded.periods]}))
    full_sc, _ = counterpart(sc, "full")
    opts = {"cells": settings.cells}
    at250 = send("PRR", full_sc, pr, model="full", **opts)
    T_full = strong_coupling_period(0.0, A=sc.A, B=sc.B, Y_star=sc.Y_star,
                                    Phi_inf=sc.Phi_inf, m=sc.m, weighting="storage",
                                    ell=sc.ell)
    claims.append(Claim("fig. send_signal", "the same expression applied to the full "
                        "equations gives an accurate prediction of the signal (dtau = 250)",
                        f"{at250.decoded_text!r}: {at250.symbol_errors}/9 symbol errors",
                        "reproduced" if at250.symbol_errors == 0 else "cannot follow",
                        f"the full model's period at these groups is ~{T_full:.0f} tau "
                        "(storage weighting; ~830 measured), so a 250-tau symbol holds no "
                        "period", float(at250.symbol_errors)))
    dtau = float(math.ceil(3 * T_full / 100) * 100)
    slow_pr = load_protocol("paper-ternary", {"dtau": dtau})
    long = send("PRR", full_sc, slow_pr, model="full", decoder="formula-storage", **opts)
    claims.append(Claim("fig. send_signal (hgchan)", f"full model at the dtau it needs "
                        f"(3 periods: dtau = {dtau:g}), formula-storage decoder",
                        f"{long.text} -> {long.decoded_text}, {long.symbol_errors}/9 symbol "
                        "errors", "reproduced" if long.symbol_errors == 0 else "differs",
                        "the paper's groups decode when each symbol holds full periods",
                        float(long.symbol_errors)))
    data = {}
    for key, tx in (("reduced", red), ("full_250", at250), ("full_long", long)):
        data[key] = {"t": tx.trace.t, "width": tx.trace.receiver_width,
                     "switch_times": np.asarray(tx.schedule.switch_times),
                     "levels": np.asarray(tx.schedule.levels),
                     "estimate": np.asarray(tx.decoded.strain), "dtau": tx.protocol.dtau}
    return FigureResult("send_signal", "send_signal: PRR through the reduced and the full "
                        "model", claims, data)


# ------------------------------------------------------------- supplement figures

def chaos_plot(settings: Settings) -> FigureResult:
    """The supplement's coupled_system (A = 1, B = 3, k = 5) as Q grows."""
    from hgchan.analysis.oscillators import (coupled_system_scene, measure_periods,
                                             simulate_state)

    qs = [0.0, 0.1, 0.5, 2.0, 10.0] if settings.quick else [0.0, 0.05, 0.1, 0.2, 0.5, 1.0,
                                                             2.0, 5.0, 10.0]
    duration = settings.n(300, 1000)
    rows, traces = [], {}
    for q in qs:
        tr = simulate_state(coupled_system_scene(1.0, 3.0, 5.0, q), duration)
        T1, T2, *_ = measure_periods(tr.t, tr.Y, duration / 2)
        rows.append((q, T1, T2))
        traces[q] = (tr.t, tr.X, tr.Y)
    r0 = rows[0][1] / rows[0][2]
    claims = [Claim("supp. fig. chaos_plot", "Q = 0: two independent limit cycles "
                    "traversed at different rates", f"T1/T2 = {r0:.3f}",
                    "reproduced" if abs(r0 - 1) > 0.05 else "differs", "", r0)]
    q, T1, T2 = rows[-1]
    if math.isfinite(T1 / T2):
        claims.append(Claim("supp. fig. chaos_plot", "large Q: a single oscillator with one "
                            "shared period", f"Q = {q:g}: T1 = {T1:.4g}, T2 = {T2:.4g}",
                            "reproduced" if abs(T1 / T2 - 1) < 1e-3 else "differs", "",
                            T1 / T2))
    else:
        claims.append(Claim("supp. fig. chaos_plot", "large Q: a single oscillator with one "
                            "shared period", f"Q = {q:g}: no oscillation", "differs",
                            "the coupling stabilises the fixed point (as the text allows)"))
    return FigureResult("supp_chaos_plot", "Supplement chaos_plot: coupled_system, A = 1, "
                        "B = 3, k = 5", claims, {"rows": rows, "traces": traces})


def t1_t2_plot(settings: Settings) -> FigureResult:
    """The supplement's t1_t2_plot: T1, T2 over Q (A = 1, eps = 1/50, k = 10)."""
    from hgchan.analysis.oscillators import locking_analysis

    qs = ([0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.15, 0.2] if settings.quick
          else np.logspace(np.log10(0.001), np.log10(0.3), 22).tolist())
    la = locking_analysis(qs, duration=settings.n(4000, 15000))
    osc = [p for p in la.points if p.oscillating and math.isfinite(p.T2)]
    rel = [abs(p.prediction.T2 / p.T2 - 1) for p in osc]
    worst = max(rel) if rel else math.nan
    claims = [Claim("supp. fig. t1_t2_plot", "the approximation to T2 (eq. y10y20) agrees "
                    "well with the numerical solution", f"largest |T2 approx/T2 - 1| = "
                    f"{100 * worst:.2g} % over {len(osc)} Q values", "reproduced"
                    if worst < 0.1 else "differs", "tolerance 10 % (asymptotic in eps)",
                    worst)]
    plateaus = [pl for pl in la.plateaus if pl.n >= 2]
    claims.append(Claim("supp. fig. t1_t2_plot", "the periods reach integer multiples of "
                        "one another before settling towards T1 = T2",
                        ", ".join(f"n = {pl.n} for Q {pl.Q_lo:.3g}..{pl.Q_hi:.3g}"
                                  for pl in la.plateaus) or "no plateau",
                        "reproduced" if plateaus else "differs", "", float(len(plateaus))))
    dead = [p.Q for p in la.points if not p.oscillating]
    alive = [p.Q for p in la.points if p.oscillating]
    if dead and alive and max(alive) < min(dead):
        lo, hi = max(alive), min(dead)
        verdict = "reproduced" if lo <= 0.12 * 1.3 and hi >= 0.12 / 1.3 else "differs"
        measured = f"oscillating up to Q = {lo:.3g}, resting from Q = {hi:.3g}"
    else:
        verdict, measured, lo, hi = "differs", "no single threshold on the grid", math.nan, \
            math.nan
    claims.append(Claim("supp. fig. t1_t2_plot caption", "beyond Q ~ 0.12 the solutions "
                        "become stable (coupling damps the oscillation)", measured, verdict,
                        "grid bracket; tolerance a factor 1.3 around 0.12",
                        math.sqrt(lo * hi) if math.isfinite(lo) else None))
    # the supplement's general remark, shown by this system (chaos_plot's B = 3, k = 5
    # oscillates at every Q of its grid): the death is the measurement above
    stabilised = math.isfinite(lo)
    claims.append(Claim("supp. §III", "in some cases increasing Q stabilises the fixed point",
                        f"A = 1, B = 50, k = 10: {measured}" if stabilised else
                        "no stabilisation on the t1_t2 grid", "reproduced" if stabilised
                        else "differs", "the oscillation dies between the bracket's ends "
                        "(bisected independently with LSODA and Radau: Q_d = 0.1124, "
                        "tests/analysis/paper/test_t1_t2_threshold.py); beyond it the "
                        "trajectory rests on an asymmetric stable fixed point",
                        math.sqrt(lo * hi) if stabilised else None))
    rows = [(p.Q, p.T1, p.T2, p.prediction.T2, p.prediction.n * p.prediction.T2)
            for p in la.points]
    return FigureResult("supp_t1_t2_plot", "Supplement t1_t2_plot: A = 1, eps = 1/50, k = 10",
                        claims, {"rows": rows})


RUNNERS: dict[str, Callable[[Settings], Any]] = {
    "equations": equations, "full_plots": full_plots, "vary_q": vary_q,
    "send_signal": send_signal, "chaos_plot": chaos_plot, "t1_t2_plot": t1_t2_plot}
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


def run_paper(quick: bool = False, only: list[str] | None = None) -> PaperReport:
    """Run the runners (all, or ``only``, names of :data:`RUNNERS`) and collect their
    figures."""
    if only is not None:
        runner_names(",".join(only))
    settings = Settings(quick=quick)
    t0 = time.perf_counter()
    figures: list[FigureResult] = []
    for name, runner in RUNNERS.items():
        if only and name not in only:
            continue
        t1 = time.perf_counter()
        out = runner(settings)
        results = out if isinstance(out, list) else [out]
        for f in results:
            if not math.isfinite(f.wall_time):
                f.wall_time = (time.perf_counter() - t1) / len(results)
        figures.extend(results)
    return PaperReport(figures, quick, time.perf_counter() - t0)
