"""``hgchan send``, ``simulate`` and ``compare``: one transmission, one steady state, one
model comparison. The library behind them: :mod:`hgchan.link`,
:mod:`hgchan.analysis.steady` and :mod:`hgchan.analysis.compare`.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Any, Optional

import typer
from rich.table import Table
from rich.text import Text

from hgchan.cli.common import (DEFAULT_PROTOCOL, DEFAULT_SCENE, CellsOpt, DecoderOpt,
                               JsonOpt, MessageOpt, ModelOpt, PlotOpt, ProtocolOpt,
                               ReceiverOpt, RtolOpt, SyncOpt,
                               SceneOpt, SetOpt, TextArg, check_decoder, check_plot, console,
                               emit, fmt, message_text, progress_callback, reported,
                               scene_for_model, split_sets, warn)

app = typer.Typer()

EyeOpt = Annotated[Optional[Path], typer.Option(
    "--eye", metavar="FILE.png", dir_okay=False,
    help="Also save the period eye diagram: the period between successive crossings "
         "against the time within the symbol, over all symbols, coloured by the symbol "
         "sent, with the decision thresholds.")]
DecisionsOpt = Annotated[Optional[Path], typer.Option(
    "--decisions", metavar="FILE.png", dir_okay=False,
    help="Also save the decision regions: histograms of the strain estimate per sent "
         "symbol, with the thresholds.")]

StrainOpt = Annotated[Optional[float], typer.Option(
    "--strain", "-E", help="Constant strain of the sender gel, in \\[0, 1) "
                           "(default: the scene's E).")]


def _channel_options(rtol: float | None, scene: Any = None, model: str | None = None,
                     cells: int | None = None, duration: float | None = None,
                     plot: bool = False) -> dict[str, Any]:
    """Options for the channel the engine will pick: tolerances for any model; grid,
    snapshots for plots and a progress bar (simulated time, on stderr) for the full one."""
    options: dict[str, Any] = {}
    if rtol is not None:
        options.update(rtol=rtol, atol=rtol * 1e-3)
    if scene is None:
        return options
    from hgchan.channel.full import FullChannel

    full = model == "full" or (model is None and FullChannel.supports(scene) is None)
    if not full:
        if cells is not None:
            from hgchan.errors import InputError

            raise InputError("cells", cells, "sets the grid of the full model only; this "
                                             "scene runs on the reduced model")
        options["progress"] = progress_callback("reduced model")  # long runs: a bar
        return options
    if cells is not None:
        options["cells"] = cells
    if plot and duration:
        options["snapshot_dt"] = duration / 200.0
    options["progress"] = progress_callback()
    return options


# --------------------------------------------------------------------------- send

@app.command()
@reported
def send(
    text: TextArg = None,
    message: MessageOpt = None,
    scene: SceneOpt = DEFAULT_SCENE,
    protocol: ProtocolOpt = DEFAULT_PROTOCOL,
    set_: SetOpt = None,
    decoder: DecoderOpt = "formula",
    receiver: ReceiverOpt = "zero-crossing",
    sync: SyncOpt = "known",
    model: ModelOpt = None,
    rtol: RtolOpt = None,
    cells: CellsOpt = None,
    plot: PlotOpt = None,
    eye: EyeOpt = None,
    decisions: DecisionsOpt = None,
    json_: JsonOpt = False,
) -> None:
    """Send TEXT through the channel and decode it from the receiver gel's period.

    Prints one row per symbol window (sent digit, strain level, measured period, strain estimate Ê, decoded digit) and a verdict line; warnings go to stderr. [bold]--plot[/bold] draws strain, widths, the receiver gel's instantaneous frequency and periods; [bold]--eye[/bold] and [bold]--decisions[/bold] the period eye diagram and the decision regions. Give the text as TEXT or as [bold]--message NAME|FILE[/bold] (a built-in message or a text file), not both.

    [bold]Exit code 0 even when symbols are decoded wrong[/bold]: errors are the measurement, not a failure. Exit 2 on bad input, 3 on a numerical failure of the channel.
    """
    from hgchan.api import send as send_text
    from hgchan.protocols import load_protocol
    from hgchan.scenes import load_scene

    from hgchan.decoder import make_decoder
    from hgchan.receiver import make_receiver

    text = message_text(text, message)
    check_decoder(decoder)
    make_receiver(receiver)  # an unknown name fails here, before any simulation
    scene_over, protocol_over = split_sets(set_)
    sc = scene_for_model(load_scene(scene, scene_over), model, cells)
    pr = load_protocol(protocol, protocol_over)
    pr.encode(text)  # bad text fails here, before any simulation
    for path in (plot, eye, decisions):
        check_plot(path)
    dec = make_decoder(decoder, sc, pr)
    if sync not in ("known", "preamble"):
        from hgchan.errors import InputError

        raise InputError("sync", sync, "must be one of known, preamble")
    n_slots = len(pr.encode(text)) + (len(dec.preamble_symbols())
                                      if dec.needs_preamble or sync == "preamble" else 0)
    options = _channel_options(rtol, sc, model, cells, n_slots * (pr.dtau + pr.guard),
                               plot is not None)
    tx = send_text(text, sc, pr, decoder=decoder, receiver=receiver, model=model, sync=sync,
                   channel_options=options)
    warn(tx.warnings)

    def render() -> None:
        from hgchan.link import coupling_used

        out = console()
        out.print(_transmission_table(tx))
        verdict = (f"{tx.text} -> {tx.decoded_text}  {tx.symbol_errors} of "
                   f"{len(tx.sent_symbols)} symbol errors  (scene {sc.name}, "
                   f"{coupling_used(sc, tx.trace.model)[2]}, {tx.decoder} decoder, {tx.receiver} receiver, "
                   f"{tx.trace.model} model, "
                   f"channel {tx.timings.get('channel', float('nan')):.2g} s)")
        out.print(Text(verdict, style="bold green" if tx.ok else "bold red"))

    def draw(path: Any) -> None:
        from hgchan.plotting import plot_transmission

        plot_transmission(tx, path)

    def draw_eye(path: Any) -> None:
        from hgchan.plotting import plot_eye

        plot_eye(tx, path)

    def draw_decisions(path: Any) -> None:
        from hgchan.plotting import plot_decisions

        plot_decisions(tx, path)

    emit(json_=json_, data=tx.to_dict, render=render, plot=plot, draw=draw,
         more=[(eye, draw_eye), (decisions, draw_decisions)])


def _transmission_table(tx: Any) -> Table:
    table = Table(title=Text(f"{tx.text!r} through {tx.scene.name} / {tx.protocol.name}"),
                  title_justify="left")
    # window, sent digit, its level E, measured period, status, E-hat, decoded digit, ok
    for name, justify in (("win", "right"), ("sent", "right"), ("E", "right"),
                          ("period ± spread", "right"), ("status", "left"), ("Ê", "right"),
                          ("conf", "right"), ("got", "right"), ("", "center")):
        table.add_column(name, justify=justify, no_wrap=True)
    n_pre = tx.schedule.preamble
    windows = tx.window_periods.windows
    for k in range(n_pre):
        wp = windows[k]
        sym = int(tx.schedule.symbols[k])
        table.add_row(f"pre {k}", str(sym), fmt(tx.schedule.levels[k], ".3g"),
                      _period_cell(wp), wp.status, "", "", "", "", style="dim")
    for k, (sent, got) in enumerate(zip(tx.sent_symbols, tx.decoded.symbols)):
        wp = windows[n_pre + k]
        good = int(sent) == int(got)
        table.add_row(
            str(k), str(int(sent)), fmt(tx.protocol.levels[int(sent)], ".3g"),
            _period_cell(wp), wp.status, fmt(tx.decoded.strain[k], ".3f"),
            fmt(None if tx.decoded.confidence is None else tx.decoded.confidence[k], ".2f"),
            "?" if int(got) < 0 else str(int(got)),
            Text("✓", style="green") if good else Text("✗", style="red"))
    return table


def _period_cell(wp: Any) -> str:
    if not math.isfinite(wp.period):
        return "-"
    if not math.isfinite(wp.spread):
        return f"{wp.period:.2f}"
    return f"{wp.period:.2f} ± {wp.spread:.2g}"


# --------------------------------------------------------------------------- simulate

@app.command()
@reported
def simulate(
    scene: SceneOpt = DEFAULT_SCENE,
    set_: SetOpt = None,
    strain: StrainOpt = None,
    duration: Annotated[float, typer.Option(
        "--duration", help="Simulated time, in tau (units of t_react).")] = 1000.0,
    settle: Annotated[Optional[float], typer.Option(
        "--settle", help="Leading time left out of the measurement, in tau "
                         "(default: a third of the duration).")] = None,
    model: ModelOpt = None,
    rtol: RtolOpt = None,
    cells: CellsOpt = None,
    plot: PlotOpt = None,
    json_: JsonOpt = False,
) -> None:
    """Hold the sender gel at one strain and measure both gels' steady periods.

    Reports each gel's period (from its Y time series; gel 1's width period too), whether the gels are locked (same count of oscillations, |T1/T2 - 1| < 1e-3), and the strong-coupling and single-oscillator formula periods beside them.
    """
    from hgchan.analysis.steady import steady_state
    from hgchan.scenes import load_scene

    scene_over, _ = split_sets(set_, protocol=False)
    sc = scene_for_model(load_scene(scene, scene_over), model, cells)
    check_plot(plot)
    state = steady_state(sc, strain, duration, settle, model=model,
                         **_channel_options(rtol, sc, model, cells, duration, plot is not None))

    def render() -> None:
        from hgchan.link import coupling_used

        out = console()
        coupling = coupling_used(sc, state.trace.model)[2]
        table = Table(title=Text(f"steady state: scene {sc.name}, {state.trace.model} model, "
                                 f"{coupling}, "
                                 f"E = {state.strain:g}, tau {state.settle:g}.."
                                 f"{state.duration:g}"), title_justify="left")
        for name in ("signal", "period", "spread", "periods"):
            table.add_column(name, justify="left" if name == "signal" else "right")
        for label, sp in (("gel 1 (receiver) Y1", state.gel1),
                          ("gel 2 (sender) Y2", state.gel2), ("gel 1 width a1", state.width1)):
            table.add_row(label, fmt(sp.mean, ".4f"), fmt(sp.spread, ".2g"), str(sp.count))
        out.print(table)
        lock = "locked" if state.locked else "not locked"
        out.print(Text(f"{lock}: T1/T2 = {fmt(state.ratio, '.6f')}",
                       style="green" if state.locked else "yellow"))
        ref = state.gel1.mean
        formulas = [("strong coupling, paper weighting", state.formula_paper),
                    ("strong coupling, volume weighting", state.formula_volume)]
        if state.trace.model == "full":  # its water gap stores species (docs/design.md §5.7)
            formulas.append(("strong coupling, storage weighting (the full model's)",
                             state.formula_storage))
        formulas.append(("single oscillator (1+B)^2/(4A^2)", state.single_oscillator))
        for label, value in formulas:
            rel = (f"  ({100 * (value / ref - 1):+.1f} % vs gel 1)"
                   if math.isfinite(value) and math.isfinite(ref) else "")
            out.print(f"{label}: {fmt(value, '.4f')}{rel}")

    def draw(path: Any) -> None:
        from hgchan.plotting import plot_steady

        plot_steady(state, path)

    emit(json_=json_, data=state.to_dict, render=render, plot=plot, draw=draw)


# --------------------------------------------------------------------------- compare

@app.command()
@reported
def compare(
    scene: SceneOpt = "paper-fig2",
    set_: SetOpt = None,
    strain: StrainOpt = None,
    duration: Annotated[float, typer.Option("--duration", help="Simulated time, tau.")
                        ] = 600.0,
    q: Annotated[Optional[float], typer.Option(
        "--q", help="Q of the reduced model (default: the scene's coupling; the paper uses "
                    "40 for its comparison figure).")] = None,
    storage: Annotated[bool, typer.Option(
        "--storage/--no-storage", help="Lump the gap's storage onto the gels in the "
                                       "reduced model.")] = False,
    fit: Annotated[bool, typer.Option(
        "--fit", help="Also fit the reduced model's Q and rate to the full period.")] = False,
    cells: CellsOpt = None,
    plot: PlotOpt = None,
    json_: JsonOpt = False,
) -> None:
    """Full model against the reduced one on a scene (the paper's compare_full_model figure).

    Runs the scene's physical groups through the full model (resolved gels, poroelastic
    swelling, diffusive water) and the reduced model, reports both periods, and with
    [bold]--plot[/bold] overlays Y at x = ell (full) with Y2 (reduced).
    """
    from hgchan.analysis.compare import compare_models, fit_reduced
    from hgchan.scenes import load_scene

    scene_over, _ = split_sets(set_, protocol=False)
    sc = load_scene(scene, scene_over)
    check_plot(plot)
    result = compare_models(sc, duration=duration, strain=strain, Q=q, storage=storage,
                            cells=cells, progress=progress_callback())
    data = result.to_dict()
    if fit and math.isfinite(result.full_period):
        f = fit_reduced(sc, result.full_period, strain=result.strain, storage=storage,
                        full_trace=result.full)
        data["fit"] = {"Q": f.Q, "message": f.Q_message, "rate_scale": f.rate_scale,
                       "reduced_period_at_scene_Q": f.period_at_Q,
                       "phase_lag_periods": f.phase_lag if math.isfinite(f.phase_lag)
                       else None}

    def render() -> None:
        out = console()
        out.print(f"scene {sc.name}, E = {result.strain:g}: full period "
                  f"{fmt(result.full_period, '.4f')}, reduced period "
                  f"{fmt(result.reduced_period, '.4f')} (ratio "
                  f"{fmt(result.period_ratio, '.4f')}; Q = {result.Q_used:g}, storage "
                  f"{'on' if storage else 'off'})")
        for note in result.notes:
            out.print(f"  {note}")
        if "fit" in data:
            fd = data["fit"]
            out.print(f"  fit: {fd['message']}; rate multiplier {fd['rate_scale']:.4g} "
                      "matches the period exactly at the scene's Q")
            if fd["phase_lag_periods"] is not None:
                out.print(f"  with that rate, reduced Y2 lags the full Y(x = ell) by "
                          f"{fd['phase_lag_periods']:+.3f} periods")

    def draw(path: Any) -> None:
        from hgchan.plotting import plot_comparison

        plot_comparison(result, path)

    emit(json_=json_, data=lambda: data, render=render, plot=plot, draw=draw)
