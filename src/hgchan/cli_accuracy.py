"""CLI commands of the accuracy analyses (registered on the main app by :mod:`hgchan.cli`)."""

from __future__ import annotations

import typer


def register(app: typer.Typer) -> None:
    """Add this module's commands to the main app."""
