#!/usr/bin/env python
"""Benchmark of the N-gel network model (docs/networks.md) against the two-gel channel and
scipy, every ratio measured in the same run.

    python benchmarks/network.py [--repeat N] [--quick]

Cases (protocol ``paper-ternary``, message "PRR" = 9 slots of 250 tau, Q = 40 per 25-a0
gap, rtol 1e-6, atol 1e-9):

1. two gels: the network path (``kernel="auto"``, which hands a two-gel link to the two-gel
   kernel) and the N-gel kernel forced (``kernel="network"``), against today's two-gel
   reduced channel; the largest relative difference of any window period;
2. rows of N = 3, 8, 32 gels: hgchan's N-gel kernel, its cost per step against N, and the
   ratio to the two-gel channel;
3. the same equations through ``scipy.integrate.solve_ivp`` (LSODA and Radau, numpy
   right-hand side, analytic dense Jacobian, one terminal event per gel, restarted at
   each switch), at the same tolerances, and how far their periods lie from hgchan's;
   their steps (accepted, summed over the restarts), right-hand sides, Jacobians and
   restarts.

Medians of ``--repeat`` runs (default 5) for hgchan, of ``--scipy-repeat`` (default
``min(3, repeat)``) for scipy, in CPU seconds of this process (``time.process_time``,
the garbage collector run before each timed call and paused during it, as ``timeit``
does; every case is single-threaded, so a second job on the machine slows the wall
clock but not this); the kernels are compiled before timing. The two-gel cases of 1 and the
baseline run alternated, round by round (``3 * repeat`` rounds of a few tens of ms each),
so that a change in the load between cases cannot show as a ratio: timed one case after
the other with wall-clock medians of 3, the forced N-gel kernel read 1.42 times the
baseline at load 2-4 (2026-12-24), alternated in CPU seconds 1.008. hgchan's "steps"
are its attempted steps (accepted and rejected) plus the exact steps of the event
location.
"""

from __future__ import annotations

import argparse
import gc
import importlib.util
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"
if importlib.util.find_spec("hgchan") is None and SRC.is_dir():
    sys.path.insert(0, str(SRC))

import numpy as np  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402

from _common import Table, get_console, machine_lines  # noqa: E402

from hgchan.channel import channel_for  # noqa: E402
from hgchan.channel.reduced import ReducedChannel  # noqa: E402
from hgchan.network import network_from_dict  # noqa: E402
from hgchan.protocols import load_protocol  # noqa: E402
from hgchan.scenes import load_scene  # noqa: E402
from hgchan.transmitter import transmit  # noqa: E402

RTOL, ATOL = 1e-6, 1e-9
BASE = {"A": 1.0, "B": 15.0, "Y_star": 5.0, "Phi_inf": 1.5, "ell": 25.0, "Q": 40.0}


def chain(n: int):
    roles = ["sender"] + ["passive"] * (n - 2) + ["receiver"]
    return network_from_dict({**BASE, "topology": "row", "gels": [
        {"name": f"g{i}", "role": r, "position": 26.0 * i} for i, r in enumerate(roles)]})


def _timed(fn) -> tuple[float, object]:
    """CPU seconds of one call, with the garbage collector run before and paused during
    it, as :mod:`timeit` does: a collection of the objects a scipy run left behind would
    otherwise land in whichever case runs next."""
    gc.collect()
    gc.disable()
    try:
        t = time.process_time()
        out = fn()
        return time.process_time() - t, out
    finally:
        gc.enable()


def median_time(fn, repeat: int) -> tuple[float, object]:
    times, out = [], None
    for _ in range(repeat):
        dt, out = _timed(fn)
        times.append(dt)
    return statistics.median(times), out


