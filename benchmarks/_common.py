"""Shared pieces of the benchmark scripts: tables (rich or plain), machine description."""

from __future__ import annotations

import datetime
import importlib.util
import os
import platform
import sys
from pathlib import Path
from typing import Any

import numpy as np


class Table:
    """A rich table, or plain aligned text without rich."""

    def __init__(self, title: str, columns: list[str], right: set[int] | None = None):
        self.title, self.columns = title, columns
        self.right = right if right is not None else set(range(1, len(columns)))
        self.rows: list[list[str]] = []
        self.sections: set[int] = set()

    def add(self, *cells: Any) -> None:
        self.rows.append(["" if c is None else str(c) for c in cells])

    def section(self) -> None:
        self.sections.add(len(self.rows))

    def print(self, console: Any) -> None:
        if console is not None:
            from rich.table import Table as RichTable
            from rich.text import Text

            t = RichTable(title=Text(self.title), title_justify="left", header_style="bold")
            for k, c in enumerate(self.columns):
                t.add_column(Text(c), justify="right" if k in self.right else "left")
            for k, row in enumerate(self.rows):
                t.add_row(*(Text(c) for c in row), end_section=(k + 1) in self.sections)
            console.print(t)
            return
        widths = [max(len(c), *(len(r[k]) for r in self.rows)) if self.rows else len(c)
                  for k, c in enumerate(self.columns)]

        def line(cells: list[str]) -> str:
            return "  ".join(c.rjust(w) if k in self.right else c.ljust(w)
                             for k, (c, w) in enumerate(zip(cells, widths)))
        print(self.title)
        print(line(self.columns))
        print("  ".join("-" * w for w in widths))
        for k, row in enumerate(self.rows):
            if k in self.sections and k:
                print()
            print(line(row))
        print()


def get_console(plain: bool = False, width: int = 160) -> Any:
    if plain:
        return None
    try:
        from rich.console import Console
    except ImportError:
        return None
    return Console(width=None if sys.stdout.isatty() else width, highlight=False)


def say(console: Any, text: str) -> None:
    if console is not None:
        console.print(text, markup=False)
    else:
        print(text)


def count(x: int | None) -> str:
    return "n/a" if x is None else f"{x:,}"


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def machine_lines(extra_versions: dict[str, str] | None = None) -> list[str]:
    """Date, machine and library versions (``extra_versions``: name -> version)."""
    import numba
    import scipy

    import hgchan

    nproc = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    load = ", ".join(f"{x:.2f}" for x in os.getloadavg()) if hasattr(os, "getloadavg") else "?"
    extra = "".join(f"{k} {v}, " for k, v in (extra_versions or {}).items())
    return [
        f"date      {datetime.datetime.now().astimezone().isoformat(timespec='seconds')}",
        f"machine   {platform.platform()}; CPU {cpu_model()}; nproc {nproc}; load avg {load}",
        f"versions  python {platform.python_version()}, numpy {np.__version__}, "
        f"scipy {scipy.__version__}, numba {numba.__version__}, {extra}"
        f"hgchan {hgchan.__version__}",
    ]


def numba_cache_present(pattern: str) -> bool:
    """Does hgchan's channel package hold numba cache index files matching ``pattern``?"""
    spec = importlib.util.find_spec("hgchan.channel")
    if spec is None or not spec.submodule_search_locations:
        return False
    cache = Path(list(spec.submodule_search_locations)[0]) / "__pycache__"
    return any(cache.glob(pattern))
