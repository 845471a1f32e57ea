#!/usr/bin/env python
"""Benchmark of the reduced channel (docs/design.md §3) against baseline integrators.

    python benchmarks/reduced_channel.py [--repeat N] [--quick] [--radau]

Cases (scene ``paper-send-signal``, protocol ``paper-ternary``, message "PRR" = 9 symbols):

1. Q = 40 (the paper), 9 x 250 tau = 2250 tau;
2. Q = 1000 (stiff coupling), same schedule;
3. B = 50, with dtau = 2000: the periods at B = 50 are 316-550 tau (E = 0.4 .. 0), so
   windows of 250 tau hold no full period; 2000 tau holds 3.6-6.3 periods, i.e. at least
   two measured periods per window after the settling one (18000 tau in all).

Solvers: (a) hgchan's ``ReducedChannel`` (compiled RODAS4 with exact event location);
(b) ``scipy.integrate.solve_ivp(method="LSODA")`` on the same four ODEs written in plain
Python/numpy, analytic Jacobian, terminal threshold events, one ``solve_ivp`` call per smooth
piece; (c) libRoadRunner CVODE on an SBML model with threshold events (optional).

Accuracy is compared at equal *accuracy*, not equal tolerance: the metric is the maximum
relative error of the 9 per-window periods (``hgchan.receiver.measure_periods`` on gel 1's
width 1/Phi1) against a reference from hgchan at rtol = 1e-11, atol = 1e-14 (cross-checked
with scipy LSODA at the same tolerance). Each solver runs a tolerance ladder (atol = 1e-3 rtol);
the headline table picks, per case and target error, the loosest rung from which on every
tighter rung meets the target.
"""

from __future__ import annotations

import argparse
import gc
import importlib.util
import os
import statistics
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"
if importlib.util.find_spec("hgchan") is None and SRC.is_dir():
    sys.path.insert(0, str(SRC))

import numpy as np  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402

from _common import Table, count, get_console, machine_lines, numba_cache_present, say  # noqa: E402

from hgchan.physics.compression import compressed_polymer_fraction  # noqa: E402
from hgchan.physics.kinetics import (brusselator_jacobian_entries,  # noqa: E402
                                     brusselator_rates)
from hgchan.protocols import load_protocol  # noqa: E402
from hgchan.receiver import measure_periods  # noqa: E402
from hgchan.scenes import Scene, load_scene  # noqa: E402
from hgchan.transmitter import StrainSchedule, transmit  # noqa: E402

MESSAGE = "PRR"
REF_RTOL, REF_ATOL = 1e-11, 1e-14
ATOL_FACTOR = 1e-3  # atol = ATOL_FACTOR * rtol on every rung (hgchan's default ratio)
FULL_LADDER = (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8)
QUICK_LADDER = (1e-4, 1e-6)
TARGETS = (1e-4, 1e-6)
MERGE_TOL = 1e-9  # = ReducedChannel's default merge_tol


# --------------------------------------------------------------------------- cases


@dataclass
class Case:
    name: str
    scene: Scene
    schedule: StrainSchedule
    note: str = ""
    ref_periods: np.ndarray = field(default_factory=lambda: np.empty(0))


def make_cases() -> list[Case]:
    base = load_scene("paper-send-signal")
    cases = []
    for name, scene, dtau, note in (
        ("Q=40", base, None, "paper"),
        ("Q=1000", base.replace(Q=1000.0), None, "stiff coupling"),
        ("B=50", base.replace(B=50.0), 2000.0, "dtau=2000 (T~316-550)"),
    ):
        proto = load_protocol("paper-ternary", {"dtau": dtau} if dtau else None)
        sched = transmit(proto.encode(MESSAGE), proto.levels, proto.dtau, guard=proto.guard)
        cases.append(Case(name, scene, sched, f"{note}; {sched.duration:g} tau"))
    return cases


# --------------------------------------------------------------------------- results


