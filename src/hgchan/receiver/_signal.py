r"""Signal helpers shared by the phase-based receivers (``hilbert``, ``pll``,
``autocorrelation``): a uniform grid, the record's typical period, the band-passed analytic
signal, and the times at which a phase passes whole cycles.

Uniform grid
------------
The width record may be non-uniform with jump pairs (reduced model) or camera frames. It is
averaged over the cells of a uniform grid of step :math:`h_0 = (t_N - t_0) / n` with
:math:`n = \min(2^{18}, \max(2^{13}, 4N))` (exact integrals of the piecewise-linear record).

Each receiver states the coarsest step it can use, :math:`h_{max}` (``autocorrelation``
:math:`T_{lo}/256`, ``pll`` :math:`T_{lo}/64`, ``hilbert`` :math:`T_{lo}/32`). Where
:math:`h_0 \le h_{max}` the grid is the one above, built whole (at most :math:`2^{18}`
cells). Where it is coarser (a long record, whose :math:`h_0 = (t_N - t_0)/2^{18}` grows
with its length, or a sparse one) each cell is split into
:math:`m = \lceil h_0 / h_{max} \rceil` (:func:`grid_step`), so the step never exceeds
what the receiver needs, and the grid is only ever built a piece at a time: per window
for ``autocorrelation`` (:func:`cells`: memory of one window), and for ``hilbert`` and
``pll`` filtered and transformed :data:`PIECE` cells (plus margins) at a time
(:func:`analytic_pieces`), although the analytic signal they keep is the whole grid's
(16 bytes a cell; about one cell per tau for ``hilbert``, two for ``pll``). Before, a 1008-letter message (7.6e5 tau) had
:math:`h = 2.9` against the :math:`T_{lo}/256 \approx 0.13` the autocorrelation assumes:
1008 of its 3024 symbols were wrong, 757 of them in windows reported ``"ok"``.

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
#: cells of one piece of a refined grid (:func:`analytic_pieces`)
PIECE = 2 ** 18
#: margin of each piece, in longest periods (:func:`analytic_pieces`)
MARGIN = 12.0


def grid_step(t: np.ndarray, h_max: float = float("inf")) -> tuple[int, int]:
    """``(n, m)``: the record's grid has ``n`` cells (module docstring), each split into
    ``m >= 1`` so that the step ``(t_N - t_0) / (n m)`` is at most ``h_max``; ``(0, 1)``
    for a record without duration."""
    if t.size < 2 or not t[-1] > t[0]:
        return 0, 1
    n = int(min(_MAX_GRID, max(_MIN_GRID, 4 * t.size)))
    h0 = (float(t[-1]) - float(t[0])) / n
    m = int(np.ceil(h0 / h_max)) if np.isfinite(h_max) and h_max > 0 and h0 > h_max else 1
    return n, max(m, 1)


def cells(t: np.ndarray, w: np.ndarray, size: int, lo: int, hi: int,
          primitive: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """``(centres, averages)`` of cells ``lo..hi-1`` of the ``size`` equal cells of
    ``[t_0, t_N]`` (exact means of the piecewise-linear record, as :func:`uniform`);
    ``primitive``: the record's :func:`primitive`, for a caller that asks many times."""
    from hgchan.receiver.zero_crossing import record_primitive, primitive_at

    lo, hi = max(0, int(lo)), min(int(size), int(hi))
    if hi <= lo:
        return np.empty(0), np.empty(0)
    t0, span = float(t[0]), float(t[-1]) - float(t[0])
    edges = t0 + span * (np.arange(lo, hi + 1, dtype=float) / size)
    edges[-1] = min(edges[-1], float(t[-1]))
    c = record_primitive(t, w) if primitive is None else primitive
    integral = primitive_at(t, w, c, edges)
    return 0.5 * (edges[1:] + edges[:-1]), np.diff(integral) / np.diff(edges)


def primitive(t: np.ndarray, w: np.ndarray) -> np.ndarray:
    """The record's integral from ``t_0`` to each sample (what :func:`cells` integrates)."""
    from hgchan.receiver.zero_crossing import record_primitive

    return record_primitive(t, w)


