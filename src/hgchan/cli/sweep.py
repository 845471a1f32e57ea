"""``hgchan sweep``, ``export``, ``report`` and ``compare-protocols``: error rates over grids.

``sweep`` (SER over a grid, into SQLite, resumable), ``export`` (CSV/JSON), ``report``
(shortest reliable dtau, rates, capacity, plots) and ``compare-protocols`` (protocols side by
side). The library behind them is in :mod:`hgchan.analysis.sweep`,
:mod:`~hgchan.analysis.store`, :mod:`~hgchan.analysis.report` and
:mod:`~hgchan.analysis.sweep_compare`.
"""

from __future__ import annotations

import math
import os
import shlex
import sys
from enum import Enum
from pathlib import Path
from typing import Annotated, Any, Optional

import typer
from rich.console import Console
from rich.table import Table
from rich.text import Text

from hgchan.cli.common import (DEFAULT_PROTOCOL, DEFAULT_SCENE, CellsOpt, DecoderOpt, JsonOpt,
                               ModelOpt, ProtocolOpt, ReceiverOpt, RtolOpt, SceneOpt, SetOpt,
                               SyncOpt, FlagsOpt,
                               check_decoder, console, emit, fmt, fmt_pm, fmt_share, json_ready, print_json,
                               reported, scene_for_model, split_sets, warn)

app = typer.Typer()


class CIName(str, Enum):
    wilson = "wilson"
    clopper_pearson = "clopper-pearson"


class Criterion(str, Enum):
    upper = "upper"
    point = "point"


ResultsArg = Annotated[Path, typer.Argument(metavar="RESULTS",
                                            help="SQLite results file of hgchan sweep.")]
CIOpt = Annotated[CIName, typer.Option(
    "--ci", help="95 % interval of the error rates: wilson (score) or clopper-pearson "
                 "(exact, conservative).")]
RunOpt = Annotated[Optional[str], typer.Option(
    "--run", metavar="KEY", help="Run key (or a unique prefix); default: the latest run.")]


def _wide() -> Console:
    """stdout; not a terminal (a pipe, a file): wide enough for the tables."""
    return console(min_width=200)


def _command_line() -> str:
    return shlex.join(["hgchan", *sys.argv[1:]])


# ----------------------------------------------------------------------- sweep