@dataclass
class Run:
    """What one solver run produced, in a solver-independent form."""

    t: np.ndarray                 # gel-1 width record: times (jump pairs at events) ...
    w: np.ndarray                 # ... and widths 1/Phi1
    steps: int | None = None
    rejected: int | None = None
    rhs: int | None = None
    jac: int | None = None
    switches: int | None = None   # threshold switches of both gels
    merged: int | None = None     # of which switched together with the other gel


@dataclass
class Rung:
    case: str
    solver: str
    rtol: float
    atol: float
    time: float = float("nan")    # median wall time [s]
    repeat: int = 0
    error: float = float("nan")   # max relative period error vs reference
    run: Run | None = None
    failure: str = ""


def period_error(case: Case, run: Run) -> float:
    periods = measure_periods(run.t, run.w, case.schedule.windows()).periods
    err = np.abs(periods / case.ref_periods - 1.0)
    return float(np.max(err)) if np.all(np.isfinite(err)) else float("inf")


def timed(fn: Callable[[], Run], repeat: int) -> tuple[float, Run]:
    times = []
    out = None
    for _ in range(repeat):
        gc.collect()
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


# --------------------------------------------------------------------------- (a) hgchan


def hgchan_runner(case: Case, rtol: float, atol: float, max_steps: int = 2_000_000):
    from hgchan.channel.reduced import ReducedChannel

    ch = ReducedChannel(case.scene, rtol=rtol, atol=atol, max_steps=max_steps)

    def run() -> Run:
        tr = ch.transmit(case.schedule)
        st = tr.stats
        sw = np.isin(tr.events.kind, ("deswell", "reswell"))
        return Run(tr.t, tr.receiver_width, st["steps"], st["rejected"], st["rhs_evals"],
                   st["jac_evals"], int(sw.sum()), int((sw & tr.events.merged).sum()))
    return run


# --------------------------------------------------------------------------- (b) scipy


