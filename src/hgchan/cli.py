"""The ``hgchan`` command line: a thin typer app that parses, calls the library, renders.

Only the standard library, typer and rich are imported at module level, so ``hgchan --help``
starts fast; each command imports the stages it needs (numpy, numba kernels, matplotlib)
when it runs. Every command reports errors through :func:`_reported`: one line per error on
stderr and an exit code (2 bad input, 3 numerical failure, 130 interrupted), no traceback.
"""

from __future__ import annotations

import functools
import math
import os
import sys
from enum import Enum
from pathlib import Path
from typing import Annotated, Any, Callable, Optional, TypeVar

import typer
from rich.console import Console
from rich.table import Table
from rich.text import Text

F = TypeVar("F", bound=Callable[..., Any])

DEFAULT_SCENE = "paper-send-signal"  # = hgchan.scenes.DEFAULT_SCENE (not imported: startup)
DEFAULT_PROTOCOL = "paper-ternary"

app = typer.Typer(
    name="hgchan",
    rich_markup_mode="rich",
    context_settings={"help_option_names": ["-h", "--help"]},
    no_args_is_help=True,
)
scenes_app = typer.Typer(help="List and show the built-in scenes (physical parameters).",
                         no_args_is_help=True)
protocols_app = typer.Typer(help="List and show the built-in protocols (codec, levels, timing).",
                            no_args_is_help=True)
app.add_typer(scenes_app, name="scenes")
app.add_typer(protocols_app, name="protocols")


# --------------------------------------------------------------------------- output helpers

def _out() -> Console:
    return Console(highlight=False, soft_wrap=True)


def _err_console() -> Console:
    return Console(stderr=True, highlight=False, soft_wrap=True)


def _error_line(line: str) -> None:
    """One plain line on stderr (never wrapped: a line is one error)."""
    sys.stderr.write(line.rstrip("\n") + "\n")
    sys.stderr.flush()


def _validation_lines(exc: Any) -> list[str]:
    """``field: message (got value)`` for each error of a pydantic ``ValidationError``."""
    model = (getattr(exc, "title", "") or "").lower()
    lines = []
    for err in exc.errors():
        loc = ".".join(str(part) for part in err.get("loc", ()))
        field = ".".join(part for part in (model, loc) if part) or "input"
        msg = str(err.get("msg", "")).removeprefix("Value error, ")
        if loc and "input" in err:
            msg += f" (got {err['input']!r})"
        lines.append(f"{field}: {msg}")
    return lines


def _report(exc: BaseException) -> int:
    """Print ``exc`` as one line per error on stderr; the exit code it deserves."""
    from pydantic import ValidationError

    from hgchan.errors import HgchanError

    if isinstance(exc, ValidationError):
        for line in _validation_lines(exc):
            _error_line(line)
        return 2
    if isinstance(exc, HgchanError):
        _error_line(f"error: {exc}")
        return int(exc.exit_code)
    _error_line(f"error: internal error: {type(exc).__name__}: {exc} "
                "(a bug in hgchan; set HGCHAN_DEBUG=1 for the traceback)")
    return 1


def _reported(func: F) -> F:
    """Decorator of every command: errors become one-line messages and exit codes."""
    @functools.wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return func(*args, **kwargs)
        except KeyboardInterrupt:
            _error_line("interrupted")
            raise typer.Exit(130) from None
        except Exception as exc:
            if type(exc).__module__.split(".")[0] in ("typer", "click"):
                raise  # typer.Exit, usage errors: typer reports those itself
            if os.environ.get("HGCHAN_DEBUG"):
                raise
            raise typer.Exit(_report(exc)) from None
    return wrapper  # type: ignore[return-value]


def _fmt(x: Any, spec: str = ".4g") -> str:
    if x is None:
        return "-"
    try:
        x = float(x)
    except (TypeError, ValueError):
        return str(x)
    return "-" if not math.isfinite(x) else format(x, spec)


