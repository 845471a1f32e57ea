#!/usr/bin/env python
"""Accuracy against cost on the paper's send-signal scene: the ladder of ``hgchan accuracy``.

    python benchmarks/accuracy_ladder.py [--quick] [--scene S] [--json FILE] [--plot FILE.png]

Sends "PRR" (protocol ``paper-ternary``, 9 symbols x 250 tau) through every rung of
:func:`hgchan.analysis.accuracy.accuracy_ladder` — the reduced model at rtol 1e-3 .. 1e-9,
the reduced scene with one effect switched at a time, a reduced rung matched to the full
model (lumped storage, exact gap, physical Q), the full model of the scene's physical groups
at 8-64 cells and rtol 1e-3 .. 1e-6 — and prints the same table as the command, preceded by
the machine it ran on, and the verdict on the issue's target: a reduced rung within 1 % of
the full model's finest rung at >= 100x less time (or, if none, by how much they differ).
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"
if importlib.util.find_spec("hgchan") is None and SRC.is_dir():
    sys.path.insert(0, str(SRC))

from rich.text import Text  # noqa: E402

from hgchan.analysis.accuracy import accuracy_ladder, machine_info  # noqa: E402
from hgchan.plotting.accuracy import plot_ladder  # noqa: E402
from hgchan.cli.common import json_ready  # noqa: E402
from hgchan.cli.accuracy import ladder_lines, ladder_table, table_console  # noqa: E402
from hgchan.protocols import load_protocol  # noqa: E402
from hgchan.scenes import load_scene  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", default="paper-send-signal")
    ap.add_argument("--protocol", default="paper-ternary")
    ap.add_argument("--message", default="PRR")
    ap.add_argument("--quick", action="store_true", help="fewer rungs (as --quick)")
    ap.add_argument("--json", type=Path, help="also write the ladder as JSON here")
    ap.add_argument("--plot", type=Path, help="also draw error vs time (PNG)")
    args = ap.parse_args()

    console = table_console()
    info = machine_info()
    console.print(Text("machine: " + ", ".join(f"{k} {v}" for k, v in info.items()
                                                if k not in ("numpy", "scipy", "numba"))))
    console.print(Text(f"libraries: numpy {info['numpy']}, scipy {info['scipy']}, "
                       f"numba {info['numba']}"))
    t0 = time.perf_counter()
    ladder = accuracy_ladder(load_scene(args.scene), load_protocol(args.protocol),
                             args.message, quick=args.quick)
    console.print(ladder_table(ladder))
    for line in ladder_lines(ladder):
        console.print(Text(line), soft_wrap=True)
    console.print(Text(f"benchmark wall time {time.perf_counter() - t0:.1f} s"))
    if args.plot:
        plot_ladder(ladder, args.plot)
        console.print(f"plot: wrote {args.plot}")
    if args.json:
        args.json.write_text(json.dumps(json_ready(ladder.to_dict()), allow_nan=False))
        console.print(f"json: wrote {args.json}")


if __name__ == "__main__":
    main()