@app.command()
@reported
def sweep(
    grid: Annotated[Optional[list[str]], typer.Option(
        "--grid", "-g", metavar="FIELD=VALUES",
        help="Grid axis, repeatable: a scene or protocol field (as in --set), or receiver, "
             "sync or decoder, and its values: a comma list ([bold]dtau=50,100,250[/bold], "
             "[bold]receiver=zero-crossing,crossing-times[/bold]), "
             "[bold]logspace(a,b,n)[/bold] = 10**linspace(a,b,n) or "
             "[bold]linspace(a,b,n)[/bold]. Default: "
             "[bold]Q=logspace(-3,3,13) dtau=50,75,100,150,250[/bold].")] = None,
    scene: SceneOpt = DEFAULT_SCENE,
    protocol: ProtocolOpt = DEFAULT_PROTOCOL,
    set_: SetOpt = None,
    symbols: Annotated[int, typer.Option(
        "--symbols", "-n", help="Symbols per cell (the default of --max-symbols).")] = 200,
    max_symbols: Annotated[Optional[int], typer.Option(
        "--max-symbols", help="Stop a cell after this many symbols "
                              "(default: --symbols).")] = None,
    target_errors: Annotated[int, typer.Option(
        "--target-errors", help="Stop a cell once this many symbol errors "
                                "(erasures included) are seen.")] = 100,
    batch: Annotated[int, typer.Option(
        "--batch", help="Symbols per message (each message starts from the scene's "
                        "initial state).")] = 50,
    chunk_symbols: Annotated[int, typer.Option(
        "--chunk-symbols", help="Split a cell of more symbols into chunks of this many "
                                "(whole messages), each seeded from the cell and its "
                                "index, computed by any worker and committed on its own; "
                                "the table is the same for any -j or scheduler.")
    ] = 10_000,
    sample_windows: Annotated[int, typer.Option(
        "--sample-windows", help="Keep a sample of per-window records of each cell (its "
                                 "first messages, whole, until this many windows: sent "
                                 "and decided symbol, strain estimate, period, and the "
                                 "periods for the eye diagram) for [bold]report "
                                 "--plot-dir[/bold]; 0: none. Changes no count.")] = 100,
    noise_seeds: Annotated[int, typer.Option(
        "--noise-seeds", help="With measurement noise: decode each message under this "
                              "many noise seeds (every message has fresh seeds "
                              "anyway).")] = 1,
    seed: Annotated[int, typer.Option(
        "--seed", help="Base seed; a cell's random streams come from (seed, its grid "
                       "values) only.")] = 0,
    decoder: DecoderOpt = "formula",
    receiver: ReceiverOpt = "zero-crossing",
    sync: SyncOpt = "known",
    flags: FlagsOpt = "status",
    model: ModelOpt = None,
    cells: CellsOpt = None,
    rtol: RtolOpt = 1e-5,
    margin_rtol: Annotated[bool, typer.Option(
        "--margin-rtol", help="Choose rtol from the decision margin (the loosest whose "
                              "window periods stay within a tenth of the smallest "
                              "period-to-boundary distance, at the base scene); overrides "
                              "--rtol.")] = False,
    ci: CIOpt = CIName.wilson,
    results: Annotated[Path, typer.Option(
        "--results", "-o", metavar="FILE.sqlite",
        help="Results file; rerunning the same command resumes it.")] = Path(
            "sweep.sqlite"),
    workers: Annotated[Optional[int], typer.Option(
        "--workers", "-j", help="Local worker processes (default: all cores; 1 runs "
                                "in this process).")] = None,
    scheduler: Annotated[Optional[str], typer.Option(
        "--scheduler", metavar="tcp://HOST:PORT",
        help="Run the cells on this Dask cluster instead of local processes.")] = None,
    progress: Annotated[bool, typer.Option(
        "--progress/--no-progress", help="Progress bar on stderr.")] = True,
    json_: JsonOpt = False,
) -> None:
    """Symbol error rate over a grid of scene and protocol fields, stored in SQLite.

    Each cell sends random symbols in messages of --batch until --target-errors errors or --max-symbols symbols, and records SER (with a 95 % interval), bit error rate, |Ê - E| and the confusion matrix. Finished cells are committed one by one (a cell of more than --chunk-symbols symbols chunk by chunk): an interrupted sweep loses only the cells or chunks in flight, and the same command resumes it. See [bold]hgchan report[/bold] and [bold]hgchan export[/bold].
    """
    from hgchan.analysis.store import ResultStore
    from hgchan.analysis.sweep import (DEFAULT_GRID, SweepSettings, parse_grid,
                                       run_sweep, summarize_cell)
    from hgchan.errors import InputError
    from hgchan.protocols import load_protocol
    from hgchan.scenes import load_scene

    check_decoder(decoder)
    scene_over, protocol_over = split_sets(set_)
    sc = scene_for_model(load_scene(scene, scene_over), model, cells)
    pr = load_protocol(protocol, protocol_over)
    axes = parse_grid(grid or DEFAULT_GRID)
    from hgchan.budget import cap_workers

    n_workers = workers if workers is not None else (os.cpu_count() or 1)
    n_workers, capped = cap_workers(n_workers)
    if capped and workers is not None:
        warn([capped])
    chosen = None
    if margin_rtol:
        from hgchan.fastlink.batch import margin_tolerance

        chosen = margin_tolerance(sc, pr, decoder)
        if isinstance(chosen, str):
            raise InputError("margin_rtol", True, f"cannot measure the margin: {chosen}")
        rtol = chosen.rtol
    settings = SweepSettings(seed=seed, batch=batch, noise_seeds=noise_seeds,
                             target_errors=target_errors,
                             max_symbols=max_symbols if max_symbols is not None
                             else symbols, decoder=decoder, receiver=receiver, sync=sync,
                             rtol=rtol, model=model,
                             chunk_symbols=chunk_symbols, cells=cells,
                             sample_windows=sample_windows, flags=flags)
    if cells is not None:
        from hgchan.channel.full import FullChannel

        FullChannel(sc, **settings.channel_options(sc))  # validates the grid at once
    from hgchan.analysis.sweep import cell_tasks

    tasks = cell_tasks(sc, pr, axes, settings)  # bad grid values fail before the file
    from hgchan.receiver.sensor import check_frame_interval

    # where scene and protocol meet (a lazily built grid: its cells refuse when they run)
    for task in (tasks if tasks.eager else []):
        check_frame_interval(task.scene["frame_interval"], task.protocol["dtau"])
    err = console(stderr=True)
    bar = _CellBar(err, show=progress and not json_ and err.is_terminal, json_=json_,
                   results=results)
    with ResultStore(results) as store:
        with bar.bar:
            summary = run_sweep(store, sc, pr, axes, settings, workers=n_workers,
                                scheduler=scheduler, command=_command_line(),
                                on_start=bar.on_start, on_result=bar.on_result,
                                on_chunk=bar.on_chunk)
        cells = {c["cell_key"]: c for c in store.cells(summary.run_key)}
    order = [t.cell_key for t in tasks]
    rows = [summarize_cell(cells[k], ci.value) for k in order if k in cells]

    def data() -> dict[str, Any]:
        return {"run_key": summary.run_key, "results": str(results), "rtol": settings.rtol,
                "flags": settings.flags,
                "rtol_choice": None if chosen is None else chosen.text(),
                "cells_total": summary.total, "cells_skipped": summary.skipped,
                "cells_computed": summary.computed, "cells_failed": len(summary.failed),
                "failures": [{"cell": k, "error": e} for k, e in summary.failed],
                "wall_time": summary.wall_time, "cells": rows}

    def render() -> None:
        fixed = {"decoder": f"{decoder} decoder", "receiver": f"{receiver} receiver",
                 "sync": f"sync {sync}"}
        if flags != "status":
            fixed["flags"] = f"{flags} flags"
        _print_sweep(rows, [a.name for a in axes], fixed, ci.value,
                     f"scene {sc.name} / protocol {pr.name}", chosen, summary, results)

    emit(json_=json_, data=data, render=render)
    if summary.failed:
        warn([f"cell {k} failed: {e}" for k, e in summary.failed]
              + ["failed cells are retried when the same command runs again"])
        raise typer.Exit(3)