def scipy_runner(case: Case, rtol: float, atol: float, method: str = "LSODA"):
    """solve_ivp on the reduced model in plain Python, restarted at every threshold event.

    solve_ivp reports only the first of several terminal events that fire within one step,
    so at each restart the other gel is checked: switched too if it has crossed already or
    lies within MERGE_TOL (in time) of the threshold while heading across, as hgchan does.
    """
    s = case.scene
    if s.rate_law != "linear" or s.gap != "ell" or s.kappa1 != 1 or s.kappa2 != 1:
        raise ValueError("the scipy baseline implements rate_law=linear, gap=ell, kappa=1")
    A, B, Q, Ys, Pinf = s.A, s.B, s.coupling, s.Y_star, s.Phi_inf
    sched = case.schedule
    segs = [(float(sched.switch_times[k]), float(sched.switch_times[k + 1]), float(E),
             compressed_polymer_fraction(float(E), 1.0, s.m),
             compressed_polymer_fraction(float(E), Pinf, s.m))
            for k, E in enumerate(sched.levels)]
    y_init = np.array([s.X0, s.Y0, s.X0, s.Y0], dtype=float)

    def ev1(t, y):
        return y[1] - Ys

    def ev2(t, y):
        return y[3] - Ys

    ev1.terminal = ev2.terminal = True

    def model(r1: float, r2: float, w1: float, w2: float):
        # the one Brusselator (hgchan.physics.kinetics), plus the coupling
        def fun(t, y):
            X1, Y1, X2, Y2 = y
            rx1, ry1 = brusselator_rates(X1, Y1, A, B)
            rx2, ry2 = brusselator_rates(X2, Y2, A, B)
            return np.array([r1 * rx1 + w1 * (X2 - X1), r1 * ry1 + w1 * (Y2 - Y1),
                             r2 * rx2 + w2 * (X1 - X2), r2 * ry2 + w2 * (Y1 - Y2)])

        def jac(t, y):
            X1, Y1, X2, Y2 = y
            a1, b1, c1, d1 = brusselator_jacobian_entries(X1, Y1, A, B)
            a2, b2, c2, d2 = brusselator_jacobian_entries(X2, Y2, A, B)
            return np.array([
                [r1 * a1 - w1, r1 * b1, w1, 0.0],
                [r1 * c1, r1 * d1 - w1, 0.0, w1],
                [w2, 0.0, r2 * a2 - w2, r2 * b2],
                [0.0, w2, r2 * c2, r2 * d2 - w2]])
        return fun, jac

    def run() -> Run:
        y = y_init.copy()
        modes = [int(y[1] > Ys), int(y[3] > Ys)]
        tw = [0.0]
        w = [1.0 / (Pinf if modes[0] else 1.0)]
        steps = nfev = njev = switches = merged = 0
        t = 0.0
        for ta, tb, E, lo, hi in segs:
            t = ta
            while t < tb:
                phi1 = Pinf if modes[0] else 1.0
                phi2 = hi if modes[1] else lo
                fun, jac = model(phi1, phi2, Q * phi1, Q * (1.0 - E) * phi2)
                ev1.direction = -1.0 if modes[0] else 1.0
                ev2.direction = -1.0 if modes[1] else 1.0
                sol = solve_ivp(fun, (t, tb), y, method=method, jac=jac, events=(ev1, ev2),
                                rtol=rtol, atol=atol)
                if sol.status < 0:
                    raise RuntimeError(f"{method} failed at tau = {sol.t[-1]:g}: {sol.message}")
                steps += sol.t.size - 1
                nfev += int(sol.nfev)
                njev += int(sol.njev)
                t = float(sol.t[-1])
                y = sol.y[:, -1].copy()
                if sol.status != 1:
                    continue
                first = 0 if sol.t_events[0].size else 1
                switch = [first]
                other = 1 - first
                g = y[1 + 2 * other] - Ys
                rate = fun(t, y)[1 + 2 * other]
                crossed = g >= 0 if modes[other] == 0 else g <= 0
                heading = rate > 0 if modes[other] == 0 else rate < 0
                if crossed or (heading and abs(g) <= abs(rate) * MERGE_TOL):
                    switch.append(other)
                    merged += 1
                for gel in switch:
                    modes[gel] = 1 - modes[gel]
                    switches += 1
                    if gel == 0:
                        tw += [t, t]
                        w += [w[-1], 1.0 / (Pinf if modes[0] else 1.0)]
        tw.append(t)
        w.append(w[-1])
        return Run(np.array(tw), np.array(w), steps, None, nfev, njev, switches, merged)
    return run


# --------------------------------------------------------------------------- (c) roadrunner


