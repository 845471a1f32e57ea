"""Analyses built on the link and the channel: many runs (or long runs) -> numbers and tables.

- :mod:`hgchan.analysis.steady`: steady oscillation at a constant strain, the measured
  period of each gel beside the period formulas (``hgchan simulate``).
- :mod:`hgchan.analysis.compare`: full against reduced model, reduced model fitted to the
  full one (``hgchan compare``).
- :mod:`hgchan.analysis.sweep`, :mod:`~hgchan.analysis.store`,
  :mod:`~hgchan.analysis.statistics`, :mod:`~hgchan.analysis.capacity`,
  :mod:`~hgchan.analysis.report`: symbol error rate over any grid of scene and protocol
  fields, resumable in SQLite, local or Dask; bandwidth and capacity (``hgchan sweep``,
  ``report``, ``export``, ``compare-protocols``).
- :mod:`hgchan.analysis.oscillators` (subpackage): the supplement's stability, locking and
  spectra (``hgchan analyze``).
- :mod:`hgchan.analysis.accuracy` (subpackage): what accuracy costs in time (fidelity
  ladder, error budget) and the hard-case suite (``hgchan accuracy``, ``error-budget``,
  ``check-stability``).

Their figures are in :mod:`hgchan.plotting`.

This package imports nothing heavy: import a submodule (``from hgchan.analysis.steady import
steady_state``) to get numpy and the channel models.
"""

from __future__ import annotations

__all__: list[str] = []