class _CellBar:
    """The sweep's progress bar on stderr: one step per cell, a chunked cell advancing by
    its chunks."""

    def __init__(self, err: Any, *, show: bool, json_: bool, results: Path) -> None:
        from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TextColumn,
                                   TimeElapsedColumn, TimeRemainingColumn)

        self.err, self.json_, self.results = err, json_, results
        self.bar = Progress(TextColumn("cells"), BarColumn(), MofNCompleteColumn(),
                            TimeElapsedColumn(), TextColumn("eta"), TimeRemainingColumn(),
                            console=err, disable=not show, transient=False)
        self.done: dict[str, float] = {}
        self.task: Any = None

    def on_start(self, todo: int, skipped: int) -> None:
        if skipped and not self.json_:
            self.err.print(f"resuming: {skipped} finished cells in {self.results} skipped")
        self.task = self.bar.add_task("cells", total=todo)

    def on_result(self, task: Any, result: Any) -> None:
        # a chunked cell advanced by its chunks already: the rest of its step
        self.bar.advance(self.task, 1.0 - self.done.pop(task.cell_key, 0.0))

    def on_chunk(self, task: Any, result: Any) -> None:
        step = 1.0 / task.settings.chunks
        if self.done.get(task.cell_key, 0.0) + step < 1.0:
            self.done[task.cell_key] = self.done.get(task.cell_key, 0.0) + step
            self.bar.advance(self.task, step)


def _print_sweep(rows: list[dict[str, Any]], names: list[str], fixed: dict[str, str],
                 ci: str, title: str, chosen: Any, summary: Any, results: Path) -> None:
    """The sweep's table: one row per cell, the grid's axes first (``fixed``: the
    decoder, receiver and sync settings that are not axes, for the title)."""
    shown = [text for key, text in fixed.items() if key not in names]
    table = Table(title=Text(f"SER: {title}, {', '.join(shown + [ci])} 95 %"),
                  title_justify="left")
    for name in [*names, "n", "err", "eras", "SER", "95 % CI", "BER", "|Ê-E| mean ± std"]:
        table.add_column(name, justify="right", no_wrap=True)
    for r in rows:
        table.add_row(*[fmt(r[n], ".4g") for n in names], str(r["symbols"]),
                      str(r["errors"]), str(r["erasures"]), fmt(r["ser"], ".3g"),
                      f"{fmt(r['ser_low'], '.2g')}-{fmt(r['ser_high'], '.2g')}",
                      fmt(r["ber"], ".3g"),
                      f"{fmt(r['strain_err_mean'], '.3f')} ± "
                      f"{fmt(r['strain_err_std'], '.3f')}")
    out = _wide()
    out.print(table)
    if chosen is not None:
        out.print(chosen.text())
    out.print(f"run {summary.run_key} in {results}: {summary.computed} cells "
              f"computed, {summary.skipped} skipped (already there), "
              f"{len(summary.failed)} failed, {summary.wall_time:.1f} s")


