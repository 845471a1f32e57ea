r"""The ``autocorrelation`` receiver: the lag of the autocorrelation peak in each window.

Per window, on a uniform grid of step :math:`h \approx T_{lo}/256` (cell averages,
:func:`hgchan.receiver._signal.uniform`; never coarser, however long the record:
:func:`hgchan.receiver._signal.grid_step`, each window's cells then built on their own),
the normalised autocorrelation of the segment :math:`x` (its own mean removed) at lag
:math:`\ell` is the correlation coefficient of the overlapping parts,

.. math::

    r(\ell) = \frac{\sum_i (x_i - \bar a)(x_{i+\ell} - \bar b)}
                   {\sqrt{\sum_i (x_i - \bar a)^2 \sum_i (x_{i+\ell} - \bar b)^2}},

for lags :math:`0.5\,T_{lo} \le \ell h \le \min(1.6\,T_{hi}, 0.95 L)` (:math:`L` the
segment length; :math:`T_{lo}, T_{hi}` the record's period range from the zero-crossing
trigger). The period is the smallest lag that is a local maximum with
:math:`r \ge 0.8\,\max r`, refined by a parabola through the three samples around it.

It uses the whole waveform, not only its crossings, so a window that holds the tail of one
pulse and the same tail of the next is measured although it holds fewer than two upward
crossings; a window holding a single whole pulse has nothing that repeats and stays an
erasure. The window is ``"inconsistent"`` if the peak correlation is below 0.5 (the
segment does not repeat) or, when each half of the segment spans 1.2 periods, if the two
halves' periods disagree by more than ``tolerance``. With ``settle_periods >= 1`` the
segment starts at the window's first trigger crossing when the rest still spans 1.3
typical periods (the transient after a strain switch is left out); when it does not, the
segment holds the transient and the window is ``"unsettled"`` (its period may mix the two
symbols: at dtau 60 with 5 % noise 46 of the formula decoder's 244 wrong decisions were
such windows reported ``"ok"``).
"""

from __future__ import annotations

import numpy as np

from hgchan.receiver._signal import (
    cells,
    cells_between,
    grid_step,
    primitive,
    typical_period,
    uniform,
)
from hgchan.receiver.base import Receiver, WindowPeriod, WindowPeriods, judge_window

_PEAK_FRACTION = 0.8
_MIN_CORRELATION = 0.5


def correlation(x: np.ndarray, l0: int, l1: int) -> np.ndarray:
    r"""``r(l)`` of the module docstring for lags ``l0..l1`` (``-inf`` where a part is
    constant), all at once: with prefix sums :math:`P_k = \sum_{i<k} x_i`,
    :math:`S_k = \sum_{i<k} x_i^2` and the lag products :math:`C_\ell = \sum_i x_i
    x_{i+\ell}` (one FFT), the overlap of length :math:`L = n - \ell` has
    :math:`\sum (a-\bar a)(b-\bar b) = C_\ell - P_L (P_n - P_\ell)/L` and the like.
    ``x`` is centred first, so the differences lose no more than a few digits (checked
    against the sums lag by lag in tests/receiver/test_long_records.py)."""
    n = x.size
    x = x - x.mean()
    p = np.concatenate([[0.0], np.cumsum(x)])
    q = np.concatenate([[0.0], np.cumsum(x * x)])
    size = 1 << int(np.ceil(np.log2(2 * n)))
    f = np.fft.rfft(x, size)
    c = np.fft.irfft(f * np.conj(f), size)
    lags = np.arange(l0, l1 + 1)
    m = n - lags
    sa, sb = p[m], p[n] - p[lags]
    num = c[lags] - sa * sb / m
    va = q[m] - sa * sa / m
    vb = q[n] - q[lags] - sb * sb / m
    floor = 1e-12 * max(float(q[n]), np.finfo(float).tiny)
    ok = (va > floor) & (vb > floor)
    r = np.full(lags.size, -np.inf)
    r[ok] = num[ok] / np.sqrt(va[ok] * vb[ok])
    return r


