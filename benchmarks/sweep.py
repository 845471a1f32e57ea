#!/usr/bin/env python
"""Benchmark of sweeps: symbols per second per core, batch path against its baselines.

    python benchmarks/sweep.py [--quick] [--repeat N] [--ser-symbols N] [--full-symbols N]

Every figure is measured in the same run as its baselines, at scene ``paper-send-signal``,
protocol ``paper-ternary``, formula decoder, Q = 40, dtau = 250, messages of 50 symbols:

1. *margin tolerance*: :func:`hgchan.fastlink.batch.margin_tolerance` (the loosest rtol
   whose window periods stay within a tenth of the smallest period-to-boundary distance).
2. At that rtol and at rtol 1e-5, one cell (:func:`~hgchan.analysis.sweep.run_cell`):
   the *batch path* (``batched=True``: one compiled call per 5000 symbols), the
   *per-message path* (``batched=False``: :func:`hgchan.link.send_symbols` per message),
   and the *naive loop* (``scipy.integrate.solve_ivp`` LSODA per smooth piece, one
   message after another, channel only: no receiver or decoder, which favours it).
   The batch cell has 10^4 symbols, so that its fixed costs (the plan, and the first 100
   windows sent through the per-message path for the cell's eye sample) stay near 1 %.
   Medians of ``--repeat`` runs; ratios against the per-message path and the naive loop.
3. *Full model*: the per-message path (the batch path has the reduced model only) through
   ``short-gap-full`` at dtau = 500 with the calibrated decoder (the scene's own setting:
   PRR decodes there), messages of 12 symbols, at 8 cells per subdomain (enough by the
   accuracy ladder: window-period error 2.2e-5 against 32 cells, levels 11-16 % apart)
   and at the default 24; the baseline is the same cell on the scene's reduced
   counterpart (:func:`hgchan.effects.counterpart`), per-message path, in the same run.
4. *SER point*: one cell of ``--ser-symbols`` symbols at the margin rtol through
   :func:`~hgchan.analysis.sweep.run_sweep`, split into chunks of
   :attr:`~hgchan.analysis.sweep.SweepSettings.chunk_symbols` symbols; in a child process
   serially (at a tenth of the symbols too: the peak RSS must not grow with the symbols)
   and on a Dask ``LocalCluster`` of 2 worker processes (the same counts required). Wall
   time, peak RSS (``ru_maxrss``) of the main process and of every Dask worker, and the
   RSS after the warm-up (imports, numba cache) before the point starts.

Rates of rows 2 and 3 are channel symbols per CPU second of this process (= per core: the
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


def full_cell(symbols: int, cells: int | None, reduced: bool = False) -> float:
    """Symbols per CPU second of one ``short-gap-full`` cell (dtau 500, calibrated
    decoder, messages of 12 symbols), or of its reduced counterpart."""
    from hgchan.effects import counterpart

    scene, protocol = load_scene("short-gap-full"), load_protocol("paper-ternary")
    if reduced:
        scene, _ = counterpart(scene, "reduced")
    settings = SweepSettings(max_symbols=symbols, batch=12, decoder="calibrated",
                             cells=cells, target_errors=10**9)
    (task,) = cell_tasks(scene, protocol, parse_grid(["dtau=500"]), settings)
    t0 = time.process_time()
    rec = run_cell(task)
    return rec["symbols"] / (time.process_time() - t0)


SER_CHILD = """
import json, resource, sys, time
from hgchan.analysis.store import ResultStore
from hgchan.analysis.sweep import SweepSettings, cell_tasks, parse_grid, run_cell, run_sweep
from hgchan.protocols import load_protocol
from hgchan.scenes import load_scene
path, symbols, rtol, sched = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), sys.argv[4]
scene, protocol = load_scene("paper-send-signal"), load_protocol("paper-ternary")
settings = SweepSettings(max_symbols=symbols, batch=50, rtol=rtol, target_errors=10**9)
(warm,) = cell_tasks(scene, protocol, parse_grid(%r), SweepSettings(max_symbols=50, rtol=rtol))
run_cell(warm)  # imports and the numba cache, before the point
def peak():
    return __import__("resource").getrusage(__import__("resource").RUSAGE_SELF).ru_maxrss / 1024
base = peak()
client = cluster = None
if sched == "dask":
    from distributed import Client, LocalCluster
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                           dashboard_address=None)
    client = Client(cluster)
    client.run(run_cell, warm)
    workers_base = max(client.run(peak).values())
t0 = time.perf_counter()
with ResultStore(path) as store:
    s = run_sweep(store, scene, protocol, parse_grid(%r), settings, workers=1,
                  scheduler=client)
    (c,) = store.cells(s.run_key)
