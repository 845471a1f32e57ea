r"""The ``crossing-times`` receiver: periods from the absolute crossing times, one per symbol
is enough.

The ``zero-crossing`` receiver needs two crossings inside a window (and drops the first
period after a switch), so it needs about two periods per symbol. This receiver uses the
same noise-proof crossings :math:`c_0 < c_1 < \dots` of the whole record
(:mod:`hgchan.receiver.zero_crossing`) but keeps their absolute times: the periods of
window :math:`[t_s, t_e)` are the intervals that *end* in it,

.. math::

    T_{k,i} = c_i - c_{i-1},\qquad t_s \le c_i < t_e,

including the one that began in the previous window. A relaxation oscillator's cycle ends
(the gel swells) when the strain that acted during it has driven it over threshold, so an
interval ending in window :math:`k` is set mostly by symbol :math:`k`, and the one straddling
the switch by the pair (previous, current) symbol: the ``template`` and ``viterbi``
decoders learn exactly those pairs. With more than ``settle_periods`` intervals in the
window the first ``settle_periods`` (those straddling the switch) are left out; with fewer,
all are used (one period per symbol is the point) and the window is ``"unsettled"``: its
period began under the previous symbol, and a decoder that reads the window period alone
(``formula``, ``calibrated``) may take it for another level. At Δτ = 60 with 5 %
measurement noise every wrong ``formula`` decision of 1000 was such a window. The
``template`` and ``viterbi`` decoders decide from the crossings and model the straddle,
so the window status does not flag their decisions (:func:`hgchan.link.decision_status`).
An interval longer than 2.5 typical periods is a gap in the oscillation, not a period.
"""

from __future__ import annotations

import numpy as np

from hgchan.receiver.base import Receiver, WindowPeriod, WindowPeriods, judge_window
from hgchan.receiver.zero_crossing import trigger_crossings

_MAX_GAP = 2.5


class CrossingTimesReceiver(Receiver):
    """Intervals between absolute crossing times that end in each window (module doc)."""

    name = "crossing-times"

    def measure(self, t: np.ndarray, w: np.ndarray, windows: np.ndarray) -> WindowPeriods:
        crossings, used_window, candidates = trigger_crossings(t, w)
        gaps = np.diff(crossings)
        typical = float(np.median(gaps)) if gaps.size else float("nan")
        lo = np.searchsorted(crossings, windows[:, 0], side="left")
        hi = np.searchsorted(crossings, windows[:, 1], side="left")
        n_cand = (np.searchsorted(candidates, windows[:, 1], side="left")
                  - np.searchsorted(candidates, windows[:, 0], side="left"))
        out: list[WindowPeriod] = []
        for k in range(windows.shape[0]):
            start, end = float(windows[k, 0]), float(windows[k, 1])
            i = np.arange(max(lo[k], 1), hi[k])  # crossings in the window with a predecessor
            periods = crossings[i] - crossings[i - 1]
            periods = periods[periods <= _MAX_GAP * typical]
            settled = np.arange(periods.size) >= self.settle_periods
            rejected = max(int(n_cand[k]) - (hi[k] - lo[k]), 0)
            out.append(judge_window(k, start, end, crossings[lo[k]:hi[k]].copy(), periods,
                                    settled, tolerance=self.tolerance, rejected=rejected))
        return WindowPeriods(out, crossings, float(used_window))
