"""``hgchan accuracy``, ``error-budget`` and ``check-stability``: how right is the channel.

``hgchan accuracy`` (one transmission at a ladder of fidelities, with ``--budget`` the error
budget instead), ``hgchan error-budget`` and ``hgchan check-stability`` (the hard-case
suite). The library is :mod:`hgchan.analysis.accuracy` and
:mod:`hgchan.analysis.accuracy.hard_cases`.
"""

from __future__ import annotations

import math
from typing import Annotated, Any, Optional

import typer
from rich.console import Console
from rich.table import Table
from rich.text import Text

from hgchan.cli.common import (DEFAULT_MESSAGE, DEFAULT_PROTOCOL, DEFAULT_SCENE, DecoderOpt,
                               JsonOpt, MessageOpt, PlotOpt, ProtocolOpt, SceneOpt, SetOpt,
                               TextArg, check_decoder, check_plot, console, emit,
                               message_text, reported, split_sets)

app = typer.Typer()

QuickOpt = Annotated[bool, typer.Option(
    "--quick", help="Fewer rungs: 3 tolerances, 3 grids (8, 16, 32 cells), no "
                    "full-model effect rungs.")]

METRICS = {"w": "per-window periods", "c": "receiver crossing times / period",
           "s": "steady period per level"}


def table_console(min_width: int = 185) -> Console:
    """stdout for the wide tables: no soft wrap; at least ``min_width`` when not a terminal."""
    return console(min_width=min_width, soft_wrap=False)


def _e(x: Any, metric: str = "") -> str:
    if x is None or not isinstance(x, (int, float)) or not math.isfinite(x):
        return "-"
    return f"{x:.2g}" + (f" {metric}" if metric else "")


def ladder_table(ladder: Any) -> Table:
    """The ladder as a rich table (one row per rung, not-available effects included)."""
    table = Table(title=Text(
        f"accuracy ladder: {ladder.text!r} on {ladder.scene.name} / {ladder.protocol.name}, "
        f"decoder {ladder.decoder} (levels {', '.join(f'{e:g}' for e in ladder.protocol.levels)}"
        f", dtau {ladder.protocol.dtau:g})"), title_justify="left")
    for name, justify in (("physics (vs the scene's reduced model)", "left"),
                          ("model", "left"), ("settings", "left"), ("chan s", "right"),
                          ("rhs", "right"), ("steps", "right"), ("MiB", "right"),
                          ("disc.", "right"), ("vs ref", "right"), ("|Ê-E|", "right"),
                          ("err", "right"), ("P", "center")):
        table.add_column(name, justify=justify, no_wrap=True)
    for r in ladder.rungs:
        s = r.spec
        if not r.available:
            table.add_row(Text(s.physics), "-", "not available", "", "", "", "",
                          "", "", "", "", "", style="dim")
            continue
        settings = s.label + (" [ref]" if r.reference else "")
        err = f"{r.symbol_errors}/{r.n_symbols}"
        table.add_row(
            Text(s.physics), s.model or "-", Text(settings,
                                                  style="bold" if r.reference else ""),
            f"{r.wall:.3g}", str(r.rhs_evals), str(r.steps), f"{r.peak_mib:.3g}",
            ("ref" if r.reference else "finest") if (not math.isfinite(r.disc) and
                                                     s.kind in ("tolerance", "grid"))
            else _e(r.disc, r.disc_metric),
            "ref" if r.reference else _e(r.vs_ref, r.vs_ref_metric),
            _e(r.estimate_error), err, "●" if r.pareto else "")
    return table


def ladder_lines(ladder: Any) -> list[str]:
    ref = ladder.rungs[ladder.reference]
    conv = ladder.convergence
    lines = []
    n_rep = max((len(r.walls) for r in ladder.rungs if r.available), default=1)
    lines.append(
        "chan s: wall time of the channel integration, median of up to "
        f"{n_rep} repeats, one run above 0.5 s (send() adds a few ms of receiver and "
        "decoder); MiB: tracemalloc peak of the first run; disc.: error vs the finest rung "
        "of the same physics; vs ref: vs the reference rung; metrics: " + ", ".join(f"{k} = {v}" for k, v in METRICS.items())
        + "; |Ê-E|: max decoded-strain error (- = no window decoded); err: symbol errors; "
        "P: on the Pareto front of (chan s, vs ref).")
    line = f"reference: {ref.spec.physics}, {ref.spec.label} (chan {ref.wall:.3g} s)"
    parts = []
    for what in ("grid", "tolerance"):
        c = conv.get(what)
        if c:
            parts.append(f"vs {c['rung']} ({'half the cells' if what == 'grid' else 'looser rtol'}"
                         f"): {_e(c.get('error'))} {METRICS.get(c.get('metric', ''), '')}"
                         f" [window {_e(c.get('window'))}, crossings {_e(c.get('crossings'))},"
                         f" steady {_e(c.get('steady'))}]")
    if parts:
        line += "; its own convergence " + "; ".join(parts)
    lines.append(line)
    if ref.steady is not None:
        lines.append("reference steady periods: " + ", ".join(
            f"T(E={e:g}) = {t:.6g}" for e, t in zip(ladder.protocol.levels, ref.steady)))
    for r in ladder.not_available:
        lines.append(f"not available: {r.spec.effect or r.spec.physics}: "
                     f"{r.spec.reason or r.error}")
    lines.extend(ladder.notes)
    lines.append("warm-up (kernel load/compile, excluded): " + ", ".join(
        f"{k} {v:.2g} s" for k, v in ladder.warm_up.items()))
    return lines


