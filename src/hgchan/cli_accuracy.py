"""Compatibility module: the accuracy commands now live in :mod:`hgchan.cli.accuracy`.

Kept only for ``tests/test_accuracy.py`` and ``benchmarks/accuracy_ladder.py`` (owned
outside the CLI), which import from here; remove it once they import
:mod:`hgchan.cli.accuracy` (``table_console``, ``ladder_lines``, ``ladder_table``).
"""

from hgchan.cli.accuracy import ladder_lines, ladder_table, table_console

_console = table_console

__all__ = ["ladder_lines", "ladder_table"]
