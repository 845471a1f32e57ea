r"""Sweeps: symbol error rate over a grid of scene and protocol fields (``hgchan sweep``).

A *grid* is one or more axes ``FIELD=VALUES`` (:func:`parse_grid`); a *cell* is one point
of their Cartesian product. Each cell sends random symbol streams through
:func:`hgchan.link.send_symbols` (the whole pipeline, nothing re-implemented here) in
messages of ``batch`` symbols until the :class:`~hgchan.analysis.statistics.StoppingRule`
says stop, and tallies a :class:`~hgchan.analysis.statistics.SymbolTally`. A cell's result
depends only on the base seed, the run settings and its own grid values; the cells go to
the results file as they finish, and a rerun resumes.

The package, one concept a module (each with its conventions in its docstring):

- :mod:`~hgchan.analysis.sweep.grid`: the axes and their grammar (:func:`parse_grid`);
- :mod:`~hgchan.analysis.sweep.settings`: the run settings (:class:`SweepSettings`, the
  setting axes ``receiver``, ``sync``, ``decoder``) and the run key (:func:`run_key`);
- :mod:`~hgchan.analysis.sweep.seeding`: a cell's (and a chunk's) random generator;
- :mod:`~hgchan.analysis.sweep.tasks`: the cells of a grid (:func:`cell_tasks`);
- :mod:`~hgchan.analysis.sweep.tallies`: what a cell counts, its sample of windows, and a
  stored cell as numbers (:func:`summarize_cell`);
- :mod:`~hgchan.analysis.sweep.cells`: computing one cell or chunk (:func:`run_cell`), by
  the per-message path or the batch path, and the noise conventions;
- :mod:`~hgchan.analysis.sweep.chunks`: cells split into chunks, decided the same whoever
  computed them;
- :mod:`~hgchan.analysis.sweep.claims`: sweeps sharing a results file split its cells;
- :mod:`~hgchan.analysis.sweep.executors`: serial, local processes, Dask;
- :mod:`~hgchan.analysis.sweep.run`: :func:`run_sweep`.

The names below are those of the modules (import them from here); a test that replaces a
name (``monkeypatch``) patches the module that looks it up, e.g.
``hgchan.analysis.sweep.executors.run_cell``.
"""

from __future__ import annotations

from hgchan.analysis.sweep.cells import CALL_SYMBOLS, ERASURE, SENDER_FIELDS, run_cell
from hgchan.analysis.sweep.chunks import chunk_decision, merge_chunks
from hgchan.analysis.sweep.grid import DEFAULT_GRID, MAX_GRID_CELLS, GridAxis, parse_grid
from hgchan.analysis.sweep.run import SweepSummary, run_sweep
from hgchan.analysis.sweep.seeding import SEED_LIMIT, cell_rng, check_seed, chunk_rng
from hgchan.analysis.sweep.settings import (
    MAX_NOISE_SEEDS,
    SETTING_AXES,
    SweepSettings,
    check_setting,
    run_key,
)
from hgchan.analysis.sweep.tallies import (
    FLAG_FIELDS,
    CellSample,
    CellTally,
    cell_tally,
    flag_summary,
    summarize_cell,
    symbol_labels,
)
from hgchan.analysis.sweep.tasks import EAGER_GRID_CELLS, CellGrid, CellTask, cell_tasks

__all__ = ["CALL_SYMBOLS", "DEFAULT_GRID", "EAGER_GRID_CELLS", "ERASURE", "FLAG_FIELDS",
           "MAX_GRID_CELLS", "MAX_NOISE_SEEDS", "SEED_LIMIT", "SENDER_FIELDS",
           "SETTING_AXES", "CellGrid", "CellSample", "CellTally", "CellTask", "GridAxis",
           "SweepSettings", "SweepSummary", "cell_rng", "cell_tally", "cell_tasks",
           "check_seed", "check_setting", "chunk_decision", "chunk_rng", "flag_summary",
           "merge_chunks", "parse_grid", "run_cell", "run_key", "run_sweep",
           "summarize_cell", "symbol_labels"]