wall = time.perf_counter() - t0
out = {"wall": wall, "rss_mb": peak(), "warm_mb": base, "symbols": c["symbols"],
       "errors": c["errors"], "confusion": c["confusion"], "chunks": settings.chunks}
if client is not None:
    out.update(worker_rss_mb=max(client.run(peak).values()), worker_warm_mb=workers_base)
    client.close(); cluster.close()
print(json.dumps(out))
""" % (GRID, GRID)


def ser_point(symbols: int, rtol: float, folder: Path, how: str) -> dict:
    env = {**os.environ, "PYTHONPATH": str(SRC) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    out = subprocess.run([sys.executable, "-c", SER_CHILD,
                          str(folder / f"{how}-{symbols}.sqlite"), str(symbols), repr(rtol),
                          how], capture_output=True, text=True, env=env)
    if out.returncode:
        raise SystemExit(f"SER point ({how}, {symbols} symbols) failed:\n{out.stderr}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv: list[str] | None = None) -> int:
    from hgchan.fastlink.batch import margin_tolerance

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument("--quick", action="store_true",
                        help="fewer symbols (cells 200, naive 10, SER point 2000)")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--ser-symbols", type=int, default=None,
                        help="symbols of the SER point (default 10**6; --quick 2000)")
    parser.add_argument("--full-symbols", type=int, default=None,
                        help="symbols of the full-model cells (default 24; --quick 12)")
    args = parser.parse_args(argv)
    # the batch cell is long enough that the per-cell fixed costs (the plan, and the first
    # sample_windows = 100 windows sent through the per-message path for the cell's eye
    # sample) stay below ~2 % of it, as in an SER cell of 10^5 symbols and more
    n_cell, n_msg, n_naive = (200, 50, 10) if args.quick else (10000, 500, 20)
    n_ser = args.ser_symbols or (2000 if args.quick else 10**6)
    n_full = args.full_symbols or (12 if args.quick else 24)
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
        per_msg = median_rate(lambda: cell(n_msg, rtol, False), args.repeat)
        batch = median_rate(lambda: cell(n_cell, rtol, True), args.repeat)
        for name, n, rate in (("naive loop (solve_ivp LSODA, channel only)", n_naive, naive),
                              ("per-message path (send_symbols per message)", n_msg,
                               per_msg),
                              (f"batch path (target >= {target:g})", n_cell, batch)):
            print(f"{name:<44} {rtol:>7g} {n:>8} {rate:>11.1f} {rate / per_msg:>10.2f} "
                  f"{rate / naive:>8.1f}")
    print()
    full_cell(12, 8), full_cell(12, None, reduced=True)  # kernels compiled or loaded
    reduced_full = median_rate(lambda: full_cell(n_full, None, reduced=True), args.repeat)
    print(f"{'full model (short-gap-full, dtau 500, calibrated)':<52} {'symbols':>8} "
          f"{'sym/s/core':>11} {'x reduced':>10}")
    rows = [("reduced counterpart, per-message path (baseline)", reduced_full)]
    for cells in (8, 24):
        rows.append((f"full model, {cells} cells per subdomain",
                     median_rate(lambda: full_cell(n_full, cells), min(args.repeat, 2))))
    for name, rate in rows:
        print(f"{name:<52} {n_full:>8} {rate:>11.2f} {rate / reduced_full:>10.4f}")
    print()
    with tempfile.TemporaryDirectory() as tmp:
        small = ser_point(max(n_ser // 10, 1), margin, Path(tmp), "serial")
        serial = ser_point(n_ser, margin, Path(tmp), "serial")
        dask = ser_point(n_ser, margin, Path(tmp), "dask")
    same = (serial["symbols"], serial["errors"], serial["confusion"]) == (
        dask["symbols"], dask["errors"], dask["confusion"])
    print(f"SER point, {n_ser} symbols at rtol {margin:g} in {serial['chunks']} chunks "
          f"(Q = 40, dtau = 250, messages of 50 symbols):")
    for name, r in ((f"serial, {small['symbols']} symbols (a tenth)", small),
                    (f"serial, {serial['symbols']} symbols", serial),
                    (f"Dask LocalCluster(2 worker processes), {dask['symbols']} symbols",
                     dask)):
        workers = (f"; workers: peak {r['worker_rss_mb']:.0f} MB (after warm-up "
                   f"{r['worker_warm_mb']:.0f})" if "worker_rss_mb" in r else "")
        print(f"  {name}: {r['wall']:.1f} s wall ({r['symbols'] / r['wall']:.0f} sym/s), "
              f"{r['errors']} errors; main process peak RSS {r['rss_mb']:.0f} MB (after "
              f"warm-up {r['warm_mb']:.0f}){workers}")
    print(f"  counts serial vs Dask: {'identical' if same else 'DIFFERENT'}; targets: 10^6 "
          f"symbols <= 180 s on 2 cores, peak RSS <= 400 MB")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
