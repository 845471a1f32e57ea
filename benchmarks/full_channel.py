#!/usr/bin/env python
"""Benchmark of the full channel (py-pde model, docs/design.md §2) against py-pde's scipy path.

    python benchmarks/full_channel.py [--quick] [--repeat N] [--cap S] [--plain]

1. Message "PRR" (protocol ``paper-ternary``, decoder ``calibrated``: a 3-symbol preamble
   0, 1, 2 in front of the 9 message symbols, so 12 slots):

   - ``short-gap-full`` with ``dtau = 500``: 12 x 500 = 6000 tau (4500 tau of message);
   - ``paper-send-signal-full`` with ``dtau = 250`` (the paper's): 12 x 250 = 3000 tau. It
     does not decode (its period is ~830 tau at E = 0): printed as it is.

   Both at ``cells = 24`` per subdomain (FullChannel's default), rtol 1e-5, atol 1e-8.
   Solvers on the same equations (``TwoGelPDE``, its py-pde numba rate
   ``eq.make_pde_rhs(state, backend="numba")``):

   (a) hgchan: ``hgchan.link.send`` with ``model="full"`` (FullChannel -> RodasEventSolver);
   (b) baseline: ``scipy.integrate.solve_ivp(method="BDF", jac_sparsity=S)`` on py-pde's
       rate, which is what py-pde's ``ScipySolver`` wraps. It has no events, so the threshold
       switches are terminal ``events`` of solve_ivp on ``_full_kernel.event_value`` of the
       packed state; at each one the gel modes in the ``aux`` field are switched with
       hgchan's rules (Schmitt band, merge of the other gel within 1e-9 tau, sliding when a
       gel switches back within 0.05 tau) and the integration restarts. Strain steps are
       applied undrained at the slot boundaries, as ``_full_kernel.begin_segment`` does.
   (c) the same baseline without the sliding rule (band only): may chatter; run once
       with a wall-time cap and reported as far as it got.

2. Grid scaling: ``short-gap-full`` at E = 0.2 for 600 tau, cells per subdomain 8 .. 64.

3. Target: the full PRR run (short-gap-full, dtau 500) decodes in <= 15 s and >= 3x faster
   than the baseline.

4. Chemical noise (issue 10, item 5): hgchan's full model with ``chemical_noise`` = sigma
   (seed 1) against the deterministic run of the same scene, cells and rtol in the same
   process, as wall time per tau and steps per tau, and their ratio. ``short-gap-full`` and
   ``paper-send-signal-full`` at E = 0.2, cells 8/12/24 (8/12 with --quick); noisy runs
   over ``NOISE_T`` tau, deterministic ones over ``SCALING_T``. The last column is the
   finest diffusive rate D/dx^2 of the gels (D = 1/Da, dx = a0/cells): the noisy step
   tracks it (docs/design.md §3.2).
"""

from __future__ import annotations

import argparse
import gc
import importlib.util
import json
import os
import statistics
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"
if importlib.util.find_spec("hgchan") is None and SRC.is_dir():
    sys.path.insert(0, str(SRC))

import numpy as np  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402

from _common import Table, count, get_console, machine_lines, numba_cache_present, say  # noqa: E402

from hgchan.decoder import make_decoder  # noqa: E402
from hgchan.link import decode_text, send  # noqa: E402
from hgchan.physics.compression import compressed_polymer_fraction  # noqa: E402
from hgchan.protocols import Protocol, load_protocol  # noqa: E402
from hgchan.receiver import measure_periods  # noqa: E402
from hgchan.scenes import Scene, load_scene  # noqa: E402
from hgchan.transmitter import StrainSchedule, transmit  # noqa: E402

MESSAGE = "PRR"
PROTOCOL = "paper-ternary"
DECODER = "calibrated"
CELLS = 24
RTOL, ATOL = 1e-5, 1e-8
MERGE_TOL = 1e-9       # FullChannel defaults
SLIDE_WINDOW = 0.05
TARGET_WALL = 15.0     # s, the target for the full PRR run
TARGET_RATIO = 3.0
SCALING_CELLS = (8, 16, 32, 64)
SCALING_E, SCALING_T = 0.2, 600.0
NOISE_SIGMAS = (0.001, 0.05)
NOISE_T = 2.0          # tau per noisy run (a noisy tau costs seconds)
NOISE_CELLS = (8, 12, 24)

# --------------------------------------------------------------------------- cases


@dataclass
class Case:
    name: str
    scene: Scene
    protocol: Protocol
    schedule: StrainSchedule
    note: str


def make_case(scene_name: str, dtau: float) -> Case:
    scene = load_scene(scene_name)
    proto = load_protocol(PROTOCOL, {"dtau": dtau})
    sched = transmit(proto.encode(MESSAGE), proto.levels, proto.dtau, guard=proto.guard,
                     preamble=proto.preamble_symbols)
    return Case(scene_name, scene, proto, sched,
                f"dtau={dtau:g}: {sched.n_slots} x {dtau:g} = {sched.duration:g} tau")


