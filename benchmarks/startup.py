"""Start-up cost of ``hgchan send PRR``: cold compile, warm whole process, and its split.

Run: ``python benchmarks/startup.py [--repeat 7] [--skip-full] [--skip-network]
[--cold-repeat 3]``.

1. **Cold**: the first ``hgchan send PRR`` with an empty ``NUMBA_CACHE_DIR`` (numba compiles
   the reduced kernel), then the first full-model send (``short-gap-full``, Δτ = 500,
   calibrated decoder) with only the reduced kernel cached. Each is one whole process; the
   compile time is that process minus a warm run of the same command. Targets: ≤ 10 s each.
   The "compiling ... (first run only)" status line must appear exactly once. A first run
   starts a helper process that compiles part of the kernel on a second core
   (``hgchan/channel/_ahead.py``): each start is measured once as a user gets it and once
   with the helper off (``HGCHAN_COMPILE_AHEAD=0``). The CPU time includes the helper's.
   Then the first network sends, ``network send PRR --scene chain-3`` (the N-gel reduced
   kernel) and ``--scene chain-3-full`` (the full row kernel), each in a copy of a cache
   that holds the two-gel reduced kernel only (what a user has after the quick start),
   ``--cold-repeat`` times with the helper and as many without (medians); target ≤ 10 s
   each (issue 19).
2. **Warm**: ``hgchan send PRR`` as a whole process (median of ``--repeat``), against the
   baseline measured in the same run: ``python -c "import numpy, scipy, numba, pydantic,
   typer, rich"``. Target ≤ 1.0 s.
3. **Split** of a warm run, in one process: imports, numba cache load (first transmission
   minus a second identical one), channel, receiver + decoder.

The machine is shared: medians, and ratios to the baseline of the same run.
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import Table, get_console, machine_lines, say  # noqa: E402

SEND = ["-m", "hgchan", "send", "PRR"]
FULL = ["-m", "hgchan", "send", "PRR", "--scene", "short-gap-full", "--set", "dtau=500",
        "--decoder", "calibrated"]
BASELINE = ["-c", "import numpy, scipy, numba, pydantic, typer, rich"]

SPLIT = r"""
import time, json
t0 = time.perf_counter()
from hgchan.link import send
from hgchan.protocols import load_protocol
from hgchan.scenes import load_scene
import hgchan.channel.reduced, hgchan.channel._reduced_kernel
t1 = time.perf_counter()
scene, proto = load_scene(), load_protocol("paper-ternary")
first = send("PRR", scene, proto)
t2 = time.perf_counter()
second = send("PRR", scene, proto)
t3 = time.perf_counter()
tm = second.timings
print(json.dumps({"imports": t1 - t0, "first send": t2 - t1, "second send": t3 - t2,
                  "channel": tm["channel"], "receive+decode": tm["receive"] + tm["decode"],
                  "encode": tm["encode"]}))
"""


def run(args: list[str], env: dict[str, str]) -> tuple[float, subprocess.CompletedProcess]:
    """Wall time and result of one process."""
    wall, _, out = run_cpu(args, env)
    return wall, out


def run_cpu(args: list[str], env: dict[str, str]) -> tuple[float, float, Any]:
    """Wall time, CPU time (user + system) and result of one process. On a shared machine
    the CPU time is the figure to compare with the target: the wall time includes waiting
    for a core."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, *args], env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, out


