"""``hgchan analyze``: the oscillator analyses of the supplement's coupled Brusselators.

``hgchan analyze stability`` (fixed points, their stability and the death of the
oscillation over Q), ``hgchan analyze locking`` (T1, T2 and their integer ratios over Q
against the supplement's asymptotics) and ``hgchan analyze spectrum`` (phase planes and
Welch spectra). The library is :mod:`hgchan.analysis.oscillators` and its
``oscillators_*`` siblings, and :mod:`hgchan.physics.locking`.
"""

from __future__ import annotations

import math
from typing import Annotated, Any, Optional

import typer
from rich.table import Table
from rich.text import Text

from hgchan.cli.common import (JsonOpt, PlotOpt, SetOpt, check_plot, console, emit, fmt,
                               reported, split_sets)

app = typer.Typer(
    help="Oscillator analyses: stability of fixed points over Q, period locking, "
         "spectra (the supplement's coupled Brusselators and the hgchan reduced model).",
    no_args_is_help=True)

AOpt = Annotated[float, typer.Option("--A", help="Brusselator feed A.")]
KOpt = Annotated[float, typer.Option(
    "--k", help="Rate ratio of gel 2 (the supplement's coupled_system).")]
AnalysedSceneOpt = Annotated[str, typer.Option(
    "--scene", "-s", metavar="NAME|FILE",
    help="Scene analysed with the hgchan reduced model beside the supplement's "
         "coupled_system (its Q is replaced along the grid).")]
NoSceneOpt = Annotated[bool, typer.Option(
    "--no-scene", help="Analyse only the supplement's coupled_system.")]

#: the supplement's t1_t2_plot parameters and its claim about them
PAPER_T1T2 = (1.0, 50.0, 10.0)
PAPER_CLAIM_Q = 0.12


def _parse_list(name: str, text: str) -> list[float]:
    from hgchan.errors import InputError

    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise InputError(name, text, "must be a comma-separated list of numbers") from None
    if not values or any(not math.isfinite(v) or v < 0 for v in values):
        raise InputError(name, text, "needs finite non-negative values")
    return values


#: the largest coupling a Q grid may reach (the hard cases go to 1000; the strong-coupling
#: limit is reached long before)
MAX_Q = 1e6
#: the most grid points an analysis accepts (each is one or more integrations)
MAX_GRID = 2000


def _grid(q_min: float, q_max: float, n: int) -> Any:
    import numpy as np

    from hgchan.errors import InputError

    if not (q_min > 0 and q_max > q_min and math.isfinite(q_max)):
        raise InputError("q-min", (q_min, q_max), "need 0 < q-min < q-max (log grid)")
    if q_max > MAX_Q:
        raise InputError("q-max", q_max, f"must be at most {MAX_Q:g}: beyond that the "
                                         "gels are one oscillator")
    if n < 2:
        raise InputError("--n", n, "need at least 2 grid points")
    if n > MAX_GRID:
        raise InputError("--n", n, f"must be at most {MAX_GRID}: each point is a run of its "
                         "own (seconds of CPU), so more would take hours")
    return np.geomspace(q_min, q_max, n)


def check_rtol(rtol: float) -> float:
    """``--rtol`` if a double can honour it, as the channels ask, else InputError on it."""
    from hgchan.budget import check_rtol as check

    return check(rtol, "--rtol")


def _wide() -> Any:
    """stdout; not a terminal (a pipe, a file): wide enough for the tables."""
    return console(min_width=160)


