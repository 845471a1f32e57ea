"""Peak memory of ``hgchan send`` against the message length (issue 21: 5000 characters in
at most 500 MB), and the estimate :mod:`hgchan.budget` refuses runs by.

Run: ``python benchmarks/memory.py [--lengths 300,2131,5000] [--every-step 300] [--plain]``.

Each row is one whole process ``python -m hgchan send --message FILE`` whose text is the
first N characters of the built-in ``long`` message, repeated (letters and spaces only).
Its peak resident set size comes from ``wait4`` (the kernel's own count for that process).

- **baseline**, measured in the same run: ``hgchan send A`` (one letter, 750 tau): the
  imports, the compiled kernels and a short record. Every row gives its ratio to it and
  its growth above it.
- **receiver's record** (what ``send`` keeps for a long run: ``record="receiver"``,
  :func:`hgchan.budget.receiver_record`).
- **every step** (``--every-step N``: the same for the lengths up to N, through
  ``hgchan.link.send(..., record=True)``, the record every run kept before; 2131
  characters take about 2.5 GB and 5000 about 6 GB that way, so by default only 300).

The estimate column is :func:`hgchan.budget.record_bytes` for the record's tau, against
the growth: above 1 it is an upper bound, as a refusal needs. The machine is shared: the
wall times include waiting for a core (compare the CPU times); the peaks do not depend
on it.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import time
import tomllib
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import Table, get_console, machine_lines, say  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
LIMIT = 500 * 2**20

EVERY_STEP = """
import sys
from hgchan.api import DEFAULT_PROTOCOL
from hgchan.link import send
from hgchan.messages import load_message
from hgchan.protocols import load_protocol
from hgchan.scenes import load_scene
tx = send(load_message(sys.argv[1]), load_scene(), load_protocol(DEFAULT_PROTOCOL),
          record=True)
print(tx.verdict())
"""


def text_of_length(n: int) -> str:
    long = tomllib.loads((ROOT / "messages" / "long.toml").read_text())["text"]
    return ((long + " ") * (n // len(long) + 1))[:n]


def peak_of(args: list[str], env: dict[str, str]) -> tuple[int, float, float, int, str]:
    """Peak RSS [bytes], wall and CPU time (user + system) [s], exit code and last stdout
    line of one process."""
    t0 = time.perf_counter()
    with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
        proc = subprocess.Popen([sys.executable, *args], env=env, stdout=out, stderr=err)
        _, status, usage = os.wait4(proc.pid, 0)
        proc.returncode = os.waitstatus_to_exitcode(status)
        wall = time.perf_counter() - t0
        out.seek(0)
        err.seek(0)
        lines = (out.read().strip().splitlines() or err.read().strip().splitlines()
                 or [""])
    return (usage.ru_maxrss * 1024, wall, usage.ru_utime + usage.ru_stime, proc.returncode,
            lines[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--lengths", default="300,2131,5000",
                    help="message lengths in characters, comma-separated")
    ap.add_argument("--every-step", type=int, default=300,
                    help="also keep every step for the lengths up to this (0: none)")
    ap.add_argument("--plain", action="store_true")
    a = ap.parse_args()
    console = get_console(a.plain)
    for line in machine_lines():
        say(console, line)
    from hgchan import budget
    from hgchan.api import DEFAULT_PROTOCOL
    from hgchan.protocols import load_protocol

    env = {**os.environ, "PYTHONPATH": str(ROOT / "src"), "HGCHAN_MEMORY_LIMIT": "64G"}
    lengths = [int(x) for x in a.lengths.split(",") if x.strip()]
    proto = load_protocol(DEFAULT_PROTOCOL)
    rows = []
    with tempfile.TemporaryDirectory(prefix="hgchan-memory-") as tmp:
        def message(n: int) -> tuple[str, float]:
            path = Path(tmp) / f"m{n}.txt"
            text = "A" if n == 1 else text_of_length(n)
            path.write_text(text)
            return str(path), float(len(proto.encode(text)) * (proto.dtau + proto.guard))

        path, tau = message(1)
        base, base_wall, base_cpu, code, last = peak_of(["-m", "hgchan", "send", "--message", path],
                                              env)
        if code != 0:
            raise SystemExit(f"the baseline send failed (exit {code}): {last}")
        for n in lengths:
            path, tau = message(n)
            runs = [("receiver's record", ["-m", "hgchan", "send", "--message", path], True)]
            if n <= a.every_step:
                runs.append(("every step", ["-c", EVERY_STEP, path], False))
            for label, args, compact in runs:
                peak, wall, cpu, code, last = peak_of(args, env)
                rows_est, _ = budget.record_bytes(tau, 1e-5, 8, compact=compact)
                rows.append((n, label, tau, peak, wall, cpu, code, rows_est, last))

    table = Table(f"peak RSS of hgchan send (baseline: send 'A', {base / 2**20:.0f} MiB, "
                  f"{base_wall:.1f} s wall, {base_cpu:.1f} s CPU)",
                  ["characters", "record", "tau", "peak [MiB]", "ratio to baseline",
                   "growth [MiB]", "estimate [MiB]", "estimate / growth", "≤ 500 MB",
                   "wall [s]", "CPU [s]", "exit", "decoded"])
    for n, label, tau, peak, wall, cpu, code, est, last in rows:
        grown = peak - base
        ok = re.search(r"\b0 of \d+ symbol errors", last) is not None
        table.add(n, label, f"{tau:.3g}", f"{peak / 2**20:.0f}", f"{peak / base:.2f}",
                  f"{grown / 2**20:.0f}", f"{est / 2**20:.0f}",
                  f"{est / grown:.2f}" if grown > 0 else "-",
                  "yes" if peak <= LIMIT else "no", f"{wall:.0f}", f"{cpu:.0f}", code,
                  "0 errors" if ok else last[-60:])
    table.print(console)


if __name__ == "__main__":
    main()