# ----------------------------------------------------------------------- export

@app.command()
@reported
def export(
    results: ResultsArg,
    csv: Annotated[bool, typer.Option("--csv", help="CSV, one row per cell.")] = False,
    json_: Annotated[bool, typer.Option(
        "--json", help="JSON: the runs (scene, protocol, settings) and their cells.")
    ] = False,
    output: Annotated[Optional[Path], typer.Option(
        "--output", "-o", metavar="FILE", help="Write here instead of stdout.",
        dir_okay=False)] = None,
    run: RunOpt = None,
    ci: CIOpt = CIName.wilson,
) -> None:
    """Write the cells of a results file as CSV or JSON (SER and BER with intervals)."""
    import csv as csv_module
    import io
    import json

    from hgchan.analysis.store import ResultStore
    from hgchan.analysis.sweep import summarize_cell
    from hgchan.errors import InputError

    if csv == json_:
        raise InputError("format", "--csv" if csv else "none",
                         "give exactly one of --csv and --json")
    with ResultStore(results, create=False) as store:
        runs = store.runs() if run is None else [store.run(run)]
        keys = {r["run_key"] for r in runs}
        cells = [summarize_cell(c, ci.value) for c in store.cells() if c["run_key"] in keys]
    if json_:
        text = json.dumps(json_ready({"runs": runs, "cells": cells}), allow_nan=False,
                          indent=1) + "\n"
    else:
        params = list(dict.fromkeys(k for r in runs for a in r["grid"]
                                    for k in [a["name"]]))
        fixed = ["run_key", "cell_key", "symbols", "errors", "erasures", "ser",
                 "ser_low", "ser_high", "bit_errors", "bits", "ber", "ber_low",
                 "ber_high", "strain_err_mean", "strain_err_std", "mean_period",
                 "messages", "noise_seeds", "wall_time", "ci", "confusion",
                 "flag_windows", "flagged", "unflagged_errors", "flagged_right",
                 "unflagged_error_share", "flagged_right_share"]
        extra = [k for c in cells for k in c if k not in fixed and k not in params]
        columns = params + list(dict.fromkeys(extra)) + fixed
        buf = io.StringIO()
        writer = csv_module.DictWriter(buf, columns, extrasaction="ignore")
        writer.writeheader()
        for c in cells:
            row = {k: c.get(k) for k in columns}
            row["confusion"] = json.dumps(c["confusion"])
            for k, v in row.items():
                if isinstance(v, (list, dict)):
                    row[k] = json.dumps(v)
                elif isinstance(v, float) and not math.isfinite(v):
                    row[k] = ""
            writer.writerow(row)
        text = buf.getvalue()
    if output is None:
        sys.stdout.write(text)
    else:
        try:
            output.write_text(text)
        except OSError as err:
            raise InputError("output", str(output),
                             f"cannot be written: {err.strerror}") from None
        console(stderr=True).print(f"wrote {len(cells)} cells to {output}")


# ----------------------------------------------------------------------- report