def prr_cases() -> list[Case]:
    return [make_case("short-gap-full", 500.0), make_case("paper-send-signal-full", 250.0)]


def scaling_schedule() -> StrainSchedule:
    return StrainSchedule.constant(SCALING_E, SCALING_T)


# --------------------------------------------------------------------------- results


@dataclass
class Result:
    solver: str
    wall: float = float("nan")          # median [s]
    walls: list[float] = field(default_factory=list)
    t_reached: float = float("nan")
    finished: bool = False
    note: str = ""
    steps: int | None = None
    rejected: int | None = None
    rhs: int | None = None
    jac: int | None = None
    lu: int | None = None
    switches: int | None = None
    slides: int | None = None
    restarts: int | None = None
    decoded: str = ""
    ok: bool | None = None
    periods: np.ndarray | None = None
    rss_peak: float = float("nan")      # MiB
    rss_delta: float = float("nan")     # MiB over the RSS before the run


def decode_record(case: Case, t: np.ndarray, w: np.ndarray) -> tuple[str, bool, np.ndarray]:
    """Receiver and decoder on a gel-1 width record, as ``link.send_symbols`` does."""
    periods = measure_periods(t, w, case.schedule.windows(), settle_periods=1)
    dec = make_decoder(DECODER, case.scene, case.protocol).decode(periods,
                                                                  case.schedule.preamble)
    text = decode_text(case.protocol, dec.symbols)
    ok = bool(np.all(dec.symbols == case.schedule.message_symbols))
    return text, ok, np.asarray(periods.periods, dtype=float)


# --------------------------------------------------------------------------- (a) hgchan


def run_hgchan_send(case: Case, cells: int = CELLS) -> Result:
    tx = send(MESSAGE, case.scene, case.protocol, decoder=DECODER, model="full", cells=cells,
              rtol=RTOL, atol=ATOL)
    st = tx.trace.stats
    kinds = tx.trace.events.kind
    periods = np.asarray(tx.window_periods.periods, dtype=float)
    return Result("hgchan RODAS4", t_reached=float(tx.trace.t[-1]), finished=True,
                  steps=st["steps"], rejected=st["rejected"], rhs=st["rhs_evals"],
                  jac=st["jac_evals"],
                  switches=int(np.isin(kinds, ("deswell", "reswell", "slide-out")).sum()),
                  slides=int((kinds == "slide-in").sum()), decoded=tx.decoded_text, ok=tx.ok,
                  periods=periods)


def run_hgchan_channel(scene: Scene, schedule: StrainSchedule, cells: int) -> Result:
    from hgchan.channel.full import FullChannel

    tr = FullChannel(scene, cells=cells, rtol=RTOL, atol=ATOL).transmit(schedule)
    st = tr.stats
    kinds = tr.events.kind
    return Result("hgchan RODAS4", t_reached=float(tr.t[-1]), finished=True,
                  steps=st["steps"], rejected=st["rejected"], rhs=st["rhs_evals"],
                  jac=st["jac_evals"],
                  switches=int(np.isin(kinds, ("deswell", "reswell", "slide-out")).sum()),
                  slides=int((kinds == "slide-in").sum()))


# --------------------------------------------------------------------------- (b) baseline


class CapReached(Exception):
    pass


def jac_sparsity(n: int) -> np.ndarray:
    """Sparsity of d(rate)/d(state) in py-pde's data layout (4, 3n) flattened row-major,
    restricted to its first 9n + 2 entries (MX, MY, U per cell, then aux cells a1, a2).

    Cells couple to their neighbours over all three fields (tridiagonal in cells); the
    interface positions a1, a2 (aux cells 0, 1) set every cell width: dense columns. The
    interface velocities enter every face flux and depend on U in the two cells next to
    each interface, on a1, a2 and (sliding gels) on Y at the interfaces: those 8 columns are
    dense too, and they are the only entries of the a1, a2 rows.
    """
    nc = 3 * n
    N = 3 * nc + 2
    S = np.zeros((N, N), dtype=np.int8)
    for fr in range(3):
        for fc in range(3):
            for k in range(nc):
                for kk in (k - 1, k, k + 1):
                    if 0 <= kk < nc:
                        S[fr * nc + k, fc * nc + kk] = 1
    a1, a2 = 3 * nc, 3 * nc + 1
    vel = [2 * nc + (n - 1), 2 * nc + (n - 2), 2 * nc + 2 * n, 2 * nc + 2 * n + 1,
           nc + (n - 1), nc + n, nc + (2 * n - 1), nc + 2 * n, a1, a2]
    for c in vel:
        S[:, c] = 1
    for r in (a1, a2):
        S[r, vel] = 1
    return S


