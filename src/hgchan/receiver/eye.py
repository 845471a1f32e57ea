r"""Points of a period eye diagram, from a receiver's events (numpy only).

Every period between successive receiver events (upward crossings for ``zero-crossing``,
whole-cycle passages of the phase for ``hilbert`` and ``pll``),
:math:`T_i = c_{i+1} - c_i`, at the time its end :math:`c_{i+1}` has within the symbol slot
it falls in, :math:`c_{i+1} - t_k`, with the symbol sent in that slot. The pictures are in
:mod:`hgchan.plotting.demodulator`; a sweep stores these points for a sample of its cells
(:mod:`hgchan.analysis.sweep`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from hgchan.link import Transmission


@dataclass(frozen=True)
class EyePoints:
    """The points of a period eye diagram: time within the slot, period, sent symbol."""

    phase: np.ndarray
    period: np.ndarray
    symbol: np.ndarray


def eye_points(events: Any, slot_edges: Any, symbols: Any) -> EyePoints:
    """Periods between successive ``events`` at the time their end has within its slot.

    Args:
        events: sorted event times (crossings) of the whole record.
        slot_edges: slot boundaries :math:`t_0 < t_1 < \\dots < t_n`.
        symbols: the symbol of each of the ``n`` slots.

    >>> p = eye_points([10.0, 60.0, 110.0, 160.0], [0.0, 100.0, 200.0], [2, 0])
    >>> p.phase.tolist(), p.period.tolist(), p.symbol.tolist()
    ([60.0, 10.0, 60.0], [50.0, 50.0, 50.0], [2, 0, 0])
    """
    c = np.asarray(events, dtype=float)
    edges = np.asarray(slot_edges, dtype=float)
    sym = np.asarray(symbols, dtype=int)
    if c.size < 2:
        return EyePoints(np.empty(0), np.empty(0), np.empty(0, dtype=int))
    end = c[1:]
    k = np.searchsorted(edges, end, side="right") - 1
    keep = (k >= 0) & (k < sym.size)
    k = k[keep]
    return EyePoints(end[keep] - edges[k], np.diff(c)[keep], sym[k])


def transmission_eye_points(tx: Transmission) -> EyePoints:
    """The eye diagram's points of ``tx``: its receiver's record-wide events (or, for a
    receiver that keeps none, the upward crossings of the observed width) against its
    schedule's slots (:func:`eye_points`)."""
    events = np.asarray(tx.window_periods.crossings, dtype=float)
    if events.size < 2:  # a receiver that keeps no record-wide events
        from hgchan.receiver import find_upward_crossings

        events = find_upward_crossings(*tx.observed)
    sched = tx.schedule
    return eye_points(events, sched.switch_times, sched.symbols)