def _json_ready(obj: Any) -> Any:
    """Plain JSON values: nan/inf -> None, numpy scalars and arrays -> Python values."""
    if isinstance(obj, dict):
        return {str(k): _json_ready(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_json_ready(v) for v in obj]
    if hasattr(obj, "tolist") and not isinstance(obj, (str, bytes)):
        return _json_ready(obj.tolist())
    if isinstance(obj, bool) or obj is None or isinstance(obj, (int, str)):
        return obj
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    return str(obj)


def _print_json(data: dict[str, Any]) -> None:
    import json

    typer.echo(json.dumps(_json_ready(data), allow_nan=False))


def _warn(messages: list[str]) -> None:
    console = _err_console()
    for message in messages:
        console.print(Text(f"warning: {message}", style="yellow"))


# --------------------------------------------------------------------------- --set

def _split_sets(items: list[str] | None, *, protocol: bool = True
                ) -> tuple[dict[str, Any], dict[str, Any]]:
    """``key=value`` items -> (scene overrides, protocol overrides).

    A key that is a Scene field goes to the scene, else a Protocol field to the protocol
    (``scene.KEY`` / ``protocol.KEY`` say which explicitly: both have ``name``).
    """
    from hgchan._toml import parse_value
    from hgchan.errors import InputError
    from hgchan.scenes import Scene

    scene_keys = list(Scene.model_fields)
    protocol_keys = _protocol_keys() if protocol else []
    scene_over: dict[str, Any] = {}
    protocol_over: dict[str, Any] = {}
    for item in items or []:
        key, sep, raw = item.partition("=")
        key = key.strip()
        if not sep:
            raise InputError("set", item, "expected key=value")
        value = parse_value(raw.strip())
        target, _, bare = key.rpartition(".")
        if target == "scene" and bare in scene_keys:
            scene_over[bare] = value
        elif target == "protocol" and bare in protocol_keys:
            protocol_over[bare] = value
        elif not target and key in scene_keys:
            scene_over[key] = value
        elif not target and key in protocol_keys:
            protocol_over[key] = value
        elif not protocol and key.rpartition(".")[2] in _protocol_keys():
            raise InputError("set", item, f"{key!r} is a protocol field; this command "
                             f"takes scene fields only: {', '.join(scene_keys)}")
        else:
            known = f"scene fields: {', '.join(scene_keys)}"
            if protocol:
                known += f"; protocol fields: {', '.join(protocol_keys)}"
            raise InputError("set", item, f"unknown key {key!r}; {known}")
    return scene_over, protocol_over


def _protocol_keys() -> list[str]:
    from hgchan.protocols import Protocol

    return list(Protocol.model_fields)


# --------------------------------------------------------------------------- options

class DecoderName(str, Enum):
    formula = "formula"
    formula_volume = "formula-volume"
    formula_storage = "formula-storage"
    calibrated = "calibrated"


SceneOpt = Annotated[str, typer.Option(
    "--scene", "-s", metavar="NAME|FILE",
    help="Built-in scene name (see [bold]hgchan scenes list[/bold]) or a TOML file.")]
SetOpt = Annotated[Optional[list[str]], typer.Option(
    "--set", metavar="KEY=VALUE",
    help="Override a field, repeatable; VALUE is a TOML literal "
         "(e.g. [bold]--set Q=100 --set levels=\\[0,0.15,0.3][/bold]). "
         "Prefix [bold]scene.[/bold] or [bold]protocol.[/bold] to disambiguate.")]
RtolOpt = Annotated[Optional[float], typer.Option(
    "--rtol", help="Relative tolerance of the channel integrator (atol = rtol * 1e-3; "
                   "default: the model's, 1e-5).")]
CellsOpt = Annotated[Optional[int], typer.Option(
    "--cells", help="Full model only: cells per subdomain (gel 1, water, gel 2; default "
                    "24).")]
JsonOpt = Annotated[bool, typer.Option(
    "--json", help="Print one JSON object on stdout and nothing else.")]
PlotOpt = Annotated[Optional[Path], typer.Option(
    "--plot", metavar="FILE.png", help="Also save a figure (PNG) to this file.",
    dir_okay=False)]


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
        return options
    if cells is not None:
        options["cells"] = cells
    if plot and duration:
        options["snapshot_dt"] = duration / 200.0
    options["progress"] = _progress_callback()
    return options


def _progress_callback() -> Any:
    """A rich progress bar over simulated time; returns the channel's callback."""
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    state: dict[str, Any] = {}

    def callback(t: float, t_end: float) -> None:
        if "bar" not in state:
            bar = Progress(TextColumn("full model"), BarColumn(),
                           TextColumn("tau {task.completed:.0f}/{task.total:.0f}"),
                           TimeElapsedColumn(), console=_err_console(), transient=True)
            bar.start()
            state["bar"], state["task"] = bar, bar.add_task("sim", total=t_end)
        state["bar"].update(state["task"], completed=t)
        if t >= t_end:
            state["bar"].stop()

    return callback


def _version_callback(value: bool) -> None:
    if value:
        from hgchan import __version__

        typer.echo(f"hgchan {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[Optional[bool], typer.Option(
        "--version", help="Show the version and exit.", callback=_version_callback,
        is_eager=True)] = None,
) -> None:
    """Simulate a chemical communication channel between two oscillating BZ hydrogels.

    The sender gel (2) is squeezed to a strain E per symbol, which changes the period of the oscillation both gels share; the receiver (gel 1) measures the period and decodes the message. Start with [bold]hgchan send PRR[/bold].
    """