@app.command()
@reported
def report(
    results: ResultsArg,
    run: RunOpt = None,
    target_ser: Annotated[float, typer.Option(
        "--target-ser", help="SER a symbol duration must meet.")] = 1e-2,
    criterion: Annotated[Criterion, typer.Option(
        "--criterion", help="upper: the upper end of the 95 % interval must meet the "
                            "target (rates supported at 95 % confidence); point: the "
                            "estimate must.")] = Criterion.upper,
    ci: CIOpt = CIName.wilson,
    t_react: Annotated[Optional[float], typer.Option(
        "--t-react", metavar="SECONDS",
        help="Reaction time t_react in seconds: adds rates per second.")] = None,
    plot_dir: Annotated[Optional[Path], typer.Option(
        "--plot-dir", metavar="DIR", help="Write PNG plots here (SER heatmap, SER vs "
                                           "dtau, rate vs the first axis, and per "
                                           "sampled cell its period eye diagram and "
                                           "decision regions).",
        file_okay=False)] = None,
    eye_cells: Annotated[str, typer.Option(
        "--eye-cells", metavar="auto|all|none|FIELD=VALUE,...",
        help="With --plot-dir: the cells whose eye diagram and decision regions are "
             "drawn from their stored sample (auto: all if at most 16 cells have one, "
             "else none).")] = "auto",
    json_: JsonOpt = False,
) -> None:
    """Bandwidth of a sweep: per value of the other axes (e.g. per Q, per receiver with [bold]--grid receiver=...[/bold]), the shortest dtau meeting the target SER, its symbol and bit rates, bits per oscillation period, mutual information and capacity (Blahut-Arimoto) of the measured confusion matrix."""
    from hgchan.analysis.report import build_report
    from hgchan.plotting.sweep import write_plots
    from hgchan.analysis.store import ResultStore

    with ResultStore(results, create=False) as store:
        rep = build_report(store, run, target_ser=target_ser,
                           criterion=criterion.value, ci=ci.value, t_react=t_react)
    plots = write_plots(rep, plot_dir, eye_cells) if plot_dir is not None else []

    def data() -> dict[str, Any]:
        return {**rep.to_dict(), "plots": [str(p) for p in plots]}

    emit(json_=json_, data=data, render=lambda: _print_report(rep, ci.value, criterion.value,
                                                             target_ser, t_react, plots))


def _print_report(rep: Any, ci: str, criterion: str, target_ser: float,
                  t_react: float | None, plots: list[Path]) -> None:
    group_axes = [a for a in rep.axes if a != rep.time_axis]
    crit = ("upper end of the " + ci + " 95 % interval" if criterion == "upper"
            else "point estimate")
    table = Table(title=Text(
        f"shortest dtau with SER <= {target_ser:g} ({crit}): scene "
        f"{rep.run['scene_name']} / protocol {rep.run['protocol_name']}, "
        + "".join(f"{k} {v}, " for k, v in rep.settings.items())
        + f"run {rep.run['run_key'][:12]}"), title_justify="left")
    columns = [*group_axes, "dtau", "n", "SER [95 % CI]", "sym/tau", "bit/tau"]
    if t_react:
        columns.append("bit/s")
    columns += ["bit/T", "I", "C", "C/tau", "errors unflagged", "flagged right",
                "soft C bits/sym", "soft C/tau", "rate/soft C"]
    for name in columns:
        table.add_column(name, justify="right", no_wrap=True)
    notes = []
    for r in rep.rows:
        cells = [fmt(r.group[a], ".4g") for a in group_axes]
        if r.dtau is None:
            table.add_row(*cells, *["-"] * (len(columns) - len(cells)), style="yellow")
            notes.append(", ".join(f"{a} = {fmt(r.group[a], '.4g')}"
                                   for a in group_axes) + f": {r.note}")
            continue
        row = [*cells, fmt(r.dtau, "g"), str(r.symbols),
               f"{fmt(r.ser, '.2g')} [{fmt(r.ser_low, '.2g')}, "
               f"{fmt(r.ser_high, '.2g')}]",
               fmt(r.symbol_rate, ".3g"), fmt(r.bit_rate, ".3g")]
        if t_react:
            row.append(fmt(r.bit_rate_per_s, ".3g"))
        row += [fmt(r.bits_per_period, ".3g"), fmt(r.mutual_information, ".3g"),
                fmt(r.capacity, ".3g"), fmt(r.capacity_rate, ".3g"),
                fmt_share(r.unflagged_errors, r.unflagged_error_share),
                fmt_share(r.flagged_right, r.flagged_right_share),
                fmt_pm(r.soft_capacity, r.soft_capacity_std),
                fmt(r.soft_capacity_rate, ".3g"), fmt(r.rate_to_soft_capacity, ".3g")]
        table.add_row(*row)
    table.caption = ("bit/tau = log2(M)/slot, the slot counting each message's preamble "
                     "and tail slots; bit/T = bits per mean measured oscillation "
                     "period; I = mutual information and C = capacity (Blahut-Arimoto) of "
                     "the measured confusion matrix, bits per symbol; C/tau = C/slot; "
                     "errors unflagged = wrong decisions reported 'ok', flagged right = "
                     "flagged windows decided right ('-': not judged, the batch path or a "
                     "file before schema 5); soft C = capacity of sent level -> window "
                     "period, ± bootstrap std; rate/soft C = bit/tau over soft C/tau (a "
                     "sequence decoder can exceed 1)")
    table.caption_justify = "left"
    out = _wide()
    out.print(table)
    for note in notes:
        out.print(Text(note, style="yellow"))
    for p in plots:
        out.print(f"plot: wrote {p}")