@dataclass
class BaselineSetup:
    rhs: Any                 # py-pde's compiled rate (data, t) -> rate
    data: np.ndarray         # (4, 3n) buffer: aux row holds modes and parameters
    z0: np.ndarray           # initial ODE state: data.ravel()[:9n+2]
    n: int
    segments: list[tuple[float, float, float, float, float]]
    S: np.ndarray
    atol: np.ndarray
    solver_params: np.ndarray  # F_BAND .. F_NOISEDT: kept by the solver, not in the state


def baseline_setup(scene: Scene, schedule: StrainSchedule, cells: int) -> BaselineSetup:
    from hgchan.channel import _full_kernel as fk
    from hgchan.channel import _pde_model as pm
    from hgchan.channel.full import FullChannel

    ch = FullChannel(scene, cells=cells, rtol=RTOL, atol=ATOL)
    levels = np.asarray(schedule.levels, dtype=float)
    lo = np.array([compressed_polymer_fraction(float(e), 1.0, scene.m) for e in levels])
    hi = np.array([compressed_polymer_fraction(float(e), scene.Phi_inf, scene.m)
                   for e in levels])
    E0 = float(levels[0])
    p = ch.parameters(E0)
    grid = pm.make_grid(cells)
    state = pm.make_state(grid, ch.initial_state(E0), np.zeros(2), p)
    eq = pm.TwoGelPDE((np.asarray(schedule.switch_times, dtype=float), levels, lo, hi))
    rhs = eq.make_pde_rhs(state, backend="numba")
    n = cells
    nc = 3 * n
    data = np.array(state.data)
    z0 = data.ravel()[:3 * nc + 2].copy()
    a1, a2 = z0[3 * nc], z0[3 * nc + 1]
    dx = np.concatenate([np.full(n, a1 / n), np.full(n, (scene.ell - a1 - a2) / n),
                         np.full(n, a2 / n)])
    # hgchan's error scale: atol on concentrations, i.e. atol * dx on the cell amounts
    atol = np.concatenate([np.tile(ATOL * dx, 3), [ATOL, ATOL]])
    st = np.asarray(schedule.switch_times, dtype=float)
    segs = [(float(st[k]), float(st[k + 1]), float(levels[k]), float(lo[k]), float(hi[k]))
            for k in range(len(levels))]
    assert data[3, pm.AUX_PARAMS + fk.F_N] == n
    return BaselineSetup(rhs, data, z0, n, segs, jac_sparsity(n), atol,
                         p[fk.N_RATE_PARAMS:].copy())


