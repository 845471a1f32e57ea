"""Crossings of the phase model, the model the preamble sync fits (on pytest's path)."""

from __future__ import annotations

import numpy as np

#: the periods of paper-ternary's levels 0, 0.2, 0.4 on paper-send-signal (tau)
PERIODS = np.array([52.99, 43.19, 36.13])


def phase_crossings(symbols, bounds, *, hold: bool = True, phase: float = 0.3
                    ) -> np.ndarray:
    """The upward crossings of the phase model (one per cycle, each level's period of
    :data:`PERIODS`): ``symbols`` in the slots between ``bounds`` (one more than the
    symbols), the first one's level held before ``bounds[0]`` (``hold``; else no
    crossing before it)."""
    sym = np.asarray(symbols)
    segments = ([(0.0, bounds[0], sym[0])] if hold else []) + [
        (bounds[k], bounds[k + 1], d) for k, d in enumerate(sym)]
    out = []
    for a, b, d in segments:
        end = phase + (b - a) / PERIODS[d]
        k = np.arange(np.floor(phase) + 1, np.floor(end) + 1)
        out.extend(a + (k - phase) * PERIODS[d])
        phase = end
    return np.array(out)
