"""What every ``hgchan`` command shares: consoles, error reporting, output, options.

The command modules (:mod:`~hgchan.cli.send`, :mod:`~hgchan.cli.catalog`,
:mod:`~hgchan.cli.sweep`, :mod:`~hgchan.cli.analyze`, :mod:`~hgchan.cli.accuracy`) import
from here and nowhere else in the CLI; :mod:`hgchan.cli` imports them. Only the standard
library, typer and rich are imported at module level, so ``hgchan --help`` stays
fast: a command imports the stages it needs (numpy, numba kernels, matplotlib) when it runs.

Errors are reported by :func:`reported` (around every command) and :class:`HgchanGroup`
(the root command): one line per error on stderr and an exit code, no traceback:

=====  ======================================================================
code   meaning
=====  ======================================================================
2      bad input: an :class:`~hgchan.errors.InputError`, a pydantic validation
       error, or a usage error (unknown option, bad option value, missing TEXT)
3      numerical failure of a simulation (:class:`~hgchan.errors.NumericalError`)
130    interrupted (Ctrl-C)
=====  ======================================================================
"""

from __future__ import annotations

import functools
import math
import os
import sys
from pathlib import Path
from typing import Annotated, Any, Callable, Optional, Sequence, TypeVar

import typer
from rich.console import Console
from rich.text import Text
from typer.core import TyperGroup

F = TypeVar("F", bound=Callable[..., Any])

DEFAULT_SCENE = "paper-send-signal"  # = hgchan.scenes.DEFAULT_SCENE (not imported: startup)
DEFAULT_PROTOCOL = "paper-ternary"
DEFAULT_MESSAGE = "PRR"



# --------------------------------------------------------------------------- consoles

def console(*, stderr: bool = False, min_width: int | None = None,
            soft_wrap: bool = True) -> Console:
    """The one console factory: stdout (or stderr), no highlighting.

    Args:
        stderr: write to stderr (warnings, progress, "plot: wrote").
        min_width: when the output is not a terminal (a pipe, a file), at least this many
            columns, so that wide tables are not folded.
        soft_wrap: let long lines run on instead of wrapping them.
    """
    out = Console(stderr=stderr, highlight=False, soft_wrap=soft_wrap)
    if min_width is not None and not out.is_terminal:
        out = Console(stderr=stderr, highlight=False, soft_wrap=soft_wrap,
                      width=max(out.width, min_width))
    return out


def error_line(line: str) -> None:
    """One plain line on stderr (never wrapped: a line is one error)."""
    sys.stderr.write(" ".join(line.split("\n")).rstrip() + "\n")
    sys.stderr.flush()


def warn(messages: Sequence[str]) -> None:
    """Each message as a ``warning: ...`` line on stderr."""
    err = console(stderr=True)
    for message in messages:
        err.print(Text(f"warning: {message}", style="yellow"))


# --------------------------------------------------------------------------- errors

def _validation_lines(exc: Any) -> list[str]:
    """``field: message (got value)`` for each error of a pydantic ``ValidationError``
    (:func:`hgchan.errors.validation_lines`, the lines of an ``InvalidFields`` too)."""
    from hgchan.errors import validation_lines

    return validation_lines(exc)


def _report(exc: BaseException) -> int:
    """Print ``exc`` as one line per error on stderr; the exit code it deserves."""
    from pydantic import ValidationError

    from hgchan.errors import HgchanError, InvalidFields

    if isinstance(exc, (ValidationError, InvalidFields)):
        lines = exc.lines if isinstance(exc, InvalidFields) else _validation_lines(exc)
        for line in lines:
            error_line(f"error: {line}")
        return 2
    if isinstance(exc, HgchanError):
        error_line(f"error: {exc}")
        return int(exc.exit_code)
    error_line(f"error: internal error: {type(exc).__name__}: {exc} "
               "(a bug in hgchan; set HGCHAN_DEBUG=1 for the traceback)")
    return 1