def _sbml(case: Case) -> str:
    """SBML L3V1: the four ODEs as rate rules, gel modes m1, m2 switched by events on
    Y_i > Y* / Y_i < Y*, strain steps as time events."""
    s, sched = case.scene, case.schedule

    def num(v: float) -> str:
        return repr(float(v))

    def math(x: str) -> str:
        return f'<math xmlns="http://www.w3.org/1998/Math/MathML">{x}</math>'

    def ci(n: str) -> str:
        return f"<ci>{n}</ci>"

    def cn(v: float) -> str:
        return f"<cn>{num(v)}</cn>"

    def ap(op: str, *args: str) -> str:
        return f"<apply><{op}/>{''.join(args)}</apply>"

    time_sym = ('<csymbol encoding="text" '
                'definitionURL="http://www.sbml.org/sbml/symbols/time">time</csymbol>')
    E0 = float(sched.levels[0])
    values = dict(A=s.A, B=s.B, Q=s.coupling, Ys=s.Y_star, Pinf=s.Phi_inf, E=E0,
                  lo=compressed_polymer_fraction(E0, 1.0, s.m),
                  hi=compressed_polymer_fraction(E0, s.Phi_inf, s.m), m1=0.0, m2=0.0,
                  X1=s.X0, Y1=s.Y0, X2=s.X0, Y2=s.Y0, phi1=1.0, phi2=1.0)
    params = "".join(f'<parameter id="{k}" value="{num(v)}" constant="false"/>'
                     for k, v in values.items())
    rules = [
        f'<assignmentRule variable="phi1">'
        f'{math(ap("plus", cn(1), ap("times", ci("m1"), ap("minus", ci("Pinf"), cn(1)))))}'
        f'</assignmentRule>',
        f'<assignmentRule variable="phi2">'
        f'{math(ap("plus", ci("lo"), ap("times", ci("m2"), ap("minus", ci("hi"), ci("lo")))))}'
        f'</assignmentRule>']
    weight = {1: ap("times", ci("Q"), ci("phi1")),
              2: ap("times", ci("Q"), ap("minus", cn(1), ci("E")), ci("phi2"))}
    for i, j in ((1, 2), (2, 1)):
        X, Y = f"X{i}", f"Y{i}"
        q = ap("times", ci(X), ci(X), ci(Y))
        rx = ap("minus", ap("plus", ci("A"), q), ap("times", ap("plus", cn(1), ci("B")), ci(X)))
        ry = ap("minus", ap("times", ci("B"), ci(X)), q)
        for var, react, other in ((X, rx, f"X{j}"), (Y, ry, f"Y{j}")):
            rhs = ap("plus", ap("times", ci(f"phi{i}"), react),
                     ap("times", weight[i], ap("minus", ci(other), ci(var))))
            rules.append(f'<rateRule variable="{var}">{math(rhs)}</rateRule>')
    events = []

    def event(eid: str, trigger: str, assigns: list[tuple[str, str]]) -> None:
        a = "".join(f'<eventAssignment variable="{k}">{math(v)}</eventAssignment>'
                    for k, v in assigns)
        events.append(f'<event id="{eid}" useValuesFromTriggerTime="true">'
                      f'<trigger initialValue="true" persistent="true">{math(trigger)}</trigger>'
                      f'<listOfEventAssignments>{a}</listOfEventAssignments></event>')

    for i in (1, 2):
        event(f"deswell{i}", ap("gt", ci(f"Y{i}"), ci("Ys")), [(f"m{i}", cn(1))])
        event(f"reswell{i}", ap("lt", ci(f"Y{i}"), ci("Ys")), [(f"m{i}", cn(0))])
    for k in range(1, sched.n_slots):
        E = float(sched.levels[k])
        event(f"strain{k}", ap("geq", time_sym, cn(sched.switch_times[k])),
              [("E", cn(E)), ("lo", cn(compressed_polymer_fraction(E, 1.0, s.m))),
               ("hi", cn(compressed_polymer_fraction(E, s.Phi_inf, s.m)))])
    return ('<?xml version="1.0" encoding="UTF-8"?>'
            '<sbml xmlns="http://www.sbml.org/sbml/level3/version1/core" level="3" version="1">'
            '<model id="hgchan_reduced"><listOfParameters>' + params + '</listOfParameters>'
            '<listOfRules>' + "".join(rules) + '</listOfRules>'
            '<listOfEvents>' + "".join(events) + '</listOfEvents></model></sbml>')


_RR_MODELS: dict[str, Any] = {}
_RR_SETUP: dict[str, float] = {}


def roadrunner_runner(case: Case, rtol: float, atol: float):
    import roadrunner

    if case.name not in _RR_MODELS:
        t0 = time.perf_counter()
        r = roadrunner.RoadRunner(_sbml(case))
        _RR_SETUP[case.name] = time.perf_counter() - t0
        r.timeCourseSelections = ["time", "m1", "m2"]
        r.integrator.variable_step_size = True
        r.integrator.max_output_rows = 50_000_000
        r.integrator.maximum_num_steps = 10_000_000
        _RR_MODELS[case.name] = r
    r = _RR_MODELS[case.name]
    Pinf = case.scene.Phi_inf
    duration = float(case.schedule.duration)

    def run() -> Run:
        r.resetAll()  # also resets the event-assigned parameters (modes, strain)
        r.integrator.relative_tolerance = rtol
        r.integrator.absolute_tolerance = atol
        res = np.asarray(r.simulate(0.0, duration))
        t, m1, m2 = res[:, 0], res[:, 1], res[:, 2]
        k = np.flatnonzero(np.diff(m1) != 0) + 1  # rows after a gel-1 switch (same time)
        tw = np.concatenate([[t[0]], np.repeat(t[k], 2), [t[-1]]])
        after = np.where(m1[k] != 0, 1.0 / Pinf, 1.0)
        before = np.concatenate([[1.0 / Pinf if m1[0] else 1.0], after[:-1]])
        w = np.concatenate([[before[0]], np.column_stack([before, after]).ravel(),
                            [after[-1] if k.size else before[0]]])
        n2 = int(np.count_nonzero(np.diff(m2)))
        # variable-step output: about one row per CVODE step, plus rows at events
        return Run(tw, w, int(t.size - 1), None, None, None, k.size + n2)
    return run