def run_baseline(setup: BaselineSetup, *, slide: bool = True, cap: float = float("inf"),
                 record: bool = True) -> tuple[Result, np.ndarray, np.ndarray]:
    """solve_ivp BDF on py-pde's rate, restarted at every threshold switch and strain step.

    Returns the result and the gel-1 width record (t, a1) at the solver's steps.
    """
    from hgchan.channel import _full_kernel as fk
    from hgchan.channel import _pde_model as pm

    n = setup.n
    nc = 3 * n
    N = 3 * nc + 2
    data = setup.data.copy()
    aux = data[3]
    P = pm.AUX_PARAMS
    rhs = setup.rhs
    deadline = time.perf_counter() + cap
    counter = {"fev": 0}

    def fun(t: float, z: np.ndarray) -> np.ndarray:
        counter["fev"] += 1
        if counter["fev"] % 256 == 0 and time.perf_counter() > deadline:
            raise CapReached
        data[:3] = z[:3 * nc].reshape(3, nc)
        aux[0], aux[1] = z[3 * nc], z[3 * nc + 1]
        r = rhs(data, t)
        out = np.empty(N)
        out[:3 * nc] = r[:3].ravel()
        out[3 * nc] = r[3, 0]
        out[3 * nc + 1] = r[3, 1]
        return out

    y9 = np.empty(N)
    modes = np.zeros(2, dtype=np.int64)

    def packed(z: np.ndarray) -> np.ndarray:
        y9[0:3 * nc:3] = z[0:nc]
        y9[1:3 * nc:3] = z[nc:2 * nc]
        y9[2:3 * nc:3] = z[2 * nc:3 * nc]
        y9[3 * nc:] = z[3 * nc:]
        return y9

    def params() -> np.ndarray:
        return np.concatenate([aux[P:P + fk.N_RATE_PARAMS], setup.solver_params])

    def make_event(gel: int, which: int):
        def ev(t: float, z: np.ndarray) -> float:
            return fk.event_value(packed(z), p, modes, gel, which)
        ev.terminal = True
        ev.direction = 1.0
        ev.gel, ev.which = gel, which
        return ev

    z = setup.z0.copy()
    modes[:] = 0
    aux[pm.AUX_MODE1] = aux[pm.AUX_MODE2] = 0
    p = params()
    last_switch = [[-1e300], [-1e300]]
    res = Result("scipy BDF" + ("" if slide else " no-slide"), steps=0, rhs=0, jac=0, lu=0,
                 switches=0, slides=0, restarts=0)
    ts, ws = [0.0], [float(z[3 * nc])]
    t = 0.0
    E_prev = float(aux[P + fk.F_E])
    start = time.perf_counter()
    try:
        for ta, tb, E, lo, hi in setup.segments:
            t = ta
            if E != E_prev:
                # undrained strain step on gel 2 (as _full_kernel.begin_segment)
                scale = (1.0 - E_prev) / (1.0 - E)
                a1, a2_old = z[3 * nc], z[3 * nc + 1]
                a2_new = a2_old * scale
                dxw_old = (p[fk.F_ELL] - a1 - a2_old) / n
                dxw_new = (p[fk.F_ELL] - a1 - a2_new) / n
                for f_ in range(3):
                    z[f_ * nc + 2 * n:f_ * nc + 3 * n] *= scale
                for f_ in range(2):
                    z[f_ * nc + n:f_ * nc + 2 * n] *= dxw_new / dxw_old
                z[3 * nc + 1] = a2_new
            E_prev = E
            aux[P + fk.F_E], aux[P + fk.F_PHI2LO], aux[P + fk.F_PHI2HI] = E, lo, hi
            p = params()
            while t < tb:
                events = [make_event(g, w) for g in range(2)
                          for w in ((0, 1) if modes[g] == 2 else (0,))]
                sol = solve_ivp(fun, (t, tb), z, method="BDF", rtol=RTOL, atol=setup.atol,
                                jac_sparsity=setup.S, events=events)
                res.restarts += 1
                res.steps += sol.t.size - 1
                res.rhs += int(sol.nfev)
                res.jac += int(sol.njev)
                res.lu += int(sol.nlu)
                if sol.status < 0:
                    raise RuntimeError(f"BDF failed at tau = {sol.t[-1]:g}: {sol.message}")
                if record:
                    ts.extend(sol.t[1:].tolist())
                    ws.extend(sol.y[3 * nc, 1:].tolist())
                t = float(sol.t[-1])
                z = sol.y[:, -1].copy()
                if sol.status != 1:
                    t = tb
                    continue
                fired = [(float(te[0]), k) for k, te in enumerate(sol.t_events) if te.size]
                first = events[min(fired)[1]]
                gel, which = first.gel, first.which
                y = packed(z).copy()
                switch = [gel]
                other = 1 - gel
                if modes[other] != 2:
                    go = fk.event_value(y, p, modes, other, 0)
                    merge = go >= 0.0
                    if not merge:
                        f = np.empty(N)
                        fk.rate(y, p, modes, f)
                        rate = (fk.event_value(y + 1e-6 * f, p, modes, other, 0) - go) / 1e-6
                        merge = rate > 0.0 and -go <= rate * MERGE_TOL
                    if merge:
                        switch.append(other)
                for g in switch:
                    old = int(modes[g])
                    res.switches += 1
                    if old == 2:
                        modes[g] = 1 if (g == gel and which == 0) else 0
                    else:
                        new = 1 - old
                        if slide and t - last_switch[g][-1] < SLIDE_WINDOW:
                            new = 2
                            res.slides += 1
                        modes[g] = new
                    last_switch[g].append(t)
                aux[pm.AUX_MODE1], aux[pm.AUX_MODE2] = modes
        res.finished = True
    except CapReached:
        res.note = f"capped at {cap:g} s"
    res.t_reached = t
    res.wall = time.perf_counter() - start
    return res, np.array(ts), np.array(ws)


def check_sparsity(setup: BaselineSetup, states: list[tuple[np.ndarray, np.ndarray]]) -> float:
    """Largest |J_ij| outside the sparsity pattern, relative to max |J|, from dense
    forward differences of the rate at the given (state, modes)."""
    from hgchan.channel import _pde_model as pm

    n = setup.n
    nc = 3 * n
    N = 3 * nc + 2
    worst = 0.0
    for z, modes in states:
        data = setup.data.copy()
        data[3, pm.AUX_MODE1], data[3, pm.AUX_MODE2] = modes

        def f(zz: np.ndarray) -> np.ndarray:
            data[:3] = zz[:3 * nc].reshape(3, nc)
            data[3, 0], data[3, 1] = zz[3 * nc], zz[3 * nc + 1]
            r = setup.rhs(data, 0.0)
            return np.concatenate([r[:3].ravel(), r[3, :2]])

        f0 = f(z)
        J = np.zeros((N, N))
        for j in range(N):
            h = 1e-7 * max(abs(z[j]), 1e-6)
            zz = z.copy()
            zz[j] += h
            J[:, j] = (f(zz) - f0) / h
        off = np.abs(J[setup.S == 0]).max(initial=0.0)
        worst = max(worst, off / np.abs(J).max())
    return worst


