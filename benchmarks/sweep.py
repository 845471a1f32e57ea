#!/usr/bin/env python
"""Benchmark of sweeps: symbols per second per core, batch path against its baselines.

    python benchmarks/sweep.py [--quick] [--repeat N] [--ser-symbols N] [--workers N]

Every figure is measured in the same run as its baselines, at scene ``paper-send-signal``,
protocol ``paper-ternary``, formula decoder, Q = 40, dtau = 250, messages of 50 symbols:

1. *margin tolerance*: :func:`hgchan.channel.batch.margin_tolerance` (the loosest rtol
   whose window periods stay within a tenth of the smallest period-to-boundary distance).
2. At that rtol and at rtol 1e-5, one cell (:func:`~hgchan.analysis.sweep.run_cell`):
   the *batch path* (``batched=True``: one compiled call per 5000 symbols), the
   *per-message path* (``batched=False``: :func:`hgchan.link.send_symbols` per message),
   and the *naive loop* (``scipy.integrate.solve_ivp`` LSODA per smooth piece, one
   message after another, channel only: no receiver or decoder, which favours it).
   Medians of ``--repeat`` runs; ratios against the per-message path and the naive loop.
3. *SER point*: one cell of ``--ser-symbols`` symbols at the margin rtol through
   :func:`~hgchan.analysis.sweep.run_sweep`, serially in a child process (wall time, peak
   RSS) and on a Dask ``LocalCluster`` of 2 workers (same counts required).

Rates of rows 2 are channel symbols per CPU second of this process (= per core: the
machine may be shared); the naive loop and the SER point are timed by the wall clock.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import platform
import statistics
import subprocess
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

from hgchan.analysis.sweep import SweepSettings, cell_tasks, parse_grid, run_cell  # noqa: E402
from hgchan.protocols import load_protocol  # noqa: E402
from hgchan.scenes import load_scene  # noqa: E402
from hgchan.transmitter import transmit  # noqa: E402

RTOL = 1e-5


def naive_loop(symbols: int, rtol: float = RTOL) -> tuple[float, float]:
    """(symbols per second, seconds) of the scipy LSODA baseline, channel only."""
    from reduced_channel import Case, scipy_runner

    scene = load_scene("paper-send-signal")
    protocol = load_protocol("paper-ternary")
    rng = np.random.default_rng(0)
    sched = transmit(rng.integers(0, 3, symbols), protocol.levels, protocol.dtau)
    run = scipy_runner(Case("naive", scene, sched), rtol, rtol * 1e-3)
    t0 = time.perf_counter()
    run()
    dt = time.perf_counter() - t0
    return symbols / dt, dt


GRID = ["Q=40", "dtau=250"]


def cell(symbols: int, rtol: float, batched: bool) -> float:
    """Symbols per CPU second of one cell (the numba cache loaded beforehand): per core,
    whatever else the machine runs."""
    scene, protocol = load_scene("paper-send-signal"), load_protocol("paper-ternary")
    settings = SweepSettings(max_symbols=symbols, batch=50, rtol=rtol, batched=batched)
    (task,) = cell_tasks(scene, protocol, parse_grid(GRID), settings)
    t0 = time.process_time()
    rec = run_cell(task)
    return rec["symbols"] / (time.process_time() - t0)


def median_rate(fn, repeat: int) -> float:
    return statistics.median(fn() for _ in range(repeat))


SER_CHILD = """
import json, resource, sys, time
from hgchan.analysis.store import ResultStore
from hgchan.analysis.sweep import SweepSettings, parse_grid, run_sweep
from hgchan.protocols import load_protocol
from hgchan.scenes import load_scene
path, symbols, rtol, sched = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), sys.argv[4]
scene, protocol = load_scene("paper-send-signal"), load_protocol("paper-ternary")
settings = SweepSettings(max_symbols=symbols, batch=50, rtol=rtol, target_errors=10**9)
client = cluster = None
if sched == "dask":
    from distributed import Client, LocalCluster
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True)
    client = Client(cluster)
