"""The ``hgchan`` command line: a thin typer app that parses, calls the library, renders.

One module per command group, each a set of plain module-level commands on a typer app:

==========================  ===================================================
module                      commands
==========================  ===================================================
:mod:`hgchan.cli.send`      ``send``, ``simulate``, ``compare``
:mod:`hgchan.cli.sweep`     ``sweep``, ``export``, ``report``, ``compare-protocols``
:mod:`hgchan.cli.accuracy`  ``accuracy``, ``error-budget``, ``check-stability``
:mod:`hgchan.cli.catalog`   ``scenes``, ``protocols``, ``messages`` (``list``, ``show``);
                            ``codecs``, ``receivers``, ``decoders``, ``models``
                            (``list``: from the registries)
:mod:`hgchan.cli.analyze`   ``analyze stability|locking|spectrum``
:mod:`hgchan.cli.paper`     ``paper`` (the paper's figures and claims)
:mod:`hgchan.cli.receivers` ``compare-receivers``
:mod:`hgchan.cli.network`   ``network list|show|send|reach``
==========================  ===================================================

What they share (consoles, error reporting, output, options) is in
:mod:`hgchan.cli.common`. Imports go one way: ``common`` <- command modules <- this
package, which builds :data:`app`. A new command group is one new module whose ``app`` is
added below. ``python -m hgchan.cli`` and ``python -m hgchan`` run :func:`main`.
"""

from __future__ import annotations

from typing import Annotated, Optional

import typer

from hgchan.cli import accuracy, analyze, catalog, network, paper, receivers, send, sweep
from hgchan.cli.common import HgchanGroup

__all__ = ["app", "main"]

app = typer.Typer(
    name="hgchan",
    cls=HgchanGroup,
    rich_markup_mode="rich",
    context_settings={"help_option_names": ["-h", "--help"]},
    no_args_is_help=True,
)
for group in (send, sweep, accuracy, paper, receivers):
    app.add_typer(group.app)
app.add_typer(catalog.scenes_app, name="scenes")
app.add_typer(catalog.protocols_app, name="protocols")
app.add_typer(catalog.messages_app, name="messages")
for _name in ("codecs", "receivers", "decoders", "models"):
    app.add_typer(getattr(catalog, f"{_name}_app"), name=_name)
app.add_typer(analyze.app, name="analyze")
app.add_typer(network.app, name="network")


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


def run() -> None:
    """Run the CLI on ``sys.argv`` (the stop signals are :func:`hgchan._start.main`'s)."""
    app(prog_name="hgchan")


def main() -> None:
    """Entry point (``python -m hgchan.cli``): the stop signals first, then :func:`run`."""
    from hgchan._start import main as start

    start()