def roadrunner_status() -> str | None:
    """None if roadrunner works, else the reason it is skipped."""
    try:
        import roadrunner  # noqa: F401
    except Exception:  # noqa: BLE001
        return "skipped (libroadrunner not installed)"
    return None


# --------------------------------------------------------------------------- CLI process


def time_cli(repeat: int = 5) -> tuple[str, float, list[float]]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(SRC)] + [p for p in
                                         env.get("PYTHONPATH", "").split(os.pathsep) if p])
    cmd = [sys.executable, "-m", "hgchan", "send", MESSAGE]
    times = []
    for k in range(repeat + 1):
        t0 = time.perf_counter()
        try:
            proc = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=120,
                                  cwd=str(ROOT))
        except subprocess.TimeoutExpired:
            return "unavailable (timeout)", float("nan"), []
        dt = time.perf_counter() - t0
        if proc.returncode != 0:
            last = (proc.stderr.strip().splitlines() or ["?"])[-1][:70]
            return f"unavailable (exit {proc.returncode}: {last})", float("nan"), []
        if k:  # the first run is the warm-up
            times.append(dt)
    return "ok", statistics.median(times), times


# --------------------------------------------------------------------------- output





def ms(x: float) -> str:
    return "-" if not np.isfinite(x) else f"{1e3 * x:.1f}" if x >= 0.1 else f"{1e3 * x:.2f}"


def sci(x: float | None) -> str:
    if x is None:
        return "n/a"
    if not np.isfinite(x):
        return "inf" if x > 0 else "-"
    return f"{x:.1e}"





# --------------------------------------------------------------------------- main



def _roadrunner_version() -> dict[str, str]:
    try:
        import roadrunner
        return {"libroadrunner": roadrunner.__version__}
    except Exception:  # noqa: BLE001 - optional benchmark dependency
        return {"libroadrunner": "not installed"}