def _paper_verdict(a: Any) -> list[str]:
    """The supplement's claim about t1_t2_plot (A=1, eps=1/50, k=10) against the analysis."""
    s = a.scene
    if (s.A, s.B, s.kappa2) != PAPER_T1T2:
        return []
    lines = [f"Supplement (t1_t2_plot caption): beyond Q ~ {PAPER_CLAIM_Q:g} 'the numerical "
             "solutions become stable and coupling damps away any periodic behaviour'."]
    dies = [t for t in a.transitions if t.kind == "dies" and t.sweep in ("rest", "up")]
    sym = a.symmetric_max_re
    if dies:
        t = dies[0]
        to = ("the symmetric fixed point (A, B/A)" if t.symmetric
              else "an asymmetric fixed point, not (A, B/A)")
        lines.append(f"Found: the oscillation dies at Q = {t.Q:.4g} (bisected, {t.sweep}), "
                     f"settling to {to}: X1 = {t.rest_state[0]:.4g}, Y1 = "
                     f"{t.rest_state[1]:.4g}, X2 = {t.rest_state[2]:.4g}, "
                     f"Y2 = {t.rest_state[3]:.4g}.")
    finite = sym[~(sym != sym)]
    if finite.size and (finite > 0).all():
        lines.append(f"(A, B/A) itself is unstable at every Q of the grid (max Re lambda >= "
                     f"{finite.min():.4g}): the claim holds for the simulated behaviour, not "
                     "as a stability change of the symmetric fixed point.")
    stable = [t for t in a.thresholds if t.stable_side == "above"]
    if stable:
        t0 = stable[0]
        lines.append(f"The fixed point the system settles to is stable from Q = {t0.Q:.5g} "
                     f"({t0.kind}) upward, so below the death point it coexists with the "
                     "oscillation: where the oscillation stops depends on the initial state "
                     "(see the down sweep).")
    return lines


# ----------------------------------------------------------------------- stability

@app.command("stability")
@reported
def stability(
    A: AOpt = 1.0,
    B: Annotated[float, typer.Option("--B", help="Brusselator feed B.")] = 50.0,
    k: KOpt = 10.0,
    q_min: Annotated[float, typer.Option("--q-min", help="Smallest Q (log grid).")] = 1e-3,
    q_max: Annotated[float, typer.Option("--q-max", help="Largest Q.")] = 1.0,
    n: Annotated[int, typer.Option("--n", help="Grid points in Q.")] = 60,
    scene: AnalysedSceneOpt = "paper-vary-q",
    set_: SetOpt = None,
    no_scene: NoSceneOpt = False,
    simulate: Annotated[bool, typer.Option(
        "--simulate/--no-simulate",
        help="Also simulate the amplitude over Q (from rest, sweeping up and down).")
    ] = True,
    duration: Annotated[Optional[float], typer.Option(
        "--duration", help="Simulated time per run (default 12 slow uncoupled "
                           "periods); the second half is measured.")] = None,
    q_tol: Annotated[float, typer.Option(
        "--q-tol", help="Relative bisection tolerance of the fixed-point thresholds.")
    ] = 1e-4,
    sim_tol: Annotated[float, typer.Option(
        "--sim-tol", help="Relative bisection tolerance of the simulated "
                          "transitions.")] = 1e-3,
    rtol: Annotated[float, typer.Option(
        "--rtol", help="Integrator tolerance (atol = rtol * 1e-3).")] = 1e-6,
    plot: PlotOpt = None,
    json_: JsonOpt = False,
) -> None:
    """Fixed points of two coupled Brusselators over Q, their stability, and where the oscillation dies.

    For the supplement's coupled_system (A, B, k) and the hgchan reduced model of SCENE: all fixed points (roots of a quintic, Newton-polished), max Re of the Jacobian's eigenvalues, branches followed in Q, thresholds (Hopf, folds) bisected to --q-tol; then the simulated amplitude of Y1 from rest, sweeping Q up and sweeping it down (each run continuing from the last), which shows coexistence and hysteresis; each change bisected to --sim-tol. Findings are printed in plain words.
    """
    from hgchan.analysis.oscillators import coupled_system_scene, stability_analysis
    from hgchan.scenes import load_scene

    from hgchan.errors import checked
    from hgchan.numeric import MAX_DURATION

    qs = _grid(q_min, q_max, n)
    check_rtol(rtol)
    checked("--sim-tol", sim_tol, low=0, high=0.5, low_open=True)
    if duration is not None:
        checked("--duration", duration, low=0, high=MAX_DURATION, low_open=True)
    scene_over, _ = split_sets(set_, protocol=False)
    systems = [("coupled_system", coupled_system_scene(A, B, k))]
    if not no_scene:
        sc = load_scene(scene, scene_over)
        systems.append((f"hgchan {sc.name}", sc))
    check_plot(plot)
    results = [stability_analysis(sc, qs, name=name, simulate=simulate,
                                  duration=duration, q_tol=q_tol, sim_q_tol=sim_tol,
                                  rtol=rtol) for name, sc in systems]

    def draw(path: Any) -> None:
        from hgchan.plotting.oscillators import plot_stability

        plot_stability(results, path)

    def render() -> None:
        out = _wide()
        for r in results:
            s = r.scene
            out.print(Text(f"{r.name}: A = {s.A:g}, B = {s.B:g}, rates "
                           f"kappa = ({s.kappa1:g}, {s.kappa2:g}), rate law {s.rate_law}, "
                           f"Y* = {s.Y_star:g}, Q in {qs[0]:g}..{qs[-1]:g} ({len(qs)} "
                           f"points)", style="bold"))
            table = Table(title_justify="left", title=Text("thresholds (bisected)"))
            for col in ("kind", "Q", "bracket", "branches", "stable"):
                table.add_column(col, justify="right" if col in ("Q", "bracket") else "left")
            for t in r.thresholds:
                table.add_row(t.kind, f"{t.Q:.6g}", f"{t.Q_lo:.6g}..{t.Q_hi:.6g}",
                              ", ".join(map(str, t.branches)), t.stable_side or "neither")
            out.print(table)
            for line in r.findings():
                out.print(Text(line))
            for line in _paper_verdict(r) if r is results[0] else []:
                out.print(Text(line, style="bold"))
            out.print("")

    def data() -> dict[str, Any]:
        return {"systems": [r.to_dict() for r in results],
                "paper_verdict": _paper_verdict(results[0])}

    emit(json_=json_, data=data, render=render, plot=plot, draw=draw)