def cells_between(t: np.ndarray, size: int, a: float, b: float) -> tuple[int, int]:
    """``(lo, hi)``: the cells of the ``size`` equal cells of ``[t_0, t_N]`` whose centres
    lie in ``[a, b)``."""
    t0, span = float(t[0]), float(t[-1]) - float(t[0])
    h = span / size
    lo = int(np.ceil((a - t0) / h - 0.5))
    hi = int(np.ceil((b - t0) / h - 0.5))
    return max(0, lo), min(size, max(hi, 0))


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
             t_hat: float, taper: tuple[int, int] | None = None) -> np.ndarray:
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

    ``taper = (l, r)`` (for a piece of a record, :func:`analytic_pieces`): the band-passed
    signal is brought to 0 by a raised cosine over the padding and ``l`` (``r``) more
    samples at the start (end), so the FFT sees no jump where it wraps round; the Hilbert
    transform of a jump decays only like the logarithm of the distance, and without the
    taper two ways of cutting one record into pieces disagreed by 3e-3 of the envelope
    (2.4e-5 with it; tests/receiver/test_long_records.py).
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
    y = sosfiltfilt(sos, y, padlen=0)
    if taper is not None:  # a piece of a record (analytic_pieces): ends smoothly to 0
        for side, extra in enumerate(taper):
            k = min(m + int(extra), y.size // 2)
            ramp = 0.5 - 0.5 * np.cos(np.pi * (np.arange(k) + 0.5) / k)
            if side == 0:
                y[:k] *= ramp
            else:
                y[y.size - k:] *= ramp[::-1]
    z = hilbert(y)
    return z[m:m + x.size]


def analytic_pieces(t: np.ndarray, w: np.ndarray, size: int, t_lo: float, t_hi: float,
                    t_hat: float, piece: int = PIECE
                    ) -> tuple[np.ndarray, np.ndarray]:
    r"""``(grid, z)``: :func:`analytic` of the ``size`` equal cells of the record, computed a
    piece of ``piece`` cells at a time.

    Each piece is filtered and transformed with a margin of :data:`MARGIN` (12) longest
    periods :math:`T_{hi}` of record at each side (where the record has it), the outer half
    of each margin tapered (:func:`analytic`'s ``taper``), and only its own cells are
    kept. The band-pass (2nd order forward and backward, lowest corner :math:`1/(2
    T_{hi})`) has decayed over the margin by far more than the receivers resolve, and the
    taper leaves no jump for the FFT: cutting one record into pieces of 2^12 or 2^13
    cells gives the same signal to 2.4e-5 of its envelope, and the same periods as one
    whole transform to 1e-4 of a period (tests/receiver/test_long_records.py).
    """
    span = float(t[-1]) - float(t[0])
    h = span / size
    margin = int(np.ceil(MARGIN * t_hi / h))
    c = primitive(t, w)
    grid, out = np.empty(size), np.empty(size, dtype=complex)
    for lo in range(0, size, piece):
        hi = min(size, lo + piece)
        a, b = max(0, lo - margin), min(size, hi + margin)
        g, x = cells(t, w, size, a, b, c)
        z = analytic(g, x, t_lo, t_hi, t_hat,
                     taper=(margin // 2 if a > 0 else 0, margin // 2 if b < size else 0))
        grid[lo:hi], out[lo:hi] = g[lo - a:hi - a], z[lo - a:hi - a]
    return grid, out


def record_analytic(t: np.ndarray, w: np.ndarray, t_lo: float, t_hi: float, t_hat: float,
                    h_max: float) -> tuple[np.ndarray, np.ndarray]:
    """``(grid, z)``: the analytic signal of the whole record for periods in ``[t_lo,
    t_hi]`` on its grid refined to a step of at most ``h_max`` (:func:`grid_step`): built
    whole as before where that grid is fine enough, else a piece at a time
    (:func:`analytic_pieces`); empty arrays for fewer than 4 cells."""
    n, m = grid_step(t, h_max)
    if n < 4:
        return np.empty(0), np.empty(0, dtype=complex)
    if m == 1:
        grid, x = uniform(t, w)
        return grid, analytic(grid, x, t_lo, t_hi, t_hat)
    return analytic_pieces(t, w, n * m, t_lo, t_hi, t_hat)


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