# ----------------------------------------------------------------------- compare

@app.command("compare-protocols")
@reported
def compare_protocols(
    protocols: Annotated[list[str], typer.Argument(
        metavar="PROTOCOL[@DECODER]...",
        help="Protocols (names or TOML files), each optionally with its decoder, e.g. "
             "[bold]paper-ternary repeat3-ternary paper-ternary@calibrated[/bold].")],
    scene: SceneOpt = DEFAULT_SCENE,
    set_: SetOpt = None,
    symbols: Annotated[int, typer.Option(
        "--symbols", "-n", help="Channel symbols per protocol.")] = 300,
    batch: Annotated[int, typer.Option(
        "--batch", help="About this many channel symbols per message (whole "
                        "characters).")] = 60,
    decoder: DecoderOpt = "formula",
    seed: Annotated[int, typer.Option("--seed", help="Base seed.")] = 0,
    rtol: RtolOpt = 1e-5,
    ci: CIOpt = CIName.wilson,
    json_: JsonOpt = False,
) -> None:
    """Protocols side by side on one scene: channel SER, character error rate after decoding, time per character, information bit rate and goodput per tau.

    --set applies to the scene and, for protocol fields (e.g. [bold]--set dtau=100[/bold]), to every protocol.
    """
    from hgchan.analysis.sweep_compare import compare_protocol, parse_protocol_spec
    from hgchan.protocols import load_protocol
    from hgchan.scenes import load_scene

    check_decoder(decoder)
    scene_over, protocol_over = split_sets(set_)
    sc = load_scene(scene, scene_over)
    specs = [parse_protocol_spec(p, decoder) for p in protocols]
    loaded = [(load_protocol(name, protocol_over or None), dec) for name, dec in specs]
    rows = [compare_protocol(sc, pr, decoder=dec, symbols=symbols, batch=batch,
                             seed=seed, rtol=rtol, ci=ci.value) for pr, dec in loaded]

    def data() -> dict[str, Any]:
        return {"scene": sc.name, "Q": sc.coupling, "ci": ci.value,
                "rows": [r.to_dict() for r in rows]}

    emit(json_=json_, data=data, render=lambda: _print_comparison(sc, rows, ci.value))


def _print_comparison(sc: Any, rows: list[Any], ci: str) -> None:
    table = Table(title=Text(f"protocols on scene {sc.name} (Q = {sc.coupling:g}), "
                             f"{ci} 95 % intervals"), title_justify="left")
    for name in ("protocol", "decoder", "codec", "M", "slot", "sym/char", "SER",
                 "CER", "CER 95 % CI", "tau/char", "bit/char", "bit/tau",
                 "goodput bit/tau"):
        table.add_column(name, justify="left" if name in ("protocol", "decoder", "codec")
                         else "right", no_wrap=True)
    for r in rows:
        table.add_row(Text(r.protocol), r.decoder, Text(r.codec), str(r.radix),
                      fmt(r.dtau + r.guard, "g"), str(r.symbols_per_char),
                      f"{fmt(r.ser, '.3g')} ({r.symbol_errors}/{r.symbols})",
                      f"{fmt(r.cer, '.3g')} ({r.char_errors}/{r.chars})",
                      f"{fmt(r.cer_low, '.2g')}-{fmt(r.cer_high, '.2g')}",
                      fmt(r.tau_per_char, ".4g"), fmt(r.bits_per_char, ".3g"),
                      fmt(r.info_rate, ".3g"), fmt(r.goodput, ".3g"))
    _wide().print(table)
