r"""Signal helpers shared by the phase-based receivers (``hilbert``, ``pll``,
``autocorrelation``): a uniform grid, the record's typical period, the band-passed analytic
signal, and the times at which a phase passes whole cycles.

Uniform grid
------------
The width record may be non-uniform with jump pairs (reduced model) or camera frames. It is
averaged over the cells of a uniform grid of step :math:`h = (t_N - t_0) / n` with
:math:`n = \min(2^{18}, \max(2^{13}, 4N))` (exact integrals of the piecewise-linear record).

Typical period
--------------
The record's typical period and its range come from the ``zero-crossing`` trigger (robust,
noise-proof; :mod:`hgchan.receiver.zero_crossing`): :math:`\hat T` is the median spacing of
its crossings, :math:`[T_{lo}, T_{hi}]` the 5th and 95th percentiles.
"""

from __future__ import annotations

import numpy as np

_MAX_GRID = 2 ** 18
_MIN_GRID = 2 ** 13


def uniform(t: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(cell centres, cell averages of w)``; empty arrays for a record without duration.

    Each value is the exact mean of the piecewise-linear record over its cell (a box
    filter), so a jump between grid points keeps its exact position in the sampled signal
    instead of being moved to the next grid point.
    """
    from hgchan.receiver.zero_crossing import integral_at

    if t.size < 2 or not t[-1] > t[0]:
        return np.empty(0), np.empty(0)
    n = int(min(_MAX_GRID, max(_MIN_GRID, 4 * t.size)))
    edges = np.linspace(t[0], t[-1], n + 1)
    integral = integral_at(t, w, edges)
    return 0.5 * (edges[1:] + edges[:-1]), np.diff(integral) / np.diff(edges)


def typical_period(t: np.ndarray, w: np.ndarray) -> tuple[float, float, float, np.ndarray]:
    """``(T_hat, T_lo, T_hi, crossings)`` from the zero-crossing trigger; nan without two
    crossings."""
    from hgchan.receiver.zero_crossing import trigger_crossings

    crossings = trigger_crossings(t, w)[0]
    if crossings.size < 2:
        nan = float("nan")
        return nan, nan, nan, crossings
    gaps = np.diff(crossings)
    lo, med, hi = np.percentile(gaps, [5.0, 50.0, 95.0])
    return float(med), float(lo), float(hi), crossings


def periodic_pad(x: np.ndarray, m: int, shift: int) -> np.ndarray:
    """``x`` with ``m`` samples added at each end, copied from ``shift`` samples inside (one
    or more whole periods, so a periodic record continues without a jump)."""
    shift = max(shift, m)
    if shift > x.size:
        return np.pad(x, m, mode="reflect" if m < x.size else "edge")
    return np.concatenate([x[shift - m:shift], x, x[x.size - shift:x.size - shift + m]])


def analytic(grid: np.ndarray, x: np.ndarray, t_lo: float, t_hi: float,
             t_hat: float) -> np.ndarray:
    r"""Analytic signal :math:`z = \tilde x + i\,\mathcal H[\tilde x]` of ``x`` smoothed into a
    near-sinusoid, for periods in ``[t_lo, t_hi]``.

    A relaxation oscillation is a pulse train whose harmonics are about as strong as its
    fundamental (:math:`c_n \propto \sin(\pi n D)/n` at duty :math:`D`: :math:`c_2 \approx
    c_1` at :math:`D = 0.05`); its analytic phase then winds twice in some periods.
    :math:`\tilde x` is ``x`` band-passed to :math:`[f_1/2, f_2]` with :math:`f_1 = 1/T_{hi}`,
    :math:`f_2 = 1/T_{lo}`, the slowest and fastest fundamentals (2nd-order Butterworth,
    forward and backward: zero phase, 4th-order slopes). Every fundamental is in the pass
    band; harmonic :math:`n \ge 2` of a period :math:`T` is weighted by about
    :math:`(T_{lo} n / T)^{-4}`, at most :math:`(2 T_{lo}/T_{hi})^{-4}\cdot` (0.57 for the
    paper's periods 32.5-56.6), so the harmonics together stay weaker than the fundamental
    and the phase winds exactly once per period (by Rouche's theorem), although not
    uniformly and not always forwards. The receivers therefore use only the times at which
    the running maximum of the phase passes whole cycles (:func:`cycle_times`): exact for
    any periodic waveform away from a change. The filter rings for about two periods, so a
    period change is smeared over that long.

    Both the filter and the FFT of the Hilbert transform see the record's ends; the record
    is therefore extended at each end by a copy of itself shifted by whole typical periods
    ``t_hat`` (:func:`periodic_pad`): a periodic record continues unchanged, and a real
    one as if its first and last symbols lasted longer.
    """
    from scipy.signal import butter, hilbert, sosfiltfilt

    h = float(grid[1] - grid[0])
    nyq = 0.5 / h
    f_1 = min(0.5 / t_hi / nyq, 0.45)
    f_2 = min(1.0 / t_lo / nyq, 0.9)
    x = x - float(np.mean(x))
    m = min(x.size - 1, int(6.0 * t_hi / h))
    per = t_hat / h
    shift = int(round(np.ceil(m / per) * per))
    y = periodic_pad(x, m, shift)
    sos = butter(2, [f_1, f_2], btype="bandpass", output="sos")
    z = hilbert(sosfiltfilt(sos, y, padlen=0))
    return z[m:m + x.size]


def cycle_times(grid: np.ndarray, phase: np.ndarray) -> np.ndarray:
    r"""Times at which the unwrapped phase (radians, non-decreasing on average) passes a
    whole cycle :math:`2\pi n`, linearly interpolated; a backward step of the phase never
    produces a second passage (the running maximum of the phase is used)."""
    if phase.size < 2:
        return np.empty(0)
    cyc = np.maximum.accumulate(phase / (2.0 * np.pi))
    n = np.floor(cyc)
    j = np.flatnonzero(n[1:] > n[:-1])  # a whole cycle is passed in (j, j+1]
    target = n[j + 1]
    frac = (target - cyc[j]) / (cyc[j + 1] - cyc[j])
    return grid[j] + frac * (grid[j + 1] - grid[j])
