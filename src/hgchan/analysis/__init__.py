"""Analyses built on the link and the channel: many runs (or long runs) -> numbers and tables.

- :mod:`hgchan.analysis.steady`: steady oscillation at a constant strain, the measured
  period of each gel beside the period formulas (``hgchan simulate``).

Planned here: sweeps over scene and protocol fields (symbol error rate over Q and dtau),
bandwidth and capacity (DESIGN.md §8), and the accuracy-vs-time ladder.

This package imports nothing heavy: import a submodule (``from hgchan.analysis.steady import
steady_state``) to get numpy and the channel models.
"""

from __future__ import annotations

__all__: list[str] = []