# ----------------------------------------------------------------------- locking

@app.command("locking")
@reported
def locking(
    A: AOpt = 1.0,
    B: Annotated[float, typer.Option("--B", help="Brusselator feed B (eps = 1/B).")
                 ] = 50.0,
    k: KOpt = 10.0,
    q_min: Annotated[float, typer.Option("--q-min", help="Smallest Q (log grid).")] = 1e-4,
    q_max: Annotated[float, typer.Option("--q-max", help="Largest Q.")] = 0.12,
    n: Annotated[int, typer.Option("--n", help="Grid points in Q.")] = 40,
    duration: Annotated[Optional[float], typer.Option(
        "--duration", help="Simulated time per Q (default 20 uncoupled slow periods "
                           "(1+B)^2/(4A^2)).")] = None,
    settle: Annotated[Optional[float], typer.Option(
        "--settle", help="Leading time left out (default a third).")] = None,
    from_rest: Annotated[bool, typer.Option(
        "--from-rest", help="Start every run from rest instead of continuing from the "
                            "previous Q's end state.")] = False,
    tol: Annotated[float, typer.Option(
        "--tol", help="|T1/T2 - n| below which a point is on an integer plateau.")
    ] = 1e-2,
    rtol: Annotated[float, typer.Option(
        "--rtol", help="Integrator tolerance (atol = rtol * 1e-3).")] = 1e-7,
    plot: PlotOpt = None,
    json_: JsonOpt = False,
) -> None:
    """T1 and T2 of the supplement's coupled_system over Q against the asymptotic predictions.

    Simulated periods of Y1 (slow gel) and Y2 (fast gel, rate k) from upward crossings of their running means, T1/T2 and the rotation number; the asymptotic T2 from Y20(T2) = (1+eps)^2/(4 A eps^2) and the locking ratio n from the supplement's inequality and recursion (physics.locking). Integer plateaus of T1/T2 are listed.
    """
    from hgchan.analysis.oscillators.locking import locking_analysis
    from hgchan.physics.periods import single_oscillator_period

    from hgchan.errors import checked

    qs = _grid(q_min, q_max, n)
    check_rtol(rtol)
    # above 0.5 every ratio would be "on a plateau": |T1/T2 - n| <= 0.5 for some n
    checked("--tol", tol, low=0, high=0.5, low_open=True)
    check_plot(plot)
    if duration is None:
        duration = 20.0 * single_oscillator_period(A, B)
    res = locking_analysis(qs, A=A, B=B, k=k, duration=duration, settle=settle,
                           continuation=not from_rest, rtol=rtol, plateau_tol=tol)

    def draw(path: Any) -> None:
        from hgchan.plotting.oscillators import plot_locking

        plot_locking(res, path)

    def render() -> None:
        out = _wide()
        table = Table(title_justify="left", title=Text(
            f"coupled_system A = {A:g}, B = {B:g} (eps = {1 / B:.4g}), k = {k:g}; "
            f"tau {res.settle:g}..{res.duration:g} measured"))
        for col in ("Q", "T1 sim", "T2 sim", "T1/T2", "rotation", "T2 asym", "n pred",
                    "T1 pred", "periods"):
            table.add_column(col, justify="right")
        for p in res.points:
            pr = p.prediction
            table.add_row(f"{p.Q:.4g}", fmt(p.T1, ".2f"), fmt(p.T2, ".2f"),
                          fmt(p.ratio, ".4f"), fmt(p.rotation, ".3f"), fmt(pr.T2, ".2f"),
                          fmt(pr.n, "g") + (" (=k)" if pr.uncoupled else ""),
                          fmt(pr.T1, ".2f"), str(p.n1))
        out.print(table)
        for line in res.findings():
            out.print(Text(line))

    emit(json_=json_, data=res.to_dict, render=render, plot=plot, draw=draw)