# --------------------------------------------------------------------------- (4) noise


def noise_rows(quick: bool) -> list[tuple[str, int, float, float, float, float, float]]:
    """``(scene, cells, sigma, s/tau, steps/tau, ratio to deterministic s/tau, D/dx^2)``;
    sigma 0 is the deterministic baseline of the same scene and cells."""
    from hgchan.channel.full import FullChannel

    out = []
    names = ("short-gap-full",) if quick else ("short-gap-full", "paper-send-signal-full")
    for name in names:
        scene = load_scene(name)
        for cells in (NOISE_CELLS[:2] if quick else NOISE_CELLS):
            rate = (1.0 / scene.Da) * cells ** 2  # D/dx^2 with a0 = 1
            base = None
            for sigma in (0.0, *NOISE_SIGMAS):
                ch = FullChannel(scene.replace(chemical_noise=sigma, seed=1), cells=cells,
                                 rtol=RTOL, atol=ATOL)
                T = SCALING_T if sigma == 0 else NOISE_T
                ch.transmit(StrainSchedule.constant(SCALING_E, 0.2))  # warm-up
                t0 = time.perf_counter()
                tr = ch.transmit(StrainSchedule.constant(SCALING_E, T))
                per_tau = (time.perf_counter() - t0) / T
                base = per_tau if sigma == 0 else base
                out.append((name, cells, sigma, per_tau, tr.stats["steps"] / T,
                            per_tau / base, rate))
    return out


# --------------------------------------------------------------------------- timing


def timed(fn, repeat: int) -> tuple[float, list[float], Any]:
    out = None
    walls = []
    for _ in range(repeat):
        gc.collect()
        t0 = time.perf_counter()
        out = fn()
        walls.append(time.perf_counter() - t0)
    return statistics.median(walls), walls, out


def baseline_prr(case: Case, cells: int, slide: bool, cap: float) -> tuple[Result, Any]:
    setup = baseline_setup(case.scene, case.schedule, cells)
    res, t, w = run_baseline(setup, slide=slide, cap=cap)
    if res.finished:
        res.decoded, res.ok, res.periods = decode_record(case, t, w)
    return res, setup


# --------------------------------------------------------------------------- child runs


def _status_kib(key: str) -> float:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(key + ":"):
            return float(line.split()[1])
    return float("nan")


RESULT_FIELDS = ("solver", "wall", "t_reached", "finished", "note", "steps", "rejected", "rhs",
                 "jac", "lu", "switches", "slides", "restarts", "decoded", "ok")


def child_run(spec: dict[str, Any]) -> dict[str, Any]:
    """One timed PRR run in this fresh process: a short warm-up (numba cache load, py-pde
    rate, first allocations) on 50 tau at the first level, then the run; peak RSS of the
    run = VmHWM after resetting it through /proc/self/clear_refs."""
    case = {c.name: c for c in prr_cases()}[spec["case"]]
    cells = int(spec["cells"])
    warm = StrainSchedule.constant(float(case.schedule.levels[0]), 50.0)
    if spec["kind"] == "hgchan":
        run_hgchan_channel(case.scene, warm, cells)
        decode_record(case, np.linspace(0, 1, 10), np.ones(10))

        def go() -> Result:
            return run_hgchan_send(case, cells)
    else:
        slide = spec["kind"] == "baseline"
        run_baseline(baseline_setup(case.scene, warm, cells), slide=slide)
        decode_record(case, np.linspace(0, 1, 10), np.ones(10))

        def go() -> Result:
            return baseline_prr(case, cells, slide, float(spec["cap"]))[0]
    gc.collect()
    before = _status_kib("VmRSS")
    try:
        Path("/proc/self/clear_refs").write_text("5")
        reset = True
    except OSError:
        reset = False
    t0 = time.perf_counter()
    r = go()
    wall = time.perf_counter() - t0
    peak = _status_kib("VmHWM")
    out = {k: getattr(r, k) for k in RESULT_FIELDS}
    out["wall"] = wall
    out["periods"] = None if r.periods is None else [float(x) for x in r.periods]
    out["rss_peak"] = peak / 1024
    out["rss_delta"] = (peak - before) / 1024 if reset else float("nan")
    return out