def reported(func: F) -> F:
    """Decorator of every command: errors become one-line messages and exit codes."""
    @functools.wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        from hgchan import signals

        signals.progress(f"in {func.__name__.replace('_', '-')}, before its first result")
        try:
            return func(*args, **kwargs)
        except BaseException as exc:
            # hgchan.errors.Interrupted says how far it got; an error raised while a stop
            # signal was handled (an import it broke: signals.interrupt_behind) is that signal
            interrupt = signals.interrupt_behind(exc)
            if interrupt is not None:
                signals.hold()
                error_line(signals.stopped_line(interrupt))
                raise typer.Exit(signals.code_of(interrupt)) from None
            if not isinstance(exc, Exception):
                raise
            if type(exc).__module__.split(".")[0] in ("typer", "click"):
                raise  # typer.Exit, usage errors: HgchanGroup reports those
            if os.environ.get("HGCHAN_DEBUG"):
                raise
            raise typer.Exit(_report(exc)) from None
    return wrapper  # type: ignore[return-value]


#: click's UsageError as typer runs it (recent typer vendors its own click as typer._click)
UsageError: type[Exception] = next(c for c in typer.BadParameter.__mro__
                                   if c.__name__ == "UsageError")


def _is(exc: BaseException, name: str) -> bool:
    """Whether ``exc`` is an instance of the click exception class called ``name``."""
    return any(c.__name__ == name for c in type(exc).__mro__)


def _raw_value(args: Sequence[str], param: Any) -> str | None:
    """The command-line token given to option ``param`` (``--opt VALUE`` or ``--opt=VALUE``)."""
    if getattr(param, "param_type_name", "") != "option":
        return None
    names = [*param.opts, *param.secondary_opts]
    for k, token in reversed(list(enumerate(args))):  # click keeps the last one given
        for name in names:
            if token.startswith(name + "="):
                return token[len(name) + 1:]
            if token == name and k + 1 < len(args):
                return args[k + 1]
    return None


def usage_line(exc: Any, args: Sequence[str] = ()) -> str:
    """A click/typer usage error as one line: the option, what is wrong, the value.

    >>> usage_line(typer.BadParameter("not a number", param_hint="'--strain'"))
    "error: Invalid value for '--strain': not a number"
    """
    param = getattr(exc, "param", None)
    if _is(exc, "BadParameter") and not _is(exc, "MissingParameter") and param is not None:
        name = (param.opts[0] if getattr(param, "param_type_name", "") == "option"
                else param.human_readable_name)
        message = str(exc.message).removeprefix("Value error, ")  # pydantic's wording
        line = f"{name}: {message}".removesuffix(".")
        value = _raw_value(args, param)
        if value is not None and repr(value) not in line:
            line += f" (got {value!r})"
    else:
        line = exc.format_message().removesuffix(".")
    where = exc.ctx.command_path if getattr(exc, "ctx", None) is not None else ""
    hint = f"; see '{where} --help'" if where else ""
    return f"error: {line}{hint}"


class HgchanGroup(TyperGroup):
    """The root command: typer/click usage errors as one plain line on stderr, exit 2.

    ``--help``, ``--version`` and ``typer.Exit(code)`` keep their exit codes; with no
    command at all the help is shown (exit 2), as typer does.
    """

    def main(self, args: Sequence[str] | None = None, prog_name: str | None = None,
             complete_var: str | None = None, standalone_mode: bool = True,
             **extra: Any) -> Any:
        argv = list(sys.argv[1:] if args is None else args)
        if not standalone_mode:
            return super().main(argv, prog_name, complete_var, standalone_mode=False,
                                **extra)
        try:
            rv = super().main(argv, prog_name, complete_var, standalone_mode=False, **extra)
        except UsageError as exc:
            if _is(exc, "NoArgsIsHelpError"):
                exc.show()  # type: ignore[attr-defined]  # the help: nothing else was asked
                sys.exit(exc.exit_code)  # type: ignore[attr-defined]
            error_line(usage_line(exc, argv))
            sys.exit(2)
        except typer.Abort as exc:  # a Ctrl-C outside a command's own handler
            from hgchan import signals

            signals.hold()
            cause = exc.__cause__ if isinstance(exc.__cause__, KeyboardInterrupt) else exc
            error_line(signals.stopped_line(cause))
            sys.exit(signals.code_of(cause))
        from hgchan import signals

        if signals.last() is not None and not signals.held():
            # typer turns a Ctrl-C outside a command's body (parsing, option callbacks)
            # into a silent exit 130: say it, with the signal's own code
            signals.hold()
            error_line(signals.stopped_line(KeyboardInterrupt()))
            sys.exit(signals.code_of(KeyboardInterrupt()))
        sys.exit(rv if isinstance(rv, int) else 0)