# --------------------------------------------------------------------------- send

@app.command()
@_reported
def send(
    text: Annotated[str, typer.Argument(metavar="TEXT", help="Message to send, e.g. PRR (letters and space "
                                             "for the paper's protocol).")],
    scene: SceneOpt = DEFAULT_SCENE,
    protocol: Annotated[str, typer.Option(
        "--protocol", "-p", metavar="NAME|FILE",
        help="Built-in protocol (see [bold]hgchan protocols list[/bold]) or a TOML file."
    )] = DEFAULT_PROTOCOL,
    set_: SetOpt = None,
    decoder: Annotated[DecoderName, typer.Option(
        "--decoder", "-d",
        help="formula: invert the paper's strong-coupling period; formula-volume: the "
             "volume-weighted formula; formula-storage: the container-wide rate of a gap "
             "that stores species (full model); calibrated: learn each level's period from a "
             "preamble sent first.")] = DecoderName.formula,
    model: Annotated[Optional[str], typer.Option(
        "--model", help="Channel model to force (default: the cheapest that represents "
                        "the scene).")] = None,
    rtol: RtolOpt = None,
    cells: CellsOpt = None,
    plot: PlotOpt = None,
    json_: JsonOpt = False,
) -> None:
    """Send TEXT through the channel and decode it from the receiver gel's period.

    Prints one row per symbol window (sent digit, strain level, measured period, strain estimate Ê, decoded digit) and a verdict line; warnings go to stderr.

    [bold]Exit code 0 even when symbols are decoded wrong[/bold]: errors are the measurement, not a failure. Exit 2 on bad input, 3 on a numerical failure of the channel.
    """
    from hgchan.link import send as send_text
    from hgchan.protocols import load_protocol
    from hgchan.scenes import load_scene

    scene_over, protocol_over = _split_sets(set_)
    sc = load_scene(scene, scene_over)
    pr = load_protocol(protocol, protocol_over)
    pr.encode(text)  # bad text fails here, before any simulation
    if plot is not None:
        from hgchan.plotting import check_path

        check_path(plot)
    n_slots = len(pr.encode(text)) + (len(pr.preamble_symbols)
                                      if decoder.value == "calibrated" else 0)
    options = _channel_options(rtol, sc, model, cells, n_slots * (pr.dtau + pr.guard),
                               plot is not None)
    tx = send_text(text, sc, pr, decoder=decoder.value, model=model, **options)
    _warn(tx.warnings)
    if plot is not None:
        from hgchan.plotting import plot_transmission

        plot_transmission(tx, plot)
    if json_:
        _print_json(tx.to_dict())
        if plot is not None:
            _err_console().print(f"plot: wrote {plot}")
        return
    console = _out()
    console.print(_transmission_table(tx))
    ok = tx.ok
    verdict = (f"{tx.text} -> {tx.decoded_text}  {tx.symbol_errors} of "
               f"{len(tx.sent_symbols)} symbol errors  (scene {sc.name}, "
               f"Q = {sc.coupling:g}, {tx.decoder} decoder, "
               f"channel {tx.timings.get('channel', float('nan')):.2g} s)")
    console.print(Text(verdict, style="bold green" if ok else "bold red"))
    if plot is not None:
        console.print(f"plot: wrote {plot}")