def alternated(fns: dict, rounds: int) -> dict:
    """``{name: (median CPU s, last result)}`` of the callables run in turn, round by
    round (module docstring)."""
    times: dict = {k: [] for k in fns}
    out: dict = {}
    for _ in range(rounds):
        for k, fn in fns.items():
            dt, out[k] = _timed(fn)
            times[k].append(dt)
    return {k: (statistics.median(v), out[k]) for k, v in times.items()}


def scipy_run(net, schedule, method: str, counts: dict | None = None):
    """The N-gel equations in numpy: (X_i, Y_i) per gel, Q_ij from the scene, the sender
    (gel 0) held at the slot's strain (stiff gel: Phi = (1+E)^3 in both modes). ``counts``
    gets the solver's accepted steps, rhs and Jacobian evaluations and restarts."""
    s = net.physics
    A, B, Ys, Pinf = s.A, s.B, s.Y_star, s.Phi_inf
    Q = net.coupling_matrix()
    n = net.n
    deg = Q.sum(axis=1)
    y = np.zeros(2 * n)
    modes = np.zeros(n, dtype=int)
    deswell = [[] for _ in range(n)]
    for k in range(schedule.n_slots):
        t0, t1 = schedule.switch_times[k], schedule.switch_times[k + 1]
        E = schedule.levels[k]
        while t0 < t1:
            phi = np.where(modes == 1, Pinf, 1.0)
            phi[0] = (1.0 + E) ** 3
            inv_a = phi.copy()
            inv_a[0] = (1.0 - E) * phi[0]
            r = phi

            def f(t, y):
                X, Y = y[0::2], y[1::2]
                x2y = X * X * Y
                out = np.empty_like(y)
                out[0::2] = r * (A + x2y - (1 + B) * X) + inv_a * (Q @ X - deg * X)
                out[1::2] = r * (B * X - x2y) + inv_a * (Q @ Y - deg * Y)
                return out

            def jac(t, y):
                X, Y = y[0::2], y[1::2]
                J = np.zeros((2 * n, 2 * n))
                C = inv_a[:, None] * (Q - np.diag(deg))
                J[0::2, 0::2] = C
                J[1::2, 1::2] = C
                i = np.arange(n)
                J[2 * i, 2 * i] += r * (2 * X * Y - (1 + B))
                J[2 * i, 2 * i + 1] += r * X * X
                J[2 * i + 1, 2 * i] += r * (B - 2 * X * Y)
                J[2 * i + 1, 2 * i + 1] += r * (-X * X)
                return J

            events = []
            for g in range(n):
                def ev(t, y, g=g):
                    return y[2 * g + 1] - Ys
                ev.terminal = True
                ev.direction = 1 if modes[g] == 0 else -1
                events.append(ev)
            sol = solve_ivp(f, (t0, t1), y, method=method, jac=jac, events=events,
                            rtol=RTOL, atol=ATOL)
            if counts is not None:
                for key, value in (("steps", sol.t.size - 1), ("nfev", sol.nfev),
                                   ("njev", sol.njev), ("restarts", 1)):
                    counts[key] = counts.get(key, 0) + int(value)
            y = sol.y[:, -1].copy()
            t0 = sol.t[-1]
            hit = [g for g in range(n) if sol.t_events[g].size]
            if sol.status == 1 and hit:
                for g in hit:
                    modes[g] = 1 - modes[g]
                    if modes[g] == 1:
                        deswell[g].append(t0)
                # step off the threshold (1e-9 tau along the old field) so that the
                # restarted events do not start on their root (brentq refuses that)
                dt = min(1e-9, t1 - t0)
                y = y + dt * f(t0, y)
                t0 += dt
            elif sol.status != 0:
                raise RuntimeError(sol.message)
    return deswell


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--scipy-repeat", type=int, default=None,
                    help="timed scipy runs per case (default min(3, repeat))")
    ap.add_argument("--quick", action="store_true", help="N = 3 and 8 only, 3 repeats")
    args = ap.parse_args()
    repeat = 3 if args.quick else args.repeat
    scipy_repeat = args.scipy_repeat or min(3, repeat)
    con = get_console()
    for line in machine_lines():
        con.print(line)
    pr = load_protocol("paper-ternary")
    sched = transmit(pr.encode("PRR"), pr.levels, pr.dtau)
    two = ReducedChannel(load_scene("paper-send-signal"), rtol=RTOL, atol=ATOL)
    net2 = chain(2)
    paths = {k: channel_for(net2, kernel=k, rtol=RTOL, atol=ATOL) for k in ("auto", "network")}
    fns = {"base": lambda: two.transmit(sched),
           **{k: (lambda ch=ch: ch.transmit({0: sched})) for k, ch in paths.items()}}
    for fn in fns.values():
        fn()  # compiled before timing
    timed = alternated(fns, 3 * repeat)
    base_t, base = timed["base"]
    base_steps = base.stats["steps"] + base.stats["rejected"]
    table = Table("PRR through networks (median CPU s; ratios against the two-gel "
                  "channel measured in this run)", ["case", "kernel", "median s", "ratio",
                                            "steps", "us/step", "us/step/gel",
                                            "max period diff"], right={2, 3, 4, 5, 6, 7})
    table.add("two-gel channel (baseline)", "two-gel", f"{base_t:.4f}", "1.00",
              str(base_steps), f"{1e6 * base_t / base_steps:.2f}",
              f"{0.5e6 * base_t / base_steps:.2f}", "-")
    ref_periods = np.diff(base.events.select("deswell", 0))
    for kernel in ("auto", "network"):
        t, tr = timed[kernel]
        steps = tr.stats["steps"] + tr.stats["rejected"]
        per = np.diff(tr.events.select("deswell", 1))
        diff = np.max(np.abs(per / ref_periods - 1)) if per.size == ref_periods.size else np.nan
        table.add(f"2 gels, network path ({kernel})", tr.stats["kernel"], f"{t:.4f}",
                  f"{t / base_t:.2f}", str(steps), f"{1e6 * t / steps:.2f}",
                  f"{0.5e6 * t / steps:.2f}", f"{diff:.1e}")
    table.section()
    sizes = (3, 8) if args.quick else (3, 8, 32)
    notes: list[str] = []
    for n in sizes:
        net = chain(n)
        ch = channel_for(net, rtol=RTOL, atol=ATOL)
        ch.transmit({0: sched})
        t, tr = median_time(lambda: ch.transmit({0: sched}), repeat)
        steps = tr.stats["steps"] + tr.stats["rejected"] + tr.stats["root_steps"]
        mine = [tr.events.select("deswell", g) for g in range(n)]
        table.add(f"row of {n} gels", "network", f"{t:.4f}", f"{t / base_t:.2f}",
                  str(steps), f"{1e6 * t / steps:.2f}", f"{1e6 * t / steps / n:.2f}", "-")
        for method in ("LSODA", "Radau"):
            counts: dict = {}
            ts, des = median_time(lambda: scipy_run(net, sched, method, counts), scipy_repeat)
            counts = {key: value // scipy_repeat for key, value in counts.items()}
            diffs = [np.max(np.abs(np.diff(d) / np.diff(m) - 1))
                     for d, m in zip(des, mine) if len(d) == len(m) and len(d) > 1]
            table.add(f"row of {n} gels", f"scipy {method}", f"{ts:.3f}",
                      f"{ts / base_t:.1f} ({ts / t:.1f}x hgchan)", str(counts["steps"]),
                      f"{1e6 * ts / counts['steps']:.1f}", "-",
                      f"{max(diffs):.1e}" if diffs else "counts differ")
            notes.append(f"row of {n}, {method}: {counts['steps']} steps, {counts['nfev']} "
                         f"rhs, {counts['njev']} Jacobians, {counts['restarts']} restarts")
        table.section()
    table.print(con)
    for line in notes:
        con.print(line)


if __name__ == "__main__":
    main()