t0 = time.perf_counter()
with ResultStore(path) as store:
    s = run_sweep(store, scene, protocol, parse_grid(%r), settings, workers=1,
                  scheduler=client)
    (c,) = store.cells(s.run_key)
wall = time.perf_counter() - t0
rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
if client is not None:
    rss = max([rss] + list(client.run(lambda: __import__("resource").getrusage(
        __import__("resource").RUSAGE_SELF).ru_maxrss / 1024).values()))
    client.close(); cluster.close()
print(json.dumps({"wall": wall, "rss_mb": rss, "symbols": c["symbols"],
                  "errors": c["errors"], "confusion": c["confusion"]}))
""" % GRID


def ser_point(symbols: int, rtol: float, folder: Path, how: str) -> dict:
    env = {**os.environ, "PYTHONPATH": str(SRC) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    out = subprocess.run([sys.executable, "-c", SER_CHILD, str(folder / f"{how}.sqlite"),
                          str(symbols), repr(rtol), how], capture_output=True, text=True,
                         env=env, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv: list[str] | None = None) -> int:
    from hgchan.channel.batch import margin_tolerance

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument("--quick", action="store_true",
                        help="fewer symbols (cells 200, naive 10, SER point 2000)")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--ser-symbols", type=int, default=None,
                        help="symbols of the SER point (default 10**6; --quick 2000)")
    args = parser.parse_args(argv)
    n_cell, n_naive = (200, 10) if args.quick else (2000, 20)
    n_ser = args.ser_symbols or (2000 if args.quick else 10**6)
    print(f"# hgchan sweep benchmark: {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} cores, load {os.getloadavg()[0]:.1f}, Python "
          f"{platform.python_version()}")
    scene, protocol = load_scene("paper-send-signal"), load_protocol("paper-ternary")
    m = margin_tolerance(scene.replace(Q=40.0), protocol)
    margin = m.rtol if not isinstance(m, str) else RTOL
    print(m if isinstance(m, str) else m.text())
    cell(50, margin, True), cell(50, RTOL, True), cell(50, RTOL, False)  # numba caches
    print()
    print(f"{'case':<44} {'rtol':>7} {'symbols':>8} {'sym/s/core':>11} {'x per-msg':>10} "
          f"{'x naive':>8}")
    for rtol, target in ((margin, 1e4), (RTOL, 1500)):
        naive = median_rate(lambda: naive_loop(n_naive, rtol)[0], min(args.repeat, 2))
        per_msg = median_rate(lambda: cell(n_cell // 4, rtol, False), args.repeat)
        batch = median_rate(lambda: cell(n_cell, rtol, True), args.repeat)
        for name, n, rate in (("naive loop (solve_ivp LSODA, channel only)", n_naive, naive),
                              ("per-message path (send_symbols per message)", n_cell // 4,
                               per_msg),
                              (f"batch path (target >= {target:g})", n_cell, batch)):
            print(f"{name:<44} {rtol:>7g} {n:>8} {rate:>11.1f} {rate / per_msg:>10.2f} "
                  f"{rate / naive:>8.1f}")
    print()
    with tempfile.TemporaryDirectory() as tmp:
        serial = ser_point(n_ser, margin, Path(tmp), "serial")
        dask = ser_point(n_ser, margin, Path(tmp), "dask")
    same = (serial["symbols"], serial["errors"], serial["confusion"]) == (
        dask["symbols"], dask["errors"], dask["confusion"])
    print(f"SER point, {n_ser} symbols at rtol {margin:g}: serial {serial['wall']:.1f} s "
          f"({serial['symbols'] / serial['wall']:.0f} sym/s), peak RSS "
          f"{serial['rss_mb']:.0f} MB; Dask LocalCluster(2 workers) {dask['wall']:.1f} s, "
          f"peak RSS {dask['rss_mb']:.0f} MB (any process); counts "
          f"{'identical' if same else 'DIFFERENT'} ({serial['errors']} errors); targets: "
          f"10^6 symbols <= 180 s on 2 cores, RSS <= 400 MB")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