def _acf_period(x: np.ndarray, h: float, lag_lo: float, lag_hi: float
                ) -> tuple[float, float]:
    """(period, peak correlation) of segment ``x``; nan where no peak is found."""
    n = x.size
    l0 = max(1, int(np.floor(lag_lo / h)))
    l1 = min(n - 3, int(np.ceil(min(lag_hi, 0.95 * n * h) / h)))
    if l1 - l0 < 2:
        return float("nan"), float("nan")
    lags = np.arange(l0 - 1, l1 + 2)
    r = correlation(x, l0 - 1, l1 + 1)
    inner = np.arange(1, lags.size - 1)
    peaks = inner[(r[inner] >= r[inner - 1]) & (r[inner] > r[inner + 1])]
    if peaks.size == 0 or not np.isfinite(r[peaks]).any():
        return float("nan"), float("nan")
    top = float(np.max(r[peaks]))
    j = int(peaks[r[peaks] >= _PEAK_FRACTION * top][0]) if top > 0 else int(peaks[0])
    y0, y1, y2 = r[j - 1], r[j], r[j + 1]
    den = y0 - 2 * y1 + y2
    shift = 0.5 * (y0 - y2) / den if np.isfinite(den) and den < 0 else 0.0
    return float((lags[j] + np.clip(shift, -0.5, 0.5)) * h), float(y1)


class AutocorrelationReceiver(Receiver):
    """Lag of the normalised autocorrelation peak per window (module docstring)."""

    name = "autocorrelation"
    #: parabolic refinement of a triangular correlation peak on a grid of T/256: ~1e-3
    contract_rtol = 2e-3

    def measure(self, t: np.ndarray, w: np.ndarray, windows: np.ndarray) -> WindowPeriods:
        t_hat, t_lo, t_hi, crossings = typical_period(t, w)
        out: list[WindowPeriod] = []
        none = np.empty(0)
        if not np.isfinite(t_hat):
            for k, (start, end) in enumerate(windows):
                out.append(judge_window(k, float(start), float(end), none, none, none,
                                        tolerance=self.tolerance))
            return WindowPeriods(out, crossings)
        n, m = grid_step(t, t_lo / 256.0)
        if m == 1:  # the whole grid is fine enough: built at once, decimated
            grid, x = uniform(t, w)
            step = max(1, int(t_lo / 256.0 / (grid[1] - grid[0])))
            grid, x = grid[::step], x[::step]
            h = float(grid[1] - grid[0])
        else:  # each window's own cells of the refined grid (_signal: a long record)
            h = (float(t[-1]) - float(t[0])) / (n * m)
            c = primitive(t, w)
        lag_lo, lag_hi = 0.5 * t_lo, 1.6 * t_hi
        for k, (start, end) in enumerate(windows):
            start, end = float(start), float(end)
            inside = crossings[(crossings >= start) & (crossings < end)]
            a, skipped = start, False
            if self.settle_periods >= 1 and inside.size and end - inside[0] >= 1.3 * t_hat:
                a, skipped = float(inside[0]), True
            if m == 1:
                seg = x[(grid >= a) & (grid < end)]
            else:
                seg = cells(t, w, n * m, *cells_between(t, n * m, a, end), c)[1]
            period, peak = _acf_period(seg, h, lag_lo, lag_hi)
            if not np.isfinite(period):
                out.append(judge_window(k, start, end, inside, none, none,
                                        tolerance=self.tolerance))
                continue
            consistent = peak >= _MIN_CORRELATION
            half = seg.size // 2
            if half * h >= 1.2 * period:
                p1, _ = _acf_period(seg[:half], h, lag_lo, lag_hi)
                p2, _ = _acf_period(seg[half:], h, lag_lo, lag_hi)
                if not (np.isfinite(p1) and np.isfinite(p2)
                        and abs(p1 - p2) <= self.tolerance * period):
                    consistent = False
            # the transient could not be left out: the estimate is not a settled one
            settled = self.settle_periods == 0 or skipped
            out.append(judge_window(k, start, end, inside, np.array([period]),
                                    np.array([settled]), tolerance=self.tolerance,
                                    consistent=consistent))
        return WindowPeriods(out, crossings)