def _transmission_table(tx: Any) -> Table:
    table = Table(title=Text(f"{tx.text!r} through {tx.scene.name} / {tx.protocol.name}"),
                  title_justify="left")
    # window, sent digit, its level E, measured period, status, E-hat, decoded digit, ok
    for name, justify in (("win", "right"), ("sent", "right"), ("E", "right"),
                          ("period ± spread", "right"), ("status", "left"), ("Ê", "right"),
                          ("got", "right"), ("", "center")):
        table.add_column(name, justify=justify, no_wrap=True)
    n_pre = tx.schedule.preamble
    windows = tx.window_periods.windows
    for k in range(n_pre):
        wp = windows[k]
        sym = int(tx.schedule.symbols[k])
        table.add_row(f"pre {k}", str(sym), _fmt(tx.schedule.levels[k], ".3g"),
                      _period_cell(wp), wp.status, "", "", "", style="dim")
    for k, (sent, got) in enumerate(zip(tx.sent_symbols, tx.decoded.symbols)):
        wp = windows[n_pre + k]
        good = int(sent) == int(got)
        table.add_row(
            str(k), str(int(sent)), _fmt(tx.protocol.levels[int(sent)], ".3g"),
            _period_cell(wp), wp.status, _fmt(tx.decoded.strain[k], ".3f"),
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
@_reported
def simulate(
    scene: SceneOpt = DEFAULT_SCENE,
    set_: SetOpt = None,
    strain: Annotated[Optional[float], typer.Option(
        "--strain", "-E", help="Constant strain of the sender gel, in \\[0, 1) "
                               "(default: the scene's E).")] = None,
    duration: Annotated[float, typer.Option(
        "--duration", help="Simulated time, in tau (units of t_react).")] = 1000.0,
    settle: Annotated[Optional[float], typer.Option(
        "--settle", help="Leading time left out of the measurement, in tau "
                         "(default: a third of the duration).")] = None,
    model: Annotated[Optional[str], typer.Option(
        "--model", help="Channel model to force.")] = None,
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

    scene_over, _ = _split_sets(set_, protocol=False)
    sc = load_scene(scene, scene_over)
    if plot is not None:
        from hgchan.plotting import check_path

        check_path(plot)
    state = steady_state(sc, strain, duration, settle, model=model,
                         **_channel_options(rtol, sc, model, cells, duration, plot is not None))
    if plot is not None:
        from hgchan.plotting import plot_steady

        plot_steady(state, plot)
    if json_:
        _print_json(state.to_dict())
        if plot is not None:
            _err_console().print(f"plot: wrote {plot}")
        return
    console = _out()
    table = Table(title=Text(f"steady state: scene {sc.name}, Q = {sc.coupling:g}, "
                             f"E = {state.strain:g}, tau {state.settle:g}..{state.duration:g}"),
                  title_justify="left")
    for name in ("signal", "period", "spread", "periods"):
        table.add_column(name, justify="left" if name == "signal" else "right")
    for label, sp in (("gel 1 (receiver) Y1", state.gel1), ("gel 2 (sender) Y2", state.gel2),
                      ("gel 1 width a1", state.width1)):
        table.add_row(label, _fmt(sp.mean, ".4f"), _fmt(sp.spread, ".2g"), str(sp.count))
    console.print(table)
    lock = "locked" if state.locked else "not locked"
    console.print(Text(f"{lock}: T1/T2 = {_fmt(state.ratio, '.6f')}",
                       style="green" if state.locked else "yellow"))
    ref = state.gel1.mean
    for label, value in (("strong coupling, paper weighting", state.formula_paper),
                         ("strong coupling, volume weighting", state.formula_volume),
                         ("single oscillator (1+B)^2/(4A^2)", state.single_oscillator)):
        rel = (f"  ({100 * (value / ref - 1):+.1f} % vs gel 1)"
               if math.isfinite(value) and math.isfinite(ref) else "")
        console.print(f"{label}: {_fmt(value, '.4f')}{rel}")
    if plot is not None:
        console.print(f"plot: wrote {plot}")


# --------------------------------------------------------------------------- compare

@app.command()
@_reported
def compare(
    scene: SceneOpt = "paper-fig2",
    set_: SetOpt = None,
    strain: Annotated[Optional[float], typer.Option(
        "--strain", "-E", help="Constant strain of the sender gel (default: the scene's E).")
    ] = None,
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

    scene_over, _ = _split_sets(set_, protocol=False)
    sc = load_scene(scene, scene_over)
    if plot is not None:
        from hgchan.plotting import check_path

        check_path(plot)
    result = compare_models(sc, duration=duration, strain=strain, Q=q, storage=storage,
                            cells=cells, progress=_progress_callback())
    data = result.to_dict()
    if fit and math.isfinite(result.full_period):
        f = fit_reduced(sc, result.full_period, strain=result.strain, storage=storage,
                        full_trace=result.full)
        data["fit"] = {"Q": f.Q, "message": f.Q_message, "rate_scale": f.rate_scale,
                       "reduced_period_at_scene_Q": f.period_at_Q,
                       "phase_lag_periods": f.phase_lag if math.isfinite(f.phase_lag)
                       else None}
    if plot is not None:
        from hgchan.plotting import plot_comparison

        plot_comparison(result, plot)
    if json_:
        _print_json(data)
        return
    console = _out()
    console.print(f"scene {sc.name}, E = {result.strain:g}: full period "
                  f"{_fmt(result.full_period, '.4f')}, reduced period "
                  f"{_fmt(result.reduced_period, '.4f')} (ratio "
                  f"{_fmt(result.period_ratio, '.4f')}; Q = {result.Q_used:g}, storage "
                  f"{'on' if storage else 'off'})")
    for note in result.notes:
        console.print(f"  {note}")
    if "fit" in data:
        fd = data["fit"]
        console.print(f"  fit: {fd['message']}; rate multiplier {fd['rate_scale']:.4g} "
                      "matches the period exactly at the scene's Q")
        if fd["phase_lag_periods"] is not None:
            console.print(f"  with that rate, reduced Y2 lags the full Y(x = ell) by "
                          f"{fd['phase_lag_periods']:+.3f} periods")
    if plot is not None:
        console.print(f"plot: wrote {plot}")


# --------------------------------------------------------------------------- scenes

NameArg = Annotated[str, typer.Argument(metavar="NAME|FILE",
                                        help="Built-in name or a TOML file.")]


@scenes_app.command("list")
@_reported
def scenes_list() -> None:
    """Table of the built-in scenes."""
    from hgchan.scenes import list_scenes

    table = Table(title="scenes", title_justify="left")
    for name in ("name", "description", "Q used", "B", "Phi_inf", "m"):
        table.add_column(name, justify="left" if name in ("name", "description") else "right",
                         no_wrap=name != "description", overflow="fold")
    for s in list_scenes():
        table.add_row(Text(s.name), Text(s.description), _fmt(s.coupling, "g"), _fmt(s.B, "g"),
                      _fmt(s.Phi_inf, "g"), "inf" if math.isinf(s.m) else _fmt(s.m, "g"))
    _out().print(table)


@scenes_app.command("show")
@_reported
def scenes_show(name: NameArg) -> None:
    """Print a scene as TOML (copy it, edit it, pass it with --scene FILE.toml)."""
    from hgchan.scenes import load_scene, scene_to_toml

    text = scene_to_toml(load_scene(name))
    typer.echo(text, nl=not text.endswith("\n"))


# --------------------------------------------------------------------------- protocols

@protocols_app.command("list")
@_reported
def protocols_list() -> None:
    """Table of the built-in protocols."""
    from hgchan.protocols import list_protocols

    protocols = list_protocols()
    table = Table(title="protocols", title_justify="left")
    for name in ("name", "description", "codec", "M", "levels", "dtau", "guard"):
        table.add_column(name, justify="left" if name in ("name", "description", "codec",
                                                          "levels") else "right",
                         no_wrap=name not in ("description", "levels"), overflow="fold")
    for p in protocols:
        table.add_row(Text(p.name), Text(p.description), Text(p.codec), str(p.radix),
                      ", ".join(f"{e:g}" for e in p.levels), _fmt(p.dtau, "g"),
                      _fmt(p.guard, "g"))
    _out().print(table)


@protocols_app.command("show")
@_reported
def protocols_show(name: NameArg) -> None:
    """Print a protocol as TOML (copy it, edit it, pass it with --protocol FILE.toml)."""
    from hgchan.protocols import load_protocol, protocol_to_toml

    text = protocol_to_toml(load_protocol(name))
    typer.echo(text, nl=not text.endswith("\n"))


def main() -> None:
    """Entry point of the ``hgchan`` console script."""
    app(prog_name="hgchan")


if __name__ == "__main__":
    main()


# --------------------------------------------------------------------------- more commands
# Analyses register their commands here, each from its own module (``register(app)``).
from hgchan import cli_accuracy, cli_analyze, cli_sweep  # noqa: E402

cli_sweep.register(app)
cli_analyze.register(app)
cli_accuracy.register(app)
