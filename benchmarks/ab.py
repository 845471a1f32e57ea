#!/usr/bin/env python
"""A/B: "nothing slower" — the same timings of two source trees, run alternately.

    python benchmarks/ab.py OLD NEW [--rounds 7] [--cases send,batch,per-message,sweep-cli]

OLD and NEW are checkouts of hgchan (``/work/main``, a worktree, ...). Every timed run is
a fresh process with ``PYTHONPATH=<tree>/src``, so each tree runs its own code, with its
own numba cache (next to its sources, as an installed tree has it). Before the first round
each case runs once per tree untimed (the cache loaded or compiled). Then, round by round,
every case runs once for each tree, the order of the two trees swapped every round, so a
change of machine load hits both about equally. The table gives the median of each and
``new / old`` (above 1: NEW is slower), and the spread (min-max) of each.

Cases (the process or the child code is the same for both trees; only ``src`` differs):

- ``send``: warm ``python -m hgchan send PRR`` as a whole process (wall seconds; CPU
  seconds in a second row), as a user runs it;
- ``batch``: one sweep cell through the batch path (the compiled link,
  :mod:`hgchan.fastlink`) at paper-send-signal / paper-ternary, Q = 40, dtau = 250,
  rtol 1e-5, ``--batch-symbols`` symbols, no window sample: CPU seconds per 1000 symbols
  of :func:`~hgchan.analysis.sweep.run_cell` in a child that first ran a warm-up cell;
- ``per-message``: the same cell through :func:`hgchan.link.send_symbols` per message
  (``batched=False``), ``--message-symbols`` symbols;
- ``sweep-cli``: ``python -m hgchan sweep`` over 2 cells of 1000 symbols (a fresh
  results file each run) as a whole process (wall seconds);
- ``sweep-quick``: ``benchmarks/sweep.py --quick`` of each tree as a whole process (wall
  seconds; about 40 s a run, so not in the default set).

The machine may be shared: the header and the footer print the load average.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Callable

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import cpu_model  # noqa: E402

CELL = """
import json, sys, time
from hgchan.analysis.sweep import SweepSettings, cell_tasks, parse_grid, run_cell
from hgchan.protocols import load_protocol
from hgchan.scenes import load_scene
symbols, batched = int(sys.argv[1]), sys.argv[2] == "1"
scene, protocol = load_scene("paper-send-signal"), load_protocol("paper-ternary")
def task(n):
    settings = SweepSettings(max_symbols=n, batch=50, rtol=1e-5, batched=batched,
                             sample_windows=0, target_errors=10**9)
    (t,) = cell_tasks(scene, protocol, parse_grid(["Q=40", "dtau=250"]), settings)
    return t