def headline_pick(rungs: list[Rung], target: float) -> Rung | None:
    """Loosest rung from which on every tighter rung meets the target."""
    ok = [r for r in rungs if not r.failure]
    ok.sort(key=lambda r: -r.rtol)
    pick = None
    for r in reversed(ok):  # from the tightest up
        if r.error <= target:
            pick = r
        else:
            break
    return pick


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=None,
                    help="timed runs per rung for hgchan and roadrunner (default 7; "
                         "scipy uses min(3, N))")
    ap.add_argument("--quick", action="store_true",
                    help="smoke test: 2 rungs, repeat 3, no cross-checks")
    ap.add_argument("--radau", action="store_true",
                    help="also cross-check the reference with scipy Radau at rtol 1e-11 "
                         "(slow: about a minute per case)")
    ap.add_argument("--plain", action="store_true", help="plain text tables instead of rich")
    args = ap.parse_args(argv)
    repeat = args.repeat if args.repeat is not None else (3 if args.quick else 7)
    repeat_scipy = max(1, min(3, repeat))
    ladder = QUICK_LADDER if args.quick else FULL_LADDER
    console = get_console(args.plain)
    wall0 = time.perf_counter()

    cases = make_cases()

    # cold first call (numba cache load, or compilation if there is no cache)
    cache = numba_cache_present("_rodas.advance_reduced_kernel-*.nbi")
    t0 = time.perf_counter()
    hgchan_runner(cases[0], 1e-5, 1e-8)()
    cold = time.perf_counter() - t0

    # CLI process (another engineer's code: may be unavailable; retried at the end)
    cli = time_cli()

    # references and cross-checks
    ref_table = Table("Reference (hgchan rtol=1e-11, atol=1e-14) and cross-checks",
                      ["case", "schedule", "ref time [s]", "ref steps", "periods (E=0, 0.2, 0.4)",
                       "LSODA 1e-11 vs ref", "Radau 1e-11 vs ref"], right={2, 3, 5, 6})
    for case in cases:
        t0 = time.perf_counter()
        ref = hgchan_runner(case, REF_RTOL, REF_ATOL, max_steps=100_000_000)()
        t_ref = time.perf_counter() - t0
        wp = measure_periods(ref.t, ref.w, case.schedule.windows())
        if not np.all(wp.ok):
            raise SystemExit(f"{case.name}: reference has windows without a settled period: "
                             f"{wp.status}")
        case.ref_periods = wp.periods
        by_level = {float(E): p for E, p in zip(case.schedule.levels, wp.periods)}
        checks = []
        for method, wanted in (("LSODA", not args.quick), ("Radau", args.radau)):
            if not wanted:
                checks.append("not run" if method == "LSODA" else "not run (--radau)")
                continue
            try:
                checks.append(sci(period_error(case, scipy_runner(case, REF_RTOL, REF_ATOL,
                                                                  method)())))
            except RuntimeError as exc:
                checks.append(f"failed: {exc}"[:40])
        ref_table.add(case.name, case.note, f"{t_ref:.2f}", count(ref.steps),
                      ", ".join(f"{by_level[E]:.6f}" for E in sorted(by_level)), *checks)

    # ladders
    rr_skip = roadrunner_status()
    solvers: list[tuple[str, Callable, int]] = [
        ("hgchan RODAS4", hgchan_runner, repeat),
        ("scipy LSODA", scipy_runner, repeat_scipy),
    ]
    if rr_skip is None:
        solvers.append(("roadrunner CVODE", roadrunner_runner, repeat))
    results: dict[tuple[str, str], list[Rung]] = {}
    for case in cases:
        for solver, make, n in solvers:
            rows = results.setdefault((case.name, solver), [])
            for rtol in ladder:
                rung = Rung(case.name, solver, rtol, ATOL_FACTOR * rtol, repeat=n)
                try:
                    fn = make(case, rtol, rung.atol)
                    fn()  # untimed warm-up (allocations, roadrunner model already loaded)
                    rung.time, rung.run = timed(fn, n)
                    rung.error = period_error(case, rung.run)
                except Exception as exc:  # noqa: BLE001  (a failed rung is a result)
                    rung.failure = f"{type(exc).__name__}: {exc}"[:60]
                rows.append(rung)

    if cli[0] != "ok":
        cli = time_cli()
        cli = (cli[0] + " [after retry]" if cli[0] != "ok" else "ok [on retry]",) + cli[1:]

    # ---- output
    say(console, "hgchan benchmark: reduced channel, message 'PRR' (9 symbols), scene "
                 "paper-send-signal, protocol paper-ternary")
    for line in machine_lines(_roadrunner_version()):
        say(console, line)
    say(console, f"repeat    {repeat} (hgchan, roadrunner), {repeat_scipy} (scipy); "
                 f"times are medians; atol = {ATOL_FACTOR:g} x rtol"
                 + ("; QUICK MODE" if args.quick else ""))
    say(console, f"cold      first ReducedChannel.transmit call in this process: {cold:.2f} s "
                 f"(numba cache {'present: load' if cache else 'absent: compile'}), "
                 f"excluded from the timings")
    if _RR_SETUP:
        say(console, "          roadrunner SBML load + JIT per case: "
            + ", ".join(f"{k} {v:.2f} s" for k, v in _RR_SETUP.items()) + " (excluded)")
    say(console, "")
    ref_table.print(console)

    lad = Table("Tolerance ladder (error = max relative error of the 9 window periods vs "
                "reference)",
                ["case", "solver", "rtol", "time [ms]", "steps", "rejected", "rhs evals",
                 "jac evals", "switches (merged)", "period error"], right={2, 3, 4, 5, 6, 7, 8, 9})
    for case in cases:
        for solver, _, _ in solvers:
            for rung in results[(case.name, solver)]:
                if rung.failure:
                    lad.add(case.name, solver, sci(rung.rtol), "-", "", "", "", "", "",
                            rung.failure)
                    continue
                r = rung.run
                sw = "n/a" if r.switches is None else (
                    f"{r.switches}" + ("" if r.merged is None else f" ({r.merged})"))
                lad.add(case.name, solver, sci(rung.rtol), ms(rung.time), count(r.steps),
                        count(r.rejected), count(r.rhs), count(r.jac), sw, sci(rung.error))
        if rr_skip is not None:
            lad.add(case.name, "roadrunner CVODE", "", "", "", "", "", "", "", rr_skip)
        lad.section()
    lad.print(console)

    cols = ["case", "target"]
    for solver, _, _ in solvers:
        cols += [f"{solver.split()[0]} rtol", f"{solver.split()[0]} [ms]"]
    cols += ["scipy/hgchan"] + (["rr/hgchan"] if rr_skip is None else [])
    head = Table("Equal accuracy: loosest rung from which on every tighter rung has period "
                 "error <= target", cols, right=set(range(1, len(cols))))
    for case in cases:
        for target in TARGETS:
            picks = [headline_pick(results[(case.name, s)], target) for s, _, _ in solvers]
            row: list[str] = [case.name, f"<= {target:.0e}"]
            for p in picks:
                row += ["none" if p is None else sci(p.rtol), "-" if p is None else ms(p.time)]
            hg = picks[0]
            for p in picks[1:]:
                row.append("-" if p is None or hg is None else f"{p.time / hg.time:.1f}x")
            head.add(*row)
        head.section()
    head.print(console)

    proc = Table("Whole process", ["command", "status", "median [s]", "runs [s]"],
                 right={2})
    proc.add(f"python -m hgchan send {MESSAGE}", cli[0], "-" if not np.isfinite(cli[1])
             else f"{cli[1]:.3f}", ", ".join(f"{x:.3f}" for x in cli[2]))
    proc.print(console)

    notes = [
        "notes:",
        "- error: measure_periods on gel 1's width 1/Phi1; the scipy and roadrunner width "
        "records are piecewise constant with jump pairs at gel 1's switches (the same signal "
        "hgchan records).",
        "- scipy solve_ivp reports only the first of several coincident terminal events; the "
        "baseline restarts at each event and checks the other gel there (switches it too if "
        "crossed or within 1e-9 tau of Y*), one solve_ivp call per smooth piece and strain "
        "segment, analytic jac=. '(merged)' counts such joint switches (hgchan merges within "
        "merge_tol = 1e-9 the same way).",
        "- scipy rhs evals = nfev (event-function calls not counted); roadrunner exposes no "
        "CVODE counters: its 'steps' are the output rows of variable-step mode (about one per "
        "CVODE step, plus rows at events); "
        "its Jacobian is roadrunner's own (no user Jacobian); coincident events fire natively.",
        "- hgchan steps count accepted steps; rhs evals = 6 x (accepted + rejected + "
        "event-location steps) + 2 per located event (g's rates for the Hermite start).",
        f"- B=50 uses dtau = 2000 (9 x 2000 = 18000 tau): at B = 50 the periods are 316-550 tau, "
        "so 250-tau windows hold no full period.",
        f"- total benchmark wall time {time.perf_counter() - wall0:.0f} s",
    ]
    for n in notes:
        say(console, n)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