def budget_table(budget: Any) -> Table:
    levels = budget.protocol.levels
    table = Table(title=Text(
        f"error budget: {budget.scene.name} / {budget.protocol.name}, decoder "
        f"{budget.decoder}: relative period error (decoded strain error)"),
        title_justify="left")
    table.add_column("component", no_wrap=True)
    for e in levels:
        table.add_column(f"E = {e:g}", justify="right", no_wrap=True)
    table.add_column("what", overflow="fold")
    group = None
    for row in budget.rows:
        if group is not None and row.group != group:
            table.add_section()
        group = row.group
        cells = [f"{_e(r)} ({_e(s)})" if r == r else "-" for r, s in zip(row.rel, row.strain)]
        table.add_row(row.component, *cells, Text(row.note))
    return table


def stability_table(results: list) -> Table:
    table = Table(title=Text("check-stability: hard cases of the channel models"),
                  title_justify="left", show_lines=True)
    for name, kw in (("case", dict(no_wrap=True)), ("what", dict(ratio=2)),
                     ("why hard", dict(ratio=3)), ("expected", dict(ratio=2)),
                     ("result", dict(ratio=3)), ("wall s", dict(justify="right", no_wrap=True)),
                     ("steps", dict(justify="right", no_wrap=True))):
        table.add_column(name, overflow="fold", **kw)
    for r in results:
        c = r.case
        table.add_row(Text(c.name), Text(c.what), Text(c.why_hard), Text(c.expected),
                      Text(r.summary, style="green" if r.passed else "bold red"),
                      f"{r.wall:.2g}" if r.wall == r.wall else "-", str(r.steps))
    return table


def _load(scene: str, protocol: str, set_: Any, text: str, decoder: str,
          plot: Any) -> tuple[Any, Any]:
    """Scene and protocol, with the text, decoder and plot path checked before any run."""
    from hgchan.protocols import load_protocol
    from hgchan.scenes import load_scene

    check_decoder(decoder)
    scene_over, protocol_over = split_sets(set_)
    sc = load_scene(scene, scene_over)
    pr = load_protocol(protocol, protocol_over)
    pr.encode(text)
    check_plot(plot)
    return sc, pr


def _budget(sc: Any, pr: Any, text: str, decoder: str, quick: bool, plot: Any,
            json_: bool) -> None:
    from hgchan.analysis.accuracy import error_budget
    from hgchan.plotting.accuracy import plot_budget

    budget = error_budget(sc, pr, text, decoder=decoder, quick=quick)

    def render() -> None:
        out = table_console()
        out.print(budget_table(budget))
        for name, values in budget.periods.items():
            out.print(Text(f"steady periods, {name}: " + ", ".join(
                "-" if v is None else f"{v:.6g}" for v in values)))
        for line in budget.notes:
            out.print(Text(line))
        out.print(Text(f"wall time {budget.wall:.3g} s"))

    emit(json_=json_, data=budget.to_dict, render=render, plot=plot,
         draw=lambda path: plot_budget(budget, path))


