"""``hgchan scenes``, ``protocols`` and ``messages``: list and show the built-in data.

Scenes (physical parameters), protocols (codec, levels, timing) and messages (sample texts)
are files; ``show`` prints one so that it can be copied, edited and passed back as a file
(``--scene FILE.toml``, ``--protocol FILE.toml``, ``--message FILE``).
"""

from __future__ import annotations

import math

import typer
from rich.table import Table
from rich.text import Text

from hgchan.cli.common import NameArg, console, fmt, reported

scenes_app = typer.Typer(help="List and show the built-in scenes (physical parameters).",
                         no_args_is_help=True)
protocols_app = typer.Typer(help="List and show the built-in protocols (codec, levels, timing).",
                            no_args_is_help=True)
messages_app = typer.Typer(help="List and show the built-in messages (sample texts to send).",
                           no_args_is_help=True)


def _echo_file_text(text: str) -> None:
    typer.echo(text, nl=not text.endswith("\n"))


# --------------------------------------------------------------------------- scenes

@scenes_app.command("list")
@reported
def scenes_list() -> None:
    """Table of the built-in scenes."""
    from hgchan.scenes import list_scenes

    table = Table(title="scenes", title_justify="left")
    for name in ("name", "description", "Q used", "B", "Phi_inf", "m"):
        table.add_column(name, justify="left" if name in ("name", "description") else "right",
                         no_wrap=name != "description", overflow="fold")
    for s in list_scenes():
        table.add_row(Text(s.name), Text(s.description), fmt(s.coupling, "g"), fmt(s.B, "g"),
                      fmt(s.Phi_inf, "g"), "inf" if math.isinf(s.m) else fmt(s.m, "g"))
    console().print(table)


@scenes_app.command("show")
@reported
def scenes_show(name: NameArg) -> None:
    """Print a scene as TOML (copy it, edit it, pass it with --scene FILE.toml)."""
    from hgchan.scenes import load_scene, scene_to_toml

    _echo_file_text(scene_to_toml(load_scene(
        name, network_hint="show it with: hgchan network show {scene}")))


# --------------------------------------------------------------------------- protocols

@protocols_app.command("list")
@reported
def protocols_list() -> None:
    """Table of the built-in protocols."""
    from hgchan.protocols import list_protocols

    table = Table(title="protocols", title_justify="left")
    for name in ("name", "description", "codec", "M", "levels", "dtau", "guard"):
        table.add_column(name, justify="left" if name in ("name", "description", "codec",
                                                          "levels") else "right",
                         no_wrap=name not in ("description", "levels"), overflow="fold")
    for p in list_protocols():
        table.add_row(Text(p.name), Text(p.description), Text(p.codec), str(p.radix),
                      ", ".join(f"{e:g}" for e in p.levels), fmt(p.dtau, "g"),
                      fmt(p.guard, "g"))
    console().print(table)


@protocols_app.command("show")
@reported
def protocols_show(name: NameArg) -> None:
    """Print a protocol as TOML (copy it, edit it, pass it with --protocol FILE.toml)."""
    from hgchan.protocols import load_protocol, protocol_to_toml

    _echo_file_text(protocol_to_toml(load_protocol(name)))


# --------------------------------------------------------------------------- messages

@messages_app.command("list")
@reported
def messages_list() -> None:
    """Table of the built-in messages (send one with --message NAME)."""
    from hgchan.messages import list_messages

    table = Table(title="messages", title_justify="left")
    for name in ("name", "description", "chars", "text"):
        table.add_column(name, justify="right" if name == "chars" else "left",
                         no_wrap=name in ("name", "chars"), overflow="ellipsis"
                         if name == "text" else "fold")
    for m in list_messages():
        preview = m.text if len(m.text) <= 40 else m.text[:39] + "…"
        table.add_row(Text(m.name), Text(m.description), str(len(m.text)),
                      Text(" ".join(preview.split())))
    console().print(table)


@messages_app.command("show")
@reported
def messages_show(name: NameArg) -> None:
    """Print a message's text, exactly as --message NAME|FILE sends it."""
    from hgchan.messages import load_message

    typer.echo(load_message(name))


# --------------------------------------------------------------------------- variants
# every registry of variants, listed from the registry itself (never a hand-kept list):
# a new receiver, decoder, codec, layer, channel model or effect shows up here by being
# defined

codecs_app = typer.Typer(help="List the base codecs and the codec layers (a protocol's "
                              "codec is BASE+LAYER+...).", no_args_is_help=True)
receivers_app = typer.Typer(help="List the registered receivers (--receiver).",
                            no_args_is_help=True)
decoders_app = typer.Typer(help="List the registered decoders (--decoder).",
                           no_args_is_help=True)
models_app = typer.Typer(help="List the channel models and the effects each implements.",
                         no_args_is_help=True)


def _summary(cls: type) -> str:
    """The first line of a class's docstring."""
    doc = (cls.__doc__ or "").strip()
    return doc.splitlines()[0] if doc else ""


def _variants(title: str, rows: list[tuple[str, str]]) -> None:
    table = Table(title=title, title_justify="left")
    table.add_column("name", no_wrap=True)
    table.add_column("what", overflow="fold")
    for name, what in rows:
        table.add_row(Text(name), Text(what))
    console().print(table)


@codecs_app.command("list")
@reported
def codecs_list() -> None:
    """The base codecs (text <-> symbols) and the layers stacked on them."""
    from hgchan.encoding import registered_codecs, registered_layers

    _variants("base codecs", [(n, _summary(c)) for n, c in sorted(registered_codecs().items())])
    layers = registered_layers()
    _variants("layers (BASE+LAYER, e.g. letters+hamming74)",
              [(n + ("<n>" if c.counted else c.parameters_form), _summary(c))
               for n, c in sorted(layers.items())])


@receivers_app.command("list")
@reported
def receivers_list() -> None:
    """The receivers: how the receiver gel's width becomes periods."""
    from hgchan.receiver import registered_receivers

    _variants("receivers", [(n, _summary(c)) for n, c in
                            sorted(registered_receivers().items())])


@decoders_app.command("list")
@reported
def decoders_list() -> None:
    """The decoders: how window periods become symbols."""
    from hgchan.decoder import registered_decoders

    _variants("decoders", [(n, _summary(c)) for n, c in sorted(registered_decoders().items())])


@models_app.command("list")
@reported
def models_list() -> None:
    """The channel models (cheapest first) and the effects, with the values each model
    implements."""
    from hgchan.channel import registered_channels
    from hgchan.effects import EFFECTS

    models = sorted(registered_channels().items(), key=lambda kv: kv[1].cost())
    _variants("channel models", [(n, _summary(c)) for n, c in models])
    table = Table(title="effects (values each model implements; any: all)",
                  title_justify="left")
    table.add_column("effect", no_wrap=True)
    for name, _ in models:
        table.add_column(name, overflow="fold")
    for field, effect in EFFECTS.items():
        cells = []
        for name, _ in models:
            values = effect.implemented.get(name, (effect.off,))
            cells.append("any" if values is None else ", ".join(map(str, values)))
        table.add_row(Text(field), *[Text(c) for c in cells])
    console().print(table)