# --------------------------------------------------------------------------- output

def fmt(x: Any, spec: str = ".4g") -> str:
    """A number for a table cell: ``-`` for None, nan and inf.

    >>> fmt(3.14159), fmt(None), fmt(float("nan")), fmt(2, "g"), fmt("text")
    ('3.142', '-', '-', '2', 'text')
    """
    if x is None:
        return "-"
    try:
        x = float(x)
    except (TypeError, ValueError):
        return str(x)
    return "-" if not math.isfinite(x) else format(x, spec)


def fmt_share(count: Any, share: Any) -> str:
    """A count with its share in per cent, ``-`` where either is unknown.

    >>> fmt_share(3, 0.25), fmt_share(0, None), fmt_share(None, None)
    ('3 (25 %)', '0 (-)', '-')
    """
    if count is None:
        return "-"
    return f"{count} ({fmt(None if share is None else 100 * share, '.0f')}" + (
        " %)" if share is not None else ")")


def fmt_pm(value: Any, std: Any, spec: str = ".3f") -> str:
    """``value±std`` (``-`` for an unknown value; the std to one significant digit).

    >>> fmt_pm(1.2345, 0.03), fmt_pm(None, None)
    ('1.234±0.03', '-')
    """
    return "-" if fmt(value) == "-" else f"{fmt(value, spec)}±{fmt(std, '.1g')}"