run_cell(task(50))  # imports, the numba cache
t = task(symbols)
t0 = time.process_time()
rec = run_cell(t)
print(json.dumps({"cpu": time.process_time() - t0, "symbols": rec["symbols"]}))
"""

#: the default cases
DEFAULT = ("send", "batch", "per-message", "sweep-cli")
ALL = (*DEFAULT, "sweep-quick")


def env_for(tree: Path) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "NUMBA_CACHE_DIR")}
    env["PYTHONPATH"] = str(tree / "src")
    env.setdefault("NO_COLOR", "1")
    return env


def timed(args: list[str], tree: Path, cwd: Path) -> tuple[float, float, str]:
    """Wall seconds, CPU seconds (user + system, the process and its children) and stdout
    of one process of ``tree``; an error if it fails."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, *args], env=env_for(tree), cwd=cwd,
                         capture_output=True, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if out.returncode != 0:
        raise SystemExit(f"{tree}: {' '.join(args)} exited {out.returncode}:\n{out.stderr}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, out.stdout


def cases(opts: argparse.Namespace, work: Path) -> dict[str, Callable[[Path], dict[str, float]]]:
    """Case name -> a run of one tree, giving its figures (row name -> seconds)."""
    runs = iter(range(10**9))

    def send(tree: Path) -> dict[str, float]:
        wall, cpu, _ = timed(["-m", "hgchan", "send", "PRR"], tree, work)
        return {"send PRR, wall s": wall, "send PRR, CPU s": cpu}

    def cell(symbols: int, batched: bool, label: str) -> Callable[[Path], dict[str, float]]:
        def run(tree: Path) -> dict[str, float]:
            _, _, out = timed(["-c", CELL, str(symbols), "1" if batched else "0"], tree, work)
            rec = json.loads(out.strip().splitlines()[-1])
            return {label: 1000 * rec["cpu"] / rec["symbols"]}
        return run

    def sweep_cli(tree: Path) -> dict[str, float]:
        db = work / f"ab-{next(runs)}.sqlite"
        wall, _, _ = timed(["-m", "hgchan", "sweep", "--grid", "Q=10,40", "--grid",
                            "dtau=250", "-n", "1000", "--batch", "50", "-j", "1",
                            "--results", str(db)], tree, work)
        db.unlink(missing_ok=True)
        return {"hgchan sweep, 2 cells x 1000 symbols, wall s": wall}

    def sweep_quick(tree: Path) -> dict[str, float]:
        wall, _, _ = timed([str(tree / "benchmarks" / "sweep.py"), "--quick"], tree, work)
        return {"benchmarks/sweep.py --quick, wall s": wall}

    return {"send": send,
            "batch": cell(opts.batch_symbols, True,
                          f"batch cell, {opts.batch_symbols} symbols, CPU s / 1000 sym"),
            "per-message": cell(opts.message_symbols, False,
                                f"per-message cell, {opts.message_symbols} symbols, "
                                "CPU s / 1000 sym"),
            "sweep-cli": sweep_cli, "sweep-quick": sweep_quick}


def revision(tree: Path) -> str:
    out = subprocess.run(["git", "-C", str(tree), "log", "-1", "--format=%h %s"],
                         capture_output=True, text=True)
    line = out.stdout.strip() or "not a git checkout"
    dirty = subprocess.run(["git", "-C", str(tree), "status", "--porcelain", "--", "src"],
                           capture_output=True, text=True).stdout.strip()
    return (line[:70] + (" (+ uncommitted changes in src)" if dirty else ""))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument("old", type=Path, help="the reference tree")
    parser.add_argument("new", type=Path, help="the tree under test")
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--cases", default=",".join(DEFAULT),
                        help=f"comma list of {', '.join(ALL)} (default: {', '.join(DEFAULT)})")
    parser.add_argument("--batch-symbols", type=int, default=5000)
    parser.add_argument("--message-symbols", type=int, default=200)
    opts = parser.parse_args(argv)
    trees = {"old": opts.old.resolve(), "new": opts.new.resolve()}
    for name, tree in trees.items():
        if not (tree / "src" / "hgchan" / "__init__.py").is_file():
            parser.error(f"{name} tree {tree} has no src/hgchan")
    wanted = [c.strip() for c in opts.cases.split(",") if c.strip()]
    unknown = sorted(set(wanted) - set(ALL))
    if unknown:
        parser.error(f"unknown cases {unknown}; known: {', '.join(ALL)}")
    print(f"# A/B {datetime.datetime.now():%Y-%m-%d %H:%M}, {cpu_model()}, "
          f"{os.cpu_count()} cores, load {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    for name, tree in trees.items():
        print(f"# {name}: {tree} ({revision(tree)})")
    with tempfile.TemporaryDirectory(prefix="hgchan-ab-") as tmp:
        work = Path(tmp)
        table = cases(opts, work)
        for case in wanted:  # warm-up: caches loaded or compiled, untimed
            for tree in trees.values():
                table[case](tree)
        figures: dict[str, dict[str, list[float]]] = {}
        for r in range(opts.rounds):
            order = ("old", "new") if r % 2 == 0 else ("new", "old")
            for case in wanted:
                for name in order:
                    for row, value in table[case](trees[name]).items():
                        figures.setdefault(row, {"old": [], "new": []})[name].append(value)
            print(f"# round {r + 1}/{opts.rounds} done, load {os.getloadavg()[0]:.2f}",
                  file=sys.stderr)
    width = max(len(row) for row in figures)
    print(f"\n{'':<{width}}  {'old':>9}  {'new':>9}  {'new/old':>7}  {'old min-max':>15}  "
          f"{'new min-max':>15}")
    worst = 0.0
    for row, by in figures.items():
        old, new = statistics.median(by["old"]), statistics.median(by["new"])
        worst = max(worst, new / old)
        spread = {k: f"{min(v):.3f}-{max(v):.3f}" for k, v in by.items()}
        print(f"{row:<{width}}  {old:>9.3f}  {new:>9.3f}  {new / old:>7.3f}  "
              f"{spread['old']:>15}  {spread['new']:>15}")
    print(f"\nmedians of {opts.rounds} alternated rounds; worst new/old {worst:.3f}; load at "
          f"the end {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