def in_child(kind: str, case: str, cells: int, cap: float, timeout: float) -> Result:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(SRC)] + [p for p in
                                         env.get("PYTHONPATH", "").split(os.pathsep) if p])
    spec = json.dumps({"kind": kind, "case": case, "cells": cells, "cap": cap})
    solver = {"hgchan": "hgchan RODAS4", "baseline": "scipy BDF",
              "baseline-noslide": "scipy BDF no-slide"}[kind]
    try:
        proc = subprocess.run([sys.executable, str(Path(__file__).resolve()), "--child", spec],
                              env=env, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return Result(solver, note=f"child timed out after {timeout:.0f} s")
    if proc.returncode != 0:
        last = (proc.stderr.strip().splitlines() or ["?"])[-1][:80]
        return Result(solver, note=f"child failed: {last}")
    d = json.loads(proc.stdout.strip().splitlines()[-1])
    periods = d.pop("periods")
    r = Result(**{k: d[k] for k in RESULT_FIELDS})
    r.periods = None if periods is None else np.array(periods, dtype=float)
    r.rss_peak, r.rss_delta = d["rss_peak"], d["rss_delta"]
    return r


def median_of_children(kind: str, case: Case, cells: int, cap: float, repeat: int) -> Result:
    runs = [in_child(kind, case.name, cells, cap, timeout=(cap if np.isfinite(cap) else 900.0) + 300.0) for _ in range(repeat)]
    good = [r for r in runs if np.isfinite(r.wall)]
    if not good:
        return runs[0]
    walls = [r.wall for r in good]
    med = statistics.median(walls)
    r = min(good, key=lambda x: abs(x.wall - med))
    r.wall, r.walls = med, walls
    r.rss_peak = max(x.rss_peak for x in good)
    r.rss_delta = max(x.rss_delta for x in good)
    return r


# --------------------------------------------------------------------------- output






def secs(x: float) -> str:
    return "-" if not np.isfinite(x) else f"{x:.2f}" if x < 100 else f"{x:.0f}"


def mib(x: float) -> str:
    return "-" if not np.isfinite(x) else f"{x:.0f}" if x >= 10 else f"{x:.1f}"





def _pde_version() -> dict[str, str]:
    import pde

    return {"py-pde": pde.__version__}


def period_diff(a: np.ndarray | None, b: np.ndarray | None) -> str:
    if a is None or b is None:
        return "-"
    both = np.isfinite(a) & np.isfinite(b)
    if not both.any():
        return "no periods"
    d = float(np.max(np.abs(a[both] / b[both] - 1.0)))
    extra = "" if both.sum() == a.size else f" ({int(both.sum())}/{a.size} windows)"
    return f"{d:.1e}{extra}"


# --------------------------------------------------------------------------- main


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true",
                    help="smoke test: short-gap-full only, 1 run per solver, scaling 8/16/32, "
                         "no no-slide run")
    ap.add_argument("--repeat", type=int, default=None,
                    help="timed runs per solver and case (default 3; 1 with --quick)")
    ap.add_argument("--cap", type=float, default=300.0,
                    help="wall-time cap [s] of the no-slide baseline run (default 300)")
    ap.add_argument("--plain", action="store_true", help="plain text tables instead of rich")
    ap.add_argument("--child", default=None, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        print(json.dumps(child_run(json.loads(args.child))))
        return 0
    quick = args.quick
    repeat = args.repeat if args.repeat is not None else (1 if quick else 3)
    console = get_console(args.plain, width=200)
    wall0 = time.perf_counter()

    import pde  # noqa: F401  (import time excluded)
    from scipy.optimize._numdiff import group_columns

    cases = prr_cases()[:1] if quick else prr_cases()

    # cold first call: numba cache load (or compile) of the kernels
    cache = numba_cache_present("_rodas.advance_full_kernel-*.nbi")
    t0 = time.perf_counter()
    run_hgchan_channel(cases[0].scene, StrainSchedule.constant(0.0, 1.0), CELLS)
    cold = time.perf_counter() - t0

    # sparsity pattern: checked against a dense FD Jacobian on states of the PRR scene
    setup0 = baseline_setup(cases[0].scene, cases[0].schedule, CELLS)
    from hgchan.channel.full import FullChannel
    snap = FullChannel(cases[0].scene, cells=CELLS, snapshot_dt=200.0).transmit(
        StrainSchedule.constant(0.0, 600.0))
    nc = 3 * CELLS
    probe = []
    for k in (1, len(snap.extra["snapshot_t"]) - 1):
        y = snap.extra["snapshots"][k]
        z = np.concatenate([y[0:3 * nc:3], y[1:3 * nc:3], y[2:3 * nc:3], y[3 * nc:]])
        probe += [(z, np.array(m)) for m in ((0, 0), (1, 1), (2, 2))]
    spars = check_sparsity(setup0, probe)
    groups = int(group_columns(setup0.S).max()) + 1
    dense_rows = setup0.S.copy()
    dense_rows[-2:, :] = 1
    groups_dense = int(group_columns(dense_rows).max()) + 1

    # ---- 1. PRR runs: each timed run in a fresh child process (warm-up inside)
    prr_rows: list[tuple[Case, list[Result]]] = []
    for case in cases:
        rows = [median_of_children("hgchan", case, CELLS, args.cap, repeat),
                median_of_children("baseline", case, CELLS, float("inf"), repeat)]
        if not quick:
            rows.append(median_of_children("baseline-noslide", case, CELLS, args.cap, 1))
        prr_rows.append((case, rows))

    # ---- 2. grid scaling (in this process; warm-up at each size)
    sizes = SCALING_CELLS[:3] if quick else SCALING_CELLS
    sched_s = scaling_schedule()
    scale_rows = []
    for cells in sizes:
        run_hgchan_channel(cases[0].scene, sched_s, cells)
        med, walls, r = timed(lambda: run_hgchan_channel(cases[0].scene, sched_s, cells),
                              repeat)
        r.wall, r.walls = med, walls
        b = None
        if cells in sizes[:2]:
            setup = baseline_setup(cases[0].scene, sched_s, cells)
            run_baseline(baseline_setup(cases[0].scene, StrainSchedule.constant(
                SCALING_E, 20.0), cells), record=False)
            med, walls, out = timed(lambda: run_baseline(setup, record=False), 1)
            b = out[0]
            b.wall = med
        scale_rows.append((cells, r, b))

    # ---- 4. chemical noise against the deterministic run (in this process)
    noisy = noise_rows(quick)

    # ---- output
    say(console, f"hgchan benchmark: full channel (py-pde model), message {MESSAGE!r} "
                 f"(3 preamble + 9 message symbols), protocol {PROTOCOL}, decoder {DECODER}")
    for line in machine_lines(_pde_version()):
        say(console, line)
    say(console, f"settings  cells {CELLS}/subdomain (3 subdomains, {9 * CELLS + 2} unknowns), "
                 f"rtol {RTOL:g}, atol {ATOL:g}; PRR: median of {repeat} run(s), each in a "
                 f"fresh process after a 50-tau warm-up" + ("; QUICK MODE" if quick else ""))
    for case in cases:
        say(console, f"case      {case.name}: {case.note}")
    say(console, f"cold      first FullChannel.transmit in this process: {cold:.2f} s (numba "
                 f"cache {'present: load' if cache else 'absent: compile'}), excluded")
    say(console, f"sparsity  jac_sparsity {int(setup0.S.sum()):,} of {setup0.S.size:,} entries, "
                 f"{groups} FD column groups (dense a1/a2 rows would need {groups_dense}); "
                 f"dense FD Jacobian outside the pattern: max |J_ij|/max|J| = {spars:.1e} "
                 f"(6 states, modes 0/1/2)")
    say(console, "")

    t1 = Table("1. Full PRR run, cells 24/subdomain (wall: hgchan = link.send; baseline = "
               "integration + receiver + decoder)",
               ["case", "solver", "wall [s]", "runs [s]", "steps", "rhs evals", "jac evals",
                "LUs", "restarts", "switches (slides)", "decoded", "dT vs hgchan",
                "peak RSS [MiB]", "run +RSS [MiB]"],
               right={2, 4, 5, 6, 7, 8, 9, 12, 13})
    for case, rows in prr_rows:
        hg = rows[0]
        for r in rows:
            if r.finished:
                dec = f"{r.decoded!r} {'ok' if r.ok else 'fail'}"
            else:
                dec = f"{r.note or 'unfinished'}, tau {r.t_reached:.0f}/{case.schedule.duration:g}"
            t1.add(case.name if r is hg else "", r.solver, secs(r.wall),
                   "/".join(f"{x:.1f}" if x < 100 else f"{x:.0f}" for x in r.walls) or "-",
                   count(r.steps), count(r.rhs), count(r.jac),
                   count(r.lu), count(r.restarts), f"{count(r.switches)} ({count(r.slides)})",
                   dec, "ref" if r is hg else period_diff(r.periods, hg.periods),
                   mib(r.rss_peak), mib(r.rss_delta))
        t1.section()
    t1.print(console)

    t2 = Table(f"2. Grid scaling: {cases[0].name}, constant E = {SCALING_E:g}, "
               f"{SCALING_T:g} tau (hgchan median of {repeat}; baseline 1 run)",
               ["cells/subdomain", "unknowns", "solver", "wall [s]", "steps", "rejected",
                "rhs evals", "ms/step", "switches (slides)", "baseline/hgchan"],
               right={0, 1, 3, 4, 5, 6, 7, 9})
    for cells, r, b in scale_rows:
        t2.add(cells, 9 * cells + 2, r.solver, secs(r.wall), count(r.steps), count(r.rejected),
               count(r.rhs), f"{1e3 * r.wall / r.steps:.3f}",
               f"{count(r.switches)} ({count(r.slides)})", "")
        if b is not None:
            t2.add("", "", b.solver, secs(b.wall), count(b.steps), "n/a", count(b.rhs),
                   f"{1e3 * b.wall / max(b.steps, 1):.3f}",
                   f"{count(b.switches)} ({count(b.slides)})", f"{b.wall / r.wall:.1f}x")
        t2.section()
    t2.print(console)

    case, rows = prr_rows[0]
    hg, base = rows[0], rows[1]
    ratio = base.wall / hg.wall
    t3 = Table("3. Target (issue)", ["criterion", "value", "result"], right={1})
    t3.add(f"hgchan decodes PRR ({case.name}, dtau 500)", repr(hg.decoded),
           "PASS" if hg.ok else "FAIL")
    t3.add(f"hgchan wall <= {TARGET_WALL:g} s", f"{hg.wall:.2f} s",
           "PASS" if hg.ok and hg.wall <= TARGET_WALL else "FAIL")
    t3.add(f"scipy BDF / hgchan >= {TARGET_RATIO:g}x", f"{ratio:.1f}x",
           "PASS" if ratio >= TARGET_RATIO else "FAIL")
    t3.add("(baseline decodes PRR too)", repr(base.decoded), "yes" if base.ok else "no")
    t3.print(console)

    t4 = Table(f"4. Chemical noise: full model at E = {SCALING_E:g}, seed 1, rtol {RTOL:g} "
               f"(noisy runs {NOISE_T:g} tau, deterministic {SCALING_T:g} tau, same process)",
               ["scene", "cells/subdomain", "sigma", "wall per tau", "steps per tau",
                "noisy / deterministic", "D/dx^2 [1/tau]"], right={1, 2, 3, 4, 5, 6})
    prev = None
    for name, cells, sigma, per_tau, steps, ratio, rate in noisy:
        if prev is not None and (name, cells) != prev:
            t4.section()
        prev = (name, cells)
        t4.add(name, cells, f"{sigma:g}" if sigma else "0 (baseline)",
               f"{1e3 * per_tau:.3g} ms", f"{steps:,.0f}",
               "1" if sigma == 0 else f"{ratio:,.0f}x", f"{rate:,.0f}")
    t4.print(console)

    notes = [
        "notes:",
        "- baseline 'scipy BDF': solve_ivp(method='BDF', jac_sparsity=S) on py-pde's compiled "
        "rate eq.make_pde_rhs(state, backend='numba') (what pde.solvers.ScipySolver wraps; "
        "ScipySolver itself cannot stop at events, it passes t_eval=[t_end]). Terminal events "
        "on _full_kernel.event_value of the packed state, restart after switching the modes "
        "in the aux field with hgchan's rules (Schmitt band 1e-3, merge within 1e-9 tau, "
        "sliding mode 2 when a gel switches back within 0.05 tau); undrained strain steps at "
        "the slot boundaries as _full_kernel.begin_segment.",
        "- 'scipy BDF no-slide': the same without the sliding rule (band only), capped.",
        "- the ODE vector is the first 9n+2 entries of the (4, 3n) data flattened row-major "
        "(MX, MY, U, aux cells a1, a2); the rest of aux (modes, parameters) has zero rate and "
        "stays in the buffer, so finite differences never perturb a parameter and constants "
        "do not dilute the error norm. atol = 1e-8 x initial cell width on the amounts "
        "(hgchan: 1e-8 x current width).",
        "- steps: accepted steps; rhs evals: hgchan 3 per Jacobian (f(y0) and the two "
        "interface columns; the cell blocks and the velocity columns are in closed form) + 5 "
        "per attempted or event-location step (stage 1 reuses f(y0)) + 2 per located event "
        "(g's rates for the Hermite start), scipy nfev (event calls not counted); "
        "jac evals: hgchan one per step from a new state (kept across retries and event "
        "location), scipy njev (one rhs per column group each); LUs: scipy nlu. switches: "
        "deswell + reswell + slide-out of both gels; slides: entries into mode 2.",
        "- dT vs hgchan: max relative difference of the 12 window periods "
        "(measure_periods on a1).",
        "- memory: peak RSS = VmHWM of the timed run in its child process (reset through "
        "/proc/self/clear_refs after the warm-up; includes the interpreter, numba, py-pde, "
        "scipy); run +RSS = its rise over the RSS before the run (max over the runs).",
        "- noise: the Langevin increment after each accepted step kicks every cell "
        "independently (sigma/sqrt(cell volume)); the next steps resolve the decay of those "
        "kicks on the finest grid scale, so steps per tau follow D/dx^2, not noise_dt "
        "(0.01 tau, 100 steps per tau): the noisy full model is usable only on coarse grids "
        "or for short runs.",
        f"- total benchmark wall time {time.perf_counter() - wall0:.0f} s",
    ]
    for n in notes:
        say(console, n)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