def json_ready(obj: Any) -> Any:
    """Plain JSON values: nan/inf -> None, numpy scalars and arrays -> Python values.

    >>> json_ready({"a": (1, float("inf")), 2: [float("nan"), "x", None]})
    {'a': [1, None], '2': [None, 'x', None]}
    """
    if isinstance(obj, dict):
        return {str(k): json_ready(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_ready(v) for v in obj]
    if hasattr(obj, "tolist") and not isinstance(obj, (str, bytes)):
        return json_ready(obj.tolist())
    if isinstance(obj, bool) or obj is None or isinstance(obj, (int, str)):
        return obj
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    return str(obj)


def print_json(data: dict[str, Any]) -> None:
    """``data`` as one line of strict JSON (no NaN, no Infinity) on stdout."""
    import json

    typer.echo(json.dumps(json_ready(data), allow_nan=False))


def check_plot(plot: Path | None) -> None:
    """Refuse a bad ``--plot`` path before anything runs (InputError on ``plot``)."""
    if plot is not None:
        from hgchan.plotting import check_path

        check_path(plot)


def emit(*, json_: bool, data: Callable[[], dict[str, Any]], render: Callable[[], None],
         plot: Path | None = None, draw: Callable[[Path], Any] | None = None,
         more: Sequence[tuple[Path | None, Callable[[Path], Any]]] = ()) -> None:
    """The ``--plot``/``--json`` ending of a command.

    Draws the figure to ``plot`` (with ``draw``) and each further ``(path, draw)`` of
    ``more`` whose path is given, then prints either ``data()`` as JSON (the only thing on
    stdout; "plot: wrote" goes to stderr) or the human-readable view (``render()``, then
    "plot: wrote" on stdout).
    """
    figures = [(p, d) for p, d in ((plot, draw), *more) if p is not None and d is not None]
    for path, drawer in figures:
        drawer(path)
    if json_:
        print_json(data())
        for path, _ in figures:
            console(stderr=True).print(f"plot: wrote {path}")
        return
    render()
    for path, _ in figures:
        console().print(f"plot: wrote {path}")


def progress_callback(label: str = "full model") -> Callable[[float, float], None]:
    """A rich progress bar over simulated time on stderr, with the time elapsed and the
    time left at the rate so far; returns the channel's callback.

    The bar is live only where stderr is a terminal: elsewhere (a pipe, a file, a test's
    capture) nothing is drawn, and nothing is written either, so that a clean run leaves
    stderr empty (rich's transient bar ends with a lone newline on a non-terminal).
    """
    from rich.progress import (BarColumn, Progress, TextColumn, TimeElapsedColumn,
                               TimeRemainingColumn)

    state: dict[str, Any] = {}

    def callback(t: float, t_end: float) -> None:
        if "bar" not in state:
            if t >= t_end:
                return  # done before the first report: a short run shows no bar
            err = state.setdefault("console", console(stderr=True))
            if not err.is_terminal:
                return  # no live display there: see the docstring
            bar = Progress(TextColumn(label), BarColumn(),
                           TextColumn("tau {task.completed:.0f}/{task.total:.0f}"),
                           TimeElapsedColumn(), TextColumn("left"), TimeRemainingColumn(),
                           console=err, transient=True)
            bar.start()
            state["bar"], state["task"] = bar, bar.add_task("sim", total=t_end)
        state["bar"].update(state["task"], completed=t)
        if t >= t_end:
            state["bar"].stop()

    return callback


# --------------------------------------------------------------------------- inputs

def split_sets(items: list[str] | None, *, protocol: bool = True, network: bool = False
               ) -> tuple[dict[str, Any], dict[str, Any]]:
    """``key=value`` items -> (scene overrides, protocol overrides).

    A key that is a Scene field goes to the scene, else a Protocol field to the protocol
    (``scene.KEY`` / ``protocol.KEY`` say which explicitly: both have ``name``). With
    ``network``, a network scene's own keys go to the scene too
    (:func:`hgchan.network.scene.is_change_key`: ``topology``, ``reference_gap``,
    ``gels[1].position``, ``edges[0].Q``, ``pool.G``, whole ``gels``/``edges``/``pool``).
    """
    from hgchan._toml import parse_value
    from hgchan.errors import InputError
    from hgchan.scenes import Scene

    scene_keys = list(Scene.model_fields)
    protocol_keys = _protocol_keys() if protocol else []
    if network:
        from hgchan.network.scene import is_change_key
    else:
        def is_change_key(key: str) -> bool:
            return False
    scene_over: dict[str, Any] = {}
    protocol_over: dict[str, Any] = {}
    for item in items or []:
        key, sep, raw = item.partition("=")
        key = key.strip()
        if not sep:
            raise InputError("set", item, "expected key=value")
        value = parse_value(raw.strip())
        target, _, bare = key.rpartition(".")
        net_key = key.removeprefix("scene.")
        if is_change_key(net_key):
            scene_over[net_key] = value
        elif target == "scene" and bare in scene_keys:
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
            if network:
                known += ("; network fields: topology, reference_gap, gels[k].FIELD (k an "
                          "index or a gel's name), edges[k].FIELD, pool.FIELD, or a whole "
                          "gels, edges or pool as a TOML literal")
            if protocol:
                known += f"; protocol fields: {', '.join(protocol_keys)}"
            raise InputError("set", item, f"unknown key {key!r}; {known}")
    return scene_over, protocol_over


def _protocol_keys() -> list[str]:
    from hgchan.protocols import Protocol

    return list(Protocol.model_fields)


def decoder_names() -> list[str]:
    """The decoder names ``--decoder`` accepts: the decoder registry's."""
    from hgchan.decoder import decoder_names as names

    return names()


def receiver_names() -> list[str]:
    """The receiver names a ``--receiver`` option would accept (the receiver registry's)."""
    from hgchan.receiver import receiver_names as names

    return names()


def check_decoder(name: str, field: str = "decoder") -> str:
    """``name`` if it is one of :func:`decoder_names`, else InputError on ``field``."""
    known = decoder_names()
    if name not in known:
        from hgchan.errors import InputError

        raise InputError(field, name, f"unknown decoder; known: {', '.join(known)}")
    return name


def scene_for_model(scene: Any, model: str | None, cells: int | None = None) -> Any:
    """``scene`` mapped onto ``--model`` (:func:`hgchan.effects.counterpart`).

    Without a model the scene is returned as it is. Otherwise the effects the model does
    not implement take its counterpart values, the physical groups (and Q) stay, and one
    line on stderr says what was switched (``model full: gel_interior 'well-mixed' ->
    'resolved', ...``); nothing is said when nothing was. An unknown model name is an
    InputError on ``model``; ``cells`` (the full model's grid) is checked first, so a bad
    value is the only line.
    """
    if cells is not None:
        from hgchan.channel.full import check_cells

        check_cells(cells)
    if model is None:
        return scene
    from hgchan.channel.base import registered_channels
    from hgchan.effects import counterpart

    known = registered_channels()
    if model not in known:
        from hgchan.errors import InputError

        raise InputError("model", model, f"unknown channel model; known: {', '.join(known)}")
    mapped, switched = counterpart(scene, model)
    if switched:
        error_line(f"model {model}: " + ", ".join(s.replace(": ", " ", 1) for s in switched))
    return mapped


def message_text(text: str | None, message: str | None, *,
                 default: str | None = None) -> str:
    """The text to send: TEXT, or the text of ``--message NAME|FILE`` (exactly one).

    Without either, ``default``; without a default that is a usage error.
    """
    if text is not None and message is not None:
        from hgchan.errors import InputError

        raise InputError("message", message, "TEXT is given too; give exactly one of TEXT "
                                             "and --message")
    if message is not None:
        from hgchan.messages import load_message

        return load_message(message)
    if text is not None:
        return text
    if default is not None:
        return default
    raise UsageError("missing TEXT: give the text to send, or --message NAME|FILE "
                           "(see 'hgchan messages list')")


# --------------------------------------------------------------------------- options

SceneOpt = Annotated[str, typer.Option(
    "--scene", "-s", metavar="NAME|FILE",
    help="Built-in scene name (see [bold]hgchan scenes list[/bold]) or a TOML file.")]
ProtocolOpt = Annotated[str, typer.Option(
    "--protocol", "-p", metavar="NAME|FILE",
    help="Built-in protocol (see [bold]hgchan protocols list[/bold]) or a TOML file.")]
SetOpt = Annotated[Optional[list[str]], typer.Option(
    "--set", metavar="KEY=VALUE",
    help="Override a field, repeatable; VALUE is a TOML literal "
         "(e.g. [bold]--set Q=100 --set levels=\\[0,0.15,0.3][/bold]). "
         "Prefix [bold]scene.[/bold] or [bold]protocol.[/bold] to disambiguate.")]
DecoderOpt = Annotated[str, typer.Option(
    "--decoder", "-d", metavar="NAME",
    help="How window periods become symbols: formula (default: invert the paper's "
         "strong-coupling period) or another registered decoder; "
         "[bold]hgchan decoders list[/bold] lists them all.")]
ReceiverOpt = Annotated[str, typer.Option(
    "--receiver", "-r", metavar="NAME",
    help="How the receiver gel's width becomes periods: zero-crossing (default) or "
         "another registered receiver; [bold]hgchan receivers list[/bold] lists them "
         "all.")]
SyncOpt = Annotated[str, typer.Option(
    "--sync", metavar="known|preamble",
    help="known: the receiver knows the frame start and symbol clock; preamble: it finds "
         "them from the preamble's period pattern (needs a preamble of 8+ symbols: "
         "--decoder template or viterbi).")]
FlagsOpt = Annotated[str, typer.Option(
    "--flags", metavar="status|posterior",
    help="Flag rule counted: the window status (default) or the posterior of the decided "
         "level given the window period (hgchan.decoder.posterior).")]
ModelOpt = Annotated[Optional[str], typer.Option(
    "--model", metavar="full|reduced",
    help="Run the scene's counterpart on this channel model: the effects the model lacks "
         "take its values (full: resolved gels, poroelastic swelling, diffusive water), "
         "the physical groups stay; one line on stderr says what was switched "
         "(default: the cheapest model that represents the scene as it is).")]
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
TextArg = Annotated[Optional[str], typer.Argument(
    metavar="TEXT", show_default=False,
    help="Message to send, e.g. PRR (letters and space for the paper's protocol); or "
         "give --message.")]
MessageOpt = Annotated[Optional[str], typer.Option(
    "--message", "-m", metavar="NAME|FILE",
    help="Send a built-in message (see [bold]hgchan messages list[/bold]) or the text of "
         "a UTF-8 file, instead of TEXT.")]
NameArg = Annotated[str, typer.Argument(metavar="NAME|FILE",
                                        help="Built-in name or a TOML file.")]
