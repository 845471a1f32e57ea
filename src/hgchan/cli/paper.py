"""``hgchan paper``: the paper's and the supplement's figures and claims, in one command.

The library behind it: :mod:`hgchan.analysis.paper` (claims and runners) and
:mod:`hgchan.plotting.paper` (the figures).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer
from rich.table import Table
from rich.text import Text

from hgchan.cli.common import JsonOpt, console, print_json, reported

app = typer.Typer()

_STYLE = {"reproduced": "green", "differs": "yellow", "cannot follow": "red",
          "not reproduced yet": "dim"}


@app.command()
@reported
def paper(
    out_dir: Annotated[str, typer.Option(
        "--out", "-o", metavar="DIR", help="Directory for the PNGs, report.md and "
                                           "report.json (created).")] = "paper",
    quick: Annotated[bool, typer.Option(
        "--quick", help="Coarse grids and short runs (under a minute on 2 cores).")] = False,
    only: Annotated[Optional[str], typer.Option(
        "--only", metavar="NAME[,NAME]",
        help="Run only these runners: equations, full_plots (figure 2, compare_full_model "
             "and the supplement's full_plot), vary_q, send_signal, phase_plot, chaos_plot, "
             "t1_t2_plot, approx_compare, coupled_system_phi.")] = None,
    json_: JsonOpt = False,
) -> None:
    """Regenerate the paper's and its supplement's figures from the presets, each with a table: the paper's claim, hgchan's number, and a verdict (reproduced / differs / cannot follow from the stated equations / not reproduced yet).

    Writes one PNG per figure, report.md and report.json into --out; --only runs a subset.
    One status line per runner goes to stderr (its wall and CPU time and verdicts).
    """
    from hgchan.api import paper as run_the_paper
    from hgchan.errors import InputError

    if not out_dir.strip():
        raise InputError("--out", out_dir, "must name a directory (an empty name would "
                         "write into the current one; give . for that)")
    out = Path(out_dir)
    err = console(stderr=True)

    def progress(name: str, figures: list, wall: float, cpu: float) -> None:
        rows = [c for f in figures for c in f.claims]
        paper = sum(1 for c in rows if c.source == "paper")
        err.print(f"runner {name}: {wall:.1f} s wall, {cpu:.1f} s CPU, {paper} paper "
                  f"row(s), {len(rows) - paper} hgchan check(s)")

    def drawn(count: int, wall: float, cpu: float) -> None:
        err.print(f"figures: {count} drawn in {wall:.1f} s wall, {cpu:.1f} s CPU")

    report = run_the_paper(out, quick=quick, only=only, on_runner=progress,
                           on_figures=drawn)
    md, js = report.files
    if json_:
        data = report.to_dict()
        data["report_md"], data["report_json"] = str(md), str(js)
        print_json(data)
        return
    outc = console(min_width=160)
    paper_rows = report.paper_claims()
    for title, rows in ((f"the paper's claims ({'quick' if quick else 'full'} run, "
                         f"{report.wall_time:.0f} s wall, {report.cpu_time:.0f} s CPU)",
                         paper_rows),
                        ("hgchan's own checks (not counted)", report.checks())):
        table = Table(title=Text(title), title_justify="left")
        for name in ("label", "this run measured", "tolerance", "verdict"):
            table.add_column(name, overflow="fold")
        for c in rows:
            table.add_row(c.label, c.measured, c.tolerance,
                          Text(c.verdict, style=_STYLE.get(c.verdict, "")))
        outc.print(table)
    outc.print(report.summary_lines()[0])
    outc.print(f"wrote {md}, {js} and {sum(1 for f in report.figures if f.image)} "
               f"figures in {out}")