# ----------------------------------------------------------------------- spectrum

@app.command("spectrum")
@reported
def spectrum(
    A: AOpt = 1.0,
    B: Annotated[float, typer.Option("--B", help="Brusselator feed B.")] = 3.0,
    k: KOpt = 5.0,
    q: Annotated[str, typer.Option(
        "--q", metavar="Q1,Q2,...", help="Couplings of the coupled_system runs.")
    ] = "0,0.01,0.1,1,10",
    scene: AnalysedSceneOpt = "paper-vary-q",
    scene_q: Annotated[Optional[str], typer.Option(
        "--scene-q", metavar="Q1,Q2,...",
        help="Couplings of the scene's runs (default: --q).")] = None,
    set_: SetOpt = None,
    no_scene: NoSceneOpt = False,
    duration: Annotated[Optional[float], typer.Option(
        "--duration", help="Simulated time per run (default 500 leading-order periods "
                           "(1+B)^2/(4A^2) of each system).")] = None,
    settle: Annotated[Optional[float], typer.Option(
        "--settle", help="Leading time left out (default a fifth).")] = None,
    peaks: Annotated[int, typer.Option("--peaks", help="Dominant periods listed.")] = 3,
    rtol: Annotated[float, typer.Option(
        "--rtol", help="Integrator tolerance (atol = rtol * 1e-3).")] = 1e-7,
    plot: PlotOpt = None,
    json_: JsonOpt = False,
) -> None:
    """Phase planes and Welch spectra of coupled Brusselators for several Q (the supplement's chaos_plot).

    The supplement's coupled_system (default A = 1, B = 3, k = 5) and the hgchan reduced model of SCENE, each simulated from rest at every Q; Y1 and Y2 after the settling time are resampled uniformly and passed to scipy.signal.welch; the strongest PSD maxima are listed as periods.
    """
    from hgchan.analysis.oscillators import coupled_system_scene
    from hgchan.analysis.oscillators.spectra import spectrum_runs
    from hgchan.physics.periods import single_oscillator_period
    from hgchan.scenes import load_scene

    from hgchan.errors import checked

    checked("--peaks", peaks, low=1, integer=True)
    check_rtol(rtol)
    qs = _parse_list("q", q)
    sqs = qs if scene_q is None else _parse_list("scene-q", scene_q)
    scene_over, _ = split_sets(set_, protocol=False)
    sc = None if no_scene else load_scene(scene, scene_over)
    check_plot(plot)

    def window(a: float, b: float) -> tuple[float, float]:
        d = 500.0 * single_oscillator_period(a, b) if duration is None else duration
        s = d / 5.0 if settle is None else settle
        return d, s

    d1, s1 = window(A, B)
    coupled = spectrum_runs(coupled_system_scene(A, B, k), qs, system="coupled_system",
                            duration=d1, settle=s1, rtol=rtol, count=peaks)
    runs2 = []
    if sc is not None:
        d2, s2 = window(sc.A, sc.B)
        runs2 = spectrum_runs(sc, sqs, system=f"hgchan {sc.name}", duration=d2,
                              settle=s2, rtol=rtol, count=peaks)

    def data() -> dict[str, Any]:
        return {"coupled_system": {"A": A, "B": B, "k": k, "duration": d1, "settle": s1,
                                   "runs": [r.to_dict() for r in coupled]},
                "scene": None if sc is None else {
                    "name": sc.name, "runs": [r.to_dict() for r in runs2]}}

    def draw(path: Any) -> None:
        from hgchan.plotting.oscillators import plot_spectrum

        plot_spectrum(coupled, runs2, path)

    def render() -> None:
        out = _wide()
        for title, runs in ((f"coupled_system A = {A:g}, B = {B:g}, k = {k:g}", coupled),
                            (f"hgchan scene {sc.name}" if sc is not None else "", runs2)):
            if not runs:
                continue
            table = Table(title_justify="left", title=Text(title + ": dominant periods "
                                                           "(relative power)"))
            for col in ("Q", "Y1 amplitude", "Y1 periods", "Y2 periods", "broadband Y1, Y2"):
                table.add_column(col, justify="left" if "periods" in col else "right")
            for r in runs:
                def cell(lst):
                    return ", ".join(f"{T:.4g} ({w:.2g})" for T, w in lst) or "-"

                amp = float(r.Y[:, 0].max() - r.Y[:, 0].min()) if r.Y.size else math.nan
                table.add_row(f"{r.Q:g}", fmt(amp, ".3g"),
                              cell(r.dominant[0]) if r.oscillating else "no oscillation",
                              cell(r.dominant[1]) if r.oscillating else "",
                              f"{fmt(r.broadband[0], '.2g')}, {fmt(r.broadband[1], '.2g')}")
            out.print(table)
        out.print(Text("broadband: share of the power away from the 20 strongest spectral "
                       "lines (~0 periodic or quasi-periodic, large for a continuous, "
                       "chaotic spectrum)."))

    emit(json_=json_, data=data, render=render, plot=plot, draw=draw)