def network_rows(reduced_only: str, spare: str, repeat: int, console: Any) -> list[tuple]:
    """Rows of table 1 for the first network sends (module docstring): each cold run in
    its own copy of ``reduced_only``, with the compile-ahead helper and without; the
    medians of ``repeat``, the warm run the median of 3 in the last cache filled."""
    rows = []
    for scene in ("chain-3", "chain-3-full"):
        args = ["-m", "hgchan", "network", "send", "PRR", "--scene", scene]
        for label, ahead in (("", "1"), (", compile-ahead helper off", "0")):
            colds, n_lines = [], []
            for k in range(repeat):
                cache = os.path.join(spare, f"{scene}-{ahead}-{k}")
                shutil.copytree(reduced_only, cache)
                env = {**os.environ, "NUMBA_CACHE_DIR": cache, "HGCHAN_COMPILE_AHEAD": ahead}
                wall, cpu, out = run_cpu(args, env)
                if out.returncode != 0:
                    say(console, f"{scene} exit {out.returncode}: {out.stderr.strip()[-300:]}")
                colds.append((wall, cpu))
                n_lines.append(sum("compiling" in x for x in out.stderr.splitlines()))
            warm = [run_cpu(args, env) for _ in range(3)]
            rows.append((f"first network send PRR --scene {scene} (two-gel reduced cached)"
                         f"{label}, median of {repeat}",
                         statistics.median(c[0] for c in colds),
                         statistics.median(c[1] for c in colds),
                         statistics.median(r[0] for r in warm),
                         statistics.median(r[1] for r in warm),
                         "/".join(map(str, n_lines))))
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--skip-full", action="store_true", help="no cold full-model run")
    ap.add_argument("--skip-network", action="store_true", help="no cold network runs")
    ap.add_argument("--cold-repeat", type=int, default=3,
                    help="cold runs of each network start (medians)")
    ap.add_argument("--plain", action="store_true")
    a = ap.parse_args()
    console = get_console(a.plain)
    for line in machine_lines():
        say(console, line)

    with tempfile.TemporaryDirectory(prefix="hgchan-numba-") as cache, \
            tempfile.TemporaryDirectory(prefix="hgchan-numba-") as spare:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        cold, cold_cpu, out = run_cpu(SEND, env)
        if out.returncode != 0:
            raise SystemExit(f"cold send failed: {out.stderr.strip()}")
        lines = [x for x in out.stderr.splitlines() if "compiling" in x]
        reduced_only = os.path.join(spare, "reduced-only")  # the quick start's cache
        shutil.copytree(cache, reduced_only)
        # the same with the compile-ahead helper off (its own empty cache)
        env_off = {**os.environ, "NUMBA_CACHE_DIR": os.path.join(spare, "off"),
                   "HGCHAN_COMPILE_AHEAD": "0"}
        cold0, cold0_cpu, out0 = run_cpu(SEND, env_off)
        lines0 = [x for x in out0.stderr.splitlines() if "compiling" in x]
        warm_runs = [run_cpu(SEND, env) for _ in range(3)]
        w_wall = statistics.median(r[0] for r in warm_runs)
        w_cpu = statistics.median(r[1] for r in warm_runs)
        rows = [("hgchan send PRR, empty cache", cold, cold_cpu, w_wall, w_cpu, len(lines)),
                ("hgchan send PRR, empty cache, compile-ahead helper off", cold0, cold0_cpu,
                 w_wall, w_cpu, len(lines0))]
        if not a.skip_full:
            # the same start twice: the reduced kernel cached, the full one not; once as a
            # user runs it (a helper process compiles part of the kernel on the second
            # core: channel/_ahead.py), once with the helper off
            alone = os.path.join(spare, "cache")
            shutil.copytree(cache, alone)
            env0 = {**env, "NUMBA_CACHE_DIR": alone, "HGCHAN_COMPILE_AHEAD": "0"}
            colds = []
            for label, e in (("", env), (", compile-ahead helper off", env0)):
                cold_f, cold_f_cpu, out_f = run_cpu(FULL, e)
                if out_f.returncode != 0:
                    say(console, f"full send exit {out_f.returncode}: "
                                 f"{out_f.stderr.strip()[-300:]}")
                lines_f = [x for x in out_f.stderr.splitlines() if "compiling" in x]
                colds.append((label, cold_f, cold_f_cpu, len(lines_f)))
            warm_f = [run_cpu(FULL, env) for _ in range(3)]
            for label, cold_f, cold_f_cpu, n_lines in colds:
                rows.append((f"first full-model send (reduced cached){label}", cold_f,
                             cold_f_cpu, statistics.median(r[0] for r in warm_f),
                             statistics.median(r[1] for r in warm_f), n_lines))
        if not a.skip_network:
            rows += network_rows(reduced_only, spare, a.cold_repeat, console)
        table = Table("1. cold start (one process each; compile = cold - warm)",
                      ["command", "cold wall [s]", "warm wall [s]", "compile wall [s]",
                       "compile CPU [s]", "target", "'compiling' lines"])
        for name, c, c_cpu, w, w_cpu, n in rows:
            table.add(name, f"{c:.2f}", f"{w:.2f}", f"{c - w:.2f}", f"{c_cpu - w_cpu:.2f}",
                      "≤ 10 s", n)
        table.print(console)

        base = [run(BASELINE, env)[0] for _ in range(a.repeat)]
        warm = [run(SEND, env)[0] for _ in range(a.repeat)]
        mb, mw = statistics.median(base), statistics.median(warm)
        table = Table(f"2. warm whole process (median of {a.repeat})",
                      ["command", "median [s]", "min [s]", "ratio to baseline", "target"])
        table.add("python -c 'import numpy, scipy, numba, pydantic, typer, rich'",
                  f"{mb:.3f}", f"{min(base):.3f}", "1.00", "")
        table.add("hgchan send PRR", f"{mw:.3f}", f"{min(warm):.3f}", f"{mw / mb:.2f}",
                  "≤ 1.0 s")
        table.print(console)

        import json
        splits = [json.loads(run(["-c", SPLIT], env)[1].stdout) for _ in range(3)]
        table = Table("3. split of a warm run (one process, median of 3)",
                      ["part", "time [s]"])
        med = {k: statistics.median(s[k] for s in splits) for k in splits[0]}
        table.add("imports (hgchan stages, numpy, scipy, numba)", f"{med['imports']:.3f}")
        table.add("numba cache load (first send - second send)",
                  f"{med['first send'] - med['second send']:.3f}")
        table.add("channel (second send)", f"{med['channel']:.4f}")
        table.add("receiver + decoder (second send)", f"{med['receive+decode']:.4f}")
        table.add("encode (second send)", f"{med['encode']:.4f}")
        table.print(console)


if __name__ == "__main__":
    main()