@app.command("accuracy")
@reported
def accuracy(
    text: TextArg = None,
    message: MessageOpt = None,
    scene: SceneOpt = DEFAULT_SCENE,
    protocol: ProtocolOpt = DEFAULT_PROTOCOL,
    set_: SetOpt = None,
    decoder: DecoderOpt = "formula",
    quick: QuickOpt = False,
    no_full: Annotated[bool, typer.Option(
        "--no-full", help="Leave out the full-model rungs.")] = False,
    budget: Annotated[bool, typer.Option(
        "--budget", help="Print the error budget instead (= hgchan error-budget).")
    ] = False,
    plot: PlotOpt = None,
    json_: JsonOpt = False,
) -> None:
    """The same transmission at a ladder of fidelities: accuracy against cost.

    Sends TEXT (or [bold]--message NAME|FILE[/bold]; default PRR) at every rung. Rungs: the reduced model at several tolerances; the reduced scene with one effect switched at a time (effects no model supports are listed as not available, with the engine's reason); a reduced rung matched to the full model (lumped storage, exact gap, physical Q); the full model of the scene's physical groups at several grids and tolerances. Per rung: channel wall time (median of repeats), rhs evaluations, steps, peak memory, period error against the finest rung of the same physics (discretisation) and against the reference (the finest full rung: model difference included), max |Ê-E|, symbol errors. --plot draws error against time on log axes with the Pareto front.
    """
    text = message_text(text, message, default=DEFAULT_MESSAGE)
    sc, pr = _load(scene, protocol, set_, text, decoder, plot)
    if budget:
        _budget(sc, pr, text, decoder, quick, plot, json_)
        return
    from hgchan.analysis.accuracy import accuracy_ladder
    from hgchan.plotting.accuracy import plot_ladder

    ladder = accuracy_ladder(sc, pr, text, decoder=decoder, quick=quick, full=not no_full)

    def render() -> None:
        out = table_console()
        out.print(ladder_table(ladder))
        for line in ladder_lines(ladder):
            out.print(Text(line), soft_wrap=True)

    emit(json_=json_, data=ladder.to_dict, render=render, plot=plot,
         draw=lambda path: plot_ladder(ladder, path))


@app.command("error-budget")
@reported
def error_budget_cmd(
    text: TextArg = None,
    message: MessageOpt = None,
    scene: SceneOpt = DEFAULT_SCENE,
    protocol: ProtocolOpt = DEFAULT_PROTOCOL,
    set_: SetOpt = None,
    decoder: DecoderOpt = "formula",
    quick: QuickOpt = False,
    plot: PlotOpt = None,
    json_: JsonOpt = False,
) -> None:
    """Split the decode error of a scene into formula, model, discretisation and transient error.

    Sends TEXT (or [bold]--message NAME|FILE[/bold]; default PRR). Per protocol level, as relative period error and as the decoded-strain error it causes: the strong-coupling formula (paper, volume, storage weightings) against the simulated steady period of the same model; the reduced model against the full model at a fine grid, without and with lumped storage; default against fine tolerance or grid; and the per-window periods of the transmission with settle_periods 0, 1, 2 against the steady period. --plot draws stacked bars.
    """
    text = message_text(text, message, default=DEFAULT_MESSAGE)
    sc, pr = _load(scene, protocol, set_, text, decoder, plot)
    _budget(sc, pr, text, decoder, quick, plot, json_)


@app.command("check-stability")
@reported
def check_stability(
    slow: Annotated[bool, typer.Option(
        "--slow", help="Also run the slow cases (fine grids, long full-model runs).")
    ] = False,
    case: Annotated[Optional[list[str]], typer.Option(
        "--case", metavar="NAME", help="Run only this case (repeatable).")] = None,
    json_: JsonOpt = False,
) -> None:
    """Run the hard-case suite of the channel models and print it as a table.

    One row per case (stiff relaxation B = 50, Q = 1000 and Q -> 0, E -> 0.99, m from 1 to inf, Phi_inf = 3, dtau shorter than a period, a threshold grazed by the oscillation, a 10^4-tau run, very fast water, coarse and fine grids): what it is, why it is hard, the expected behaviour, the result of its checks (finite non-negative concentrations, polymer conserved, no repeated switching at Y*, bounded steps, stable under halving the tolerance or the grid spacing), wall time and steps. Exit code 3 (a numerical failure) if any case fails, 0 if all pass.
    """
    from hgchan.analysis.accuracy.hard_cases import run_suite

    results = run_suite(slow=slow, names=case)
    failed = [r for r in results if not r.passed]
    def data() -> dict[str, Any]:
        return {"cases": [r.to_dict() for r in results],
                "passed": len(results) - len(failed), "failed": len(failed)}

    def render() -> None:
        out = table_console(200)
        out.print(stability_table(results))
        verdict = (f"{len(results) - len(failed)} of {len(results)} cases pass"
                   + ("" if slow or case else " (fast cases; --slow for all)"))
        out.print(Text(verdict, style="bold green" if not failed else "bold red"))

    emit(json_=json_, data=data, render=render)
    if failed:
        raise typer.Exit(3)  # a failed hard case is a numerical failure (never exit 1)
