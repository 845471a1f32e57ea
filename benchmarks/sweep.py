#!/usr/bin/env python
"""Benchmark of sweeps: symbols simulated per second, and the time of a 13 x 4 sweep.

    python benchmarks/sweep.py [--quick] [--workers N]

Rows (scene ``paper-send-signal``, protocol ``paper-ternary``, formula decoder,
rtol = 1e-5, atol = 1e-8, messages of 50 symbols):

1. *naive loop*: ``scipy.integrate.solve_ivp(LSODA)`` on the same four ODEs in plain
   Python (the baseline of ``benchmarks/reduced_channel.py``: one ``solve_ivp`` call per
   smooth piece between threshold events, one message after another), channel only - no
   receiver or decoder, which favours the baseline. Kept small (one message of 20 symbols).
2. *hgchan serial*: :func:`hgchan.analysis.sweep.run_cell` in this process, one cell of
   200 symbols at Q = 40, dtau = 250: the whole pipeline (channel, receiver, decoder).
3. *hgchan all cores*: :func:`~hgchan.analysis.sweep.run_sweep` with a process pool of
   ``--workers`` (default: all cores) over 8 x workers such cells, results written to
   SQLite; with and without the pool's start-up (spawned workers import hgchan and load
   the numba cache; measured as a sweep of one-symbol cells).
4. *13 x 4 sweep*: Q = logspace(-3,3,13) x dtau = 25,50,100,250, 200 symbols per cell
   (target errors 100), on all cores, into a fresh results file: wall time.

All rates are in channel symbols per wall-clock second; simulated time per symbol is dtau.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"
if importlib.util.find_spec("hgchan") is None and SRC.is_dir():
    sys.path.insert(0, str(SRC))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import numpy as np  # noqa: E402

from hgchan.analysis.store import ResultStore  # noqa: E402
from hgchan.analysis.sweep import (SweepSettings, cell_tasks, parse_grid, run_cell,  # noqa: E402
                                   run_sweep)
from hgchan.protocols import load_protocol  # noqa: E402
from hgchan.scenes import load_scene  # noqa: E402
from hgchan.transmitter import transmit  # noqa: E402

RTOL = 1e-5


def naive_loop(symbols: int) -> tuple[float, float]:
    """(symbols per second, seconds) of the scipy LSODA baseline, channel only."""
    from reduced_channel import Case, scipy_runner

    scene = load_scene("paper-send-signal")
    protocol = load_protocol("paper-ternary")
    rng = np.random.default_rng(0)
    sched = transmit(rng.integers(0, 3, symbols), protocol.levels, protocol.dtau)
    run = scipy_runner(Case("naive", scene, sched), RTOL, RTOL * 1e-3)
    t0 = time.perf_counter()
    run()
    dt = time.perf_counter() - t0
    return symbols / dt, dt


def serial(symbols: int) -> tuple[float, float, dict[str, float]]:
    scene, protocol = load_scene("paper-send-signal"), load_protocol("paper-ternary")
    settings = SweepSettings(max_symbols=symbols, batch=50, rtol=RTOL)
    (task,) = cell_tasks(scene, protocol, parse_grid(["dtau=250"]), settings)
    run_cell(task)  # load the numba cache
    t0 = time.perf_counter()
    rec = run_cell(task)
    dt = time.perf_counter() - t0
    # where the time goes, from one message
    from hgchan.link import send_symbols

    tx = send_symbols(np.random.default_rng(0).integers(0, 3, 50), scene, protocol,
                      rtol=RTOL, atol=RTOL * 1e-3)
    share = {k: tx.timings[k] / tx.timings["total"] for k in ("channel", "receive", "decode")}
    return rec["symbols"] / dt, dt, share


def pool_startup(workers: int, folder: Path) -> float:
    """Wall time of a sweep of ``workers`` one-symbol cells: spawning the pool, imports and
    loading the numba cache in each worker."""
    scene, protocol = load_scene("paper-send-signal"), load_protocol("paper-ternary")
    settings = SweepSettings(max_symbols=1, batch=1, rtol=RTOL)
    q = ",".join(str(1.0 + k) for k in range(workers))
    with ResultStore(folder / "startup.sqlite") as store:
        t0 = time.perf_counter()
        run_sweep(store, scene, protocol, parse_grid([f"Q={q}", "dtau=25"]), settings,
                  workers=workers)
        return time.perf_counter() - t0


def pool(workers: int, symbols: int, folder: Path, n_cells: int) -> tuple[float, float]:
    scene, protocol = load_scene("paper-send-signal"), load_protocol("paper-ternary")
    settings = SweepSettings(max_symbols=symbols, batch=50, rtol=RTOL)
    q = ",".join(str(40.0 + k) for k in range(n_cells))
    with ResultStore(folder / "pool.sqlite") as store:
        t0 = time.perf_counter()
        s = run_sweep(store, scene, protocol, parse_grid([f"Q={q}", "dtau=250"]), settings,
                      workers=workers)
        dt = time.perf_counter() - t0
        total = sum(c["symbols"] for c in store.cells(s.run_key))
    return total / dt, dt


def big_sweep(workers: int, symbols: int, folder: Path) -> tuple[float, int, int]:
    scene, protocol = load_scene("paper-send-signal"), load_protocol("paper-ternary")
    settings = SweepSettings(max_symbols=symbols, batch=50, rtol=RTOL)
    axes = parse_grid(["Q=logspace(-3,3,13)", "dtau=25,50,100,250"])
    with ResultStore(folder / "big.sqlite") as store:
        t0 = time.perf_counter()
        s = run_sweep(store, scene, protocol, axes, settings, workers=workers)
        dt = time.perf_counter() - t0
        total = sum(c["symbols"] for c in store.cells(s.run_key))
    return dt, s.computed, total


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true",
                        help="fewer symbols (naive 10, serial 100, sweep 50 per cell)")
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    args = parser.parse_args(argv)
    n_naive, n_cell, n_sweep = (10, 100, 50) if args.quick else (20, 200, 200)

    print(f"# hgchan sweep benchmark: {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} cores, Python {platform.python_version()}, rtol {RTOL:g}")
    rows = []
    rate, dt = naive_loop(n_naive)
    rows.append(("naive loop (solve_ivp LSODA, channel only)", f"{n_naive}", rate, dt, 1))
    base = rate
    rate, dt, share = serial(n_cell)
    rows.append(("hgchan serial (run_cell, full pipeline)", f"{n_cell}", rate, dt, 1))
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        startup = pool_startup(args.workers, folder)
        n_cells = 8 * args.workers
        rate, dt = pool(args.workers, n_cell, folder, n_cells)
        rows.append((f"hgchan all cores (run_sweep, {args.workers} processes)",
                     f"{n_cells} x {n_cell}", rate, dt, args.workers))
        steady = n_cells * n_cell / max(dt - startup, 1e-9)
        sweep_dt, cells, total = big_sweep(args.workers, n_sweep, folder)

    print()
    print(f"{'case':<50} {'symbols':>10} {'sym/s':>9} {'x naive':>8} {'wall s':>8}")
    for name, n, rate, dt, _ in rows:
        print(f"{name:<50} {n:>10} {rate:>9.1f} {rate / base:>8.1f} {dt:>8.2f}")
    print(f"{'  same, pool start-up (' + format(startup, '.1f') + ' s) subtracted':<50} "
          f"{'':>10} {steady:>9.1f} {steady / base:>8.1f}")
    print()
    print(f"serial time shares of one 50-symbol message: "
          + ", ".join(f"{k} {100 * v:.0f} %" for k, v in share.items()))
    print(f"13 x 4 sweep (Q logspace(-3,3,13) x dtau 25,50,100,250, {n_sweep} symbols per "
          f"cell, {args.workers} workers): {cells} cells, {total} symbols in "
          f"{sweep_dt:.1f} s (target < 120 s on 2 cores)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