# ----------------------------------------------------------------------- levels

@app.command("levels")
@reported
def levels(
    n_levels: Annotated[str, typer.Option(
        "--levels", metavar="M[,M...]",
        help="Numbers of levels to optimise, 2 to 8 (e.g. 4, or 2,3,4,8).")] = "4",
    noise: Annotated[float, typer.Option(
        "--noise", help="Period jitter: relative (std of log T) by default, in tau with "
                        "--absolute.")] = 0.05,
    absolute: Annotated[bool, typer.Option(
        "--absolute", help="The jitter is Gaussian in T with --noise in tau.")] = False,
    strain_range: Annotated[Optional[str], typer.Option(
        "--range", metavar="LO,HI",
        help="Strain range (default: the protocol's lowest to highest level).")] = None,
    criterion: Annotated[str, typer.Option(
        "--criterion", help="mi (maximise the mutual information) or ser (minimise the "
                            "ML symbol error rate).")] = "mi",
    scene: Annotated[str, typer.Option("--scene", "-s", metavar="NAME|FILE",
                                       help="Scene: its strong-coupling period law.")
                     ] = "paper-send-signal",
    protocol: Annotated[str, typer.Option("--protocol", "-p", metavar="NAME|FILE",
                                          help="Protocol: the default range, dtau.")
                        ] = "paper-ternary",
    set_: SetOpt = None,
    json_: JsonOpt = False,
) -> None:
    """Level sets that maximise the soft-output mutual information (or minimise the SER) in a strain range.

    Channel model: log T ~ N(log T(E), noise^2) (or T ~ N(T(E), noise^2) with --absolute), T(E) the scene's strong-coupling period law; quadrature of the definitions, L-BFGS-B over all M strains (hgchan.analysis.levels). Beside each optimum: the same M levels equally spaced in strain. Exit 2 on bad input.
    """
    from hgchan.analysis.levels import evaluate_levels, optimise_levels
    from hgchan.decoder import FormulaDecoder
    from hgchan.errors import InputError
    from hgchan.protocols import load_protocol
    from hgchan.scenes import load_scene

    try:
        ms = [int(v) for v in n_levels.split(",") if v.strip()]
    except ValueError:
        raise InputError("levels", n_levels, "must be integers from 2 to 8") from None
    if not ms or any(not 2 <= m <= 8 for m in ms):
        raise InputError("levels", n_levels, "must be integers from 2 to 8")
    scene_over, protocol_over = split_sets(set_)
    sc = load_scene(scene, scene_over)
    pr = load_protocol(protocol, protocol_over)
    if strain_range is None:
        lo, hi = float(min(pr.levels)), float(max(pr.levels))
    else:
        parts = strain_range.split(",")
        try:
            lo, hi = (float(v) for v in parts)
        except ValueError:
            raise InputError("range", strain_range, "must be LO,HI (two numbers)") from None
    law = FormulaDecoder(sc, pr).period_of_strain
    slot = pr.dtau + pr.guard
    rows = []
    for m in ms:
        best = optimise_levels(law, m, noise, (lo, hi), criterion=criterion,
                               absolute=absolute)
        even = evaluate_levels(law, [lo + (hi - lo) * k / (m - 1) for k in range(m)], noise,
                               absolute=absolute)
        rows.append({"M": m, "optimised": best.to_record(), "equal_strain": even.to_record(),
                     "mi_per_tau": best.mutual_information / slot,
                     "equal_mi_per_tau": even.mutual_information / slot})

    def render() -> None:
        out = _wide()
        unit = "tau" if absolute else "relative (std of log T)"
        table = Table(title_justify="left", title=Text(
            f"levels in E = [{lo:g}, {hi:g}], scene {sc.name}, jitter {noise:g} {unit}, "
            f"criterion {criterion}; per tau at dtau + guard = {slot:g}"))
        for col in ("M", "optimised levels", "periods", "I bits/sym", "SER", "I/tau",
                    "equal-in-E I", "equal-in-E SER"):
            table.add_column(col, justify="right")
        for r in rows:
            b, e = r["optimised"], r["equal_strain"]
            table.add_row(str(r["M"]), ", ".join(f"{v:.4f}" for v in b["levels"]),
                          ", ".join(f"{v:.2f}" for v in b["periods"]),
                          fmt(b["mutual_information"], ".4f"), fmt(b["ser"], ".3g"),
                          fmt(r["mi_per_tau"], ".4f"), fmt(e["mutual_information"], ".4f"),
                          fmt(e["ser"], ".3g"))
        out.print(table)

    emit(json_=json_, data=lambda: {"scene": sc.name, "protocol": pr.name, "range": [lo, hi],
                                    "noise": noise, "absolute": absolute,
                                    "criterion": criterion, "rows": rows},
         render=render)
