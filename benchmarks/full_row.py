#!/usr/bin/env python
"""Benchmark of the full row model (N gels, docs/networks.md §9) against the two-gel full model.

    python benchmarks/full_row.py [--repeat N] [--cells C] [--duration T] [--plain]

Cases, all on the physics of ``short-gap-full`` (Da 0.1, delta 2.5, advection on), the
sender at E = 0.2 for ``--duration`` tau (default 600), ``--cells`` per subdomain
(default 24, FullChannel's), rtol 1e-5, atol 1e-8:

- ``two-gel``: :class:`~hgchan.channel.full.FullChannel` (the reference);
- ``row of 2``: :class:`~hgchan.channel.full_row.FullRowChannel` on the same two gels
  (receiver at the left wall, sender at the right; the same steps, bit for bit);
- ``row of 3``: sender, passive gel, receiver, gaps of 2 a0 (about the two-gel gap).

Each case runs once to compile (not timed), then ``--repeat`` times; the table gives the
medians. "per unknown" divides by the state size (9 cells + 2 for two gels, 15 cells + 4
for three), "per tau" by the duration. The ratios are against the two-gel model measured
in the same run. Target (issue 19): the row of 3 costs <= 2x per unknown what the two-gel
full model costs.
"""

from __future__ import annotations

import argparse
import importlib.util
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"
if importlib.util.find_spec("hgchan") is None and SRC.is_dir():
    sys.path.insert(0, str(SRC))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import Table, get_console, machine_lines, say  # noqa: E402


def cases(cells: int, duration: float):
    from hgchan.channel.full import FullChannel
    from hgchan.channel.full_row import FullRowChannel
    from hgchan.network.scene import network_from_dict
    from hgchan.scenes import load_scene
    from hgchan.transmitter import StrainSchedule

    scene = load_scene("short-gap-full")
    sched = StrainSchedule.constant(0.2, duration)
    data = scene.model_dump()

    def row(gels):
        return network_from_dict({**data, "name": "bench-row", "topology": "row", "gels": [
            {"name": n, "role": r, "position": x} for n, r, x in gels]})

    two = row([("rx", "receiver", 0.0), ("tx", "sender", scene.ell - 1.0)])
    three = row([("tx", "sender", 0.0), ("g2", "passive", 3.0), ("rx", "receiver", 6.0)])
    return [
        ("two-gel", lambda: FullChannel(scene, cells=cells).transmit(sched)),
        ("row of 2", lambda: FullRowChannel(two, cells=cells).transmit({1: sched})),
        ("row of 3", lambda: FullRowChannel(three, cells=cells).transmit({0: sched})),
    ]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--cells", type=int, default=24)
    ap.add_argument("--duration", type=float, default=600.0)
    ap.add_argument("--plain", action="store_true")
    args = ap.parse_args()
    console = get_console(args.plain)
    for line in machine_lines():
        say(console, line)
    results = []
    for name, run in cases(args.cells, args.duration):
        tr = run()  # compile / load, and the step counts
        walls = []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            run()
            walls.append(time.perf_counter() - t0)
        gels = tr.width.shape[1]
        unknowns = 3 * args.cells * (2 * gels - 1) + 2 * gels - 2
        results.append((name, gels, unknowns, tr.stats["steps"], statistics.median(walls),
                        len(tr.events.select("deswell"))))
    ref = results[0]
    per_ref = ref[4] / ref[2] / args.duration
    step_ref = ref[4] / ref[3] / ref[2]
    table = Table(f"full model: wall time per unknown and tau (cells {args.cells}, "
                  f"{args.duration:g} tau, E = 0.2, medians of {args.repeat})",
                  ["case", "unknowns", "steps", "deswells", "wall s", "ns / unknown / tau",
                   "ratio", "ns / unknown / step", "ratio"])
    for name, gels, unknowns, steps, wall, nev in results:
        per = wall / unknowns / args.duration
        per_step = wall / steps / unknowns
        table.add(name, unknowns, f"{steps:,}", nev, f"{wall:.3f}", f"{per * 1e9:.1f}",
                  f"{per / per_ref:.2f}", f"{per_step * 1e9:.1f}",
                  f"{per_step / step_ref:.2f}")
    table.print(console)


if __name__ == "__main__":
    main()
