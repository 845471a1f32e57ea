r"""The ``zero-crossing`` receiver: upward crossings of the running mean -> periods per window.

The receiver gel's width :math:`w(t)` oscillates (relaxation oscillation: it drops when the
gel deswells and recovers when it reswells). The receiver measures the period of that
oscillation in each measurement window of the :class:`~hgchan.transmitter.StrainSchedule`.

Input samples
-------------
``t`` is non-decreasing and may repeat a time: the reduced model's width is piecewise
constant and a jump at an event time :math:`t_e` is stored as two samples
:math:`(t_e, w^-)`, :math:`(t_e, w^+)`. Between samples the signal is taken as linear, so
every integral below is the trapezoid rule, which is exact for such a piecewise-linear
(or piecewise-constant with jump pairs) record.

Running mean
------------
With the trapezoid primitive :math:`I(\tau) = \int_{t_0}^{\tau} w\,dt` (exact for the
piecewise-linear interpolant, evaluated at any :math:`\tau`, not only at samples), the
running mean at sample :math:`k` is the time-weighted average over a window of length
:math:`W` centred on :math:`t_k`:

.. math::

    \bar w_k = \frac{I(b_k) - I(a_k)}{b_k - a_k},\qquad
    a_k = \operatorname{clip}\!\left(t_k - \tfrac{W}{2},\; t_0,\; \max(t_N - W, t_0)\right),\quad
    b_k = \min(a_k + W,\; t_N).

Near the ends of the record the window keeps its length and is shifted inward instead of
being cut (so it still spans a whole number of periods when :math:`W` does); a record
shorter than :math:`W` uses its global mean.

*Automatic window* (``mean_window=None``): a first pass detects upward crossings of the
constant level :math:`m_0 = (P_{0.1} + P_{99.9})/2` (a robust mid-range) with hysteresis
``max(hysteresis, 0.1)``; the typical period :math:`\hat T` is the median spacing of those
crossings, and :math:`W = 2\hat T`. With fewer than two first-pass crossings there is no
period to measure and the global mean is used (:math:`W = \infty`).

Swing and hysteresis
--------------------
The amplitude scale is one number for the whole record, from time-weighted percentiles
:math:`P_q` of the samples:

.. math::

    s = \max\left(P_{95} - P_{5},\; \tfrac12 (P_{99.9} - P_{0.1})\right).

The first term ignores noise outliers; the second keeps pulse trains whose minority level
occupies less than 5 % of the time measurable; when both vanish (pulses shorter than 0.1 %
of the record) the extremes :math:`\max w - \min w` are used. A global (not running) swing
means a stretch of the record where the gel stops oscillating is not amplified into noise
crossings.

A linear baseline drift (a sensor's creeping zero, :mod:`hgchan.receiver.sensor`) would
widen these global percentiles and shift the envelope away from the running mean at both
ends of the record (a drift of a quarter of the swing confirmed 84 of 349 crossings, of
either sign). The record's time-weighted least-squares line is therefore removed first when it spans
more than :data:`DRIFT_FRACTION` of the detrended swing; a clean message's own line spans
under 0.6 % (measured on six random 60-symbol messages at dtau 60 and 250), so those
records are left untouched. The running mean of a line is the line itself, so the
crossings do not move away from the ends.

The trigger bands come from the record's *actual* swing: the robust envelope
:math:`L = P_1`, :math:`H = P_{99}` (the extremes :math:`\min w`, :math:`\max w` when
these coincide: pulses shorter than 1 % of the record), :math:`S = H - L`. With
:math:`d_k = w_k - \bar w_k` and :math:`h` = ``hysteresis`` (default 0.25),

.. math::

    d_k < -\min\bigl(hS,\; \tfrac12(\bar w_k - L)\bigr) \;(\text{low}),\qquad
    d_k > \min\bigl(hS,\; \tfrac12(H - \bar w_k)\bigr) \;(\text{high}).

For a sinusoid (mean in the middle) both bands are :math:`hS`. For a pulse train of duty
:math:`D` (the receiver gel is swollen only ~5 % of a period at the paper's parameters) the
mean sits :math:`DS` above the low level: arming needs only half of that, while confirming
still needs :math:`hS`, a quarter of the swing, above the mean. Measurement noise of
standard deviation :math:`\sigma` gives a false crossing only by an excursion of about
:math:`(h + D) S / \sigma` standard deviations (6 at :math:`\sigma = 0.05 S`); the
earlier bands, :math:`h` times the distance from the mean to :math:`P_{0.1}`, were about
20x smaller for such pulse trains and let 5 % noise through. The bands are floored at
:math:`10^{-10} S` so that round-off in :math:`\bar w` never counts as a crossing.
A crossing is counted for each transition from "last seen low" to "last seen
high": the trigger is armed by a sample below the low band, and a candidate is confirmed
only by a later sample above the high band before any sample below the low band again.
Among the upward zero crossings of :math:`d` between the arming sample and the confirming
sample, the last one is taken: the segment :math:`d_j < 0 \le d_{j+1}` with

.. math::

    t_c = t_j + (t_{j+1} - t_j)\,\frac{-d_j}{d_{j+1} - d_j},

which for a jump pair (:math:`t_{j+1} = t_j`) is exactly the jump time. Measurement noise
with :math:`\sigma \ll h s` therefore cannot produce extra crossings. Everything is
vectorised (sorting, ``searchsorted``, cumulative sums); :math:`10^5` samples take
milliseconds.

Periods per window
------------------
Crossings are found once over the whole record. For window :math:`[t_s, t_e)` the periods
are the differences of consecutive crossings that both lie in the window. Period :math:`i`
(0-based, in the window) starts at crossing :math:`c_i`; it is *settled* if
:math:`i \ge` ``settle_periods`` and :math:`c_i \ge t_s +` ``settle_time`` (the oscillation
re-synchronises after a strain switch). The estimate is the median (or mean) of the settled
periods: status ``"ok"``, or ``"inconsistent"`` if one of them deviates from the estimate by
more than ``tolerance`` (:func:`hgchan.receiver.base.judge_window`). If every period lies in
the settling part the estimate uses all of them and the status is ``"unsettled"``; with fewer
than two crossings in the window the status is ``"no-oscillation"`` and the period is
``nan``. Neither case raises. ``rejected`` counts the upward zero crossings of :math:`d` in
the window that the trigger did not confirm.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from hgchan.errors import InputError
from hgchan.receiver.base import (
    DEFAULT_TOLERANCE,
    Receiver,
    WindowPeriod,
    WindowPeriods,
    as_trace,
    as_windows,
    periods_from_events,
)

__all__ = ["DEFAULT_HYSTERESIS", "ESTIMATORS", "ZeroCrossingReceiver", "find_upward_crossings",
           "integral_at", "measure_periods", "running_mean", "swing", "trigger_crossings"]

ESTIMATORS = ("median", "mean")

_MIN_HYSTERESIS = 1e-10  # relative to the swing: keeps round-off of the mean from counting
#: a record's least-squares line is removed when it spans more than this of the swing
DRIFT_FRACTION = 0.1
_FIRST_PASS_HYSTERESIS = 0.1
DEFAULT_HYSTERESIS = 0.25


# --------------------------------------------------------------------------- validation


def _check_hysteresis(hysteresis: Any) -> float:
    try:
        h = float(hysteresis)
    except (TypeError, ValueError):
        raise InputError("hysteresis", hysteresis, "must be a number in [0, 0.5)") from None
    if not 0.0 <= h < 0.5:
        raise InputError("hysteresis", hysteresis, "must lie in [0, 0.5)")
    return h


def _check_mean_window(mean_window: Any) -> float | None:
    if mean_window is None:
        return None
    try:
        mw = float(mean_window)
    except (TypeError, ValueError):
        raise InputError("mean_window", mean_window, "must be a positive number or None") from None
    if not mw > 0:  # also rejects nan
        raise InputError("mean_window", mean_window, "must be positive (or None for automatic)")
    return mw


# --------------------------------------------------------------------------- building blocks


def record_primitive(t: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Cumulative trapezoid integral at the samples (zero-length intervals add nothing)."""
    c = np.empty_like(w)
    c[0] = 0.0
    np.cumsum(0.5 * (w[1:] + w[:-1]) * np.diff(t), out=c[1:])
    return c


def primitive_at(t: np.ndarray, w: np.ndarray, c: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """Exact integral of the linear interpolant of (t, w) from t[0] to tau (clipped)."""
    n = t.size
    # last sample with t_i <= tau: for an interior tau, interval i has positive length
    i = np.clip(np.searchsorted(t, tau, side="right") - 1, 0, n - 2)
    dt_int = t[i + 1] - t[i]
    safe = np.where(dt_int > 0, dt_int, 1.0)
    slope = np.where(dt_int > 0, (w[i + 1] - w[i]) / safe, 0.0)
    x = np.clip(tau - t[i], 0.0, dt_int)
    out = c[i] + x * (w[i] + 0.5 * slope * x)
    out = np.where(tau >= t[-1], c[-1], out)
    return np.where(tau <= t[0], 0.0, out)


def _running_mean(t: np.ndarray, w: np.ndarray, window: float) -> np.ndarray:
    t0, tn = t[0], t[-1]
    c = record_primitive(t, w)
    if not window < tn - t0:  # includes inf: the whole record
        return np.full_like(w, c[-1] / (tn - t0))
    a = np.clip(t - 0.5 * window, t0, tn - window)
    b = np.minimum(a + window, tn)
    return (primitive_at(t, w, c, b) - primitive_at(t, w, c, a)) / (b - a)


def _weighted_percentiles(t: np.ndarray, w: np.ndarray, qs: np.ndarray) -> np.ndarray:
    """Percentiles (in %) of the sample values, each sample weighted by its trapezoid time."""
    dt = np.diff(t)
    weight = np.zeros_like(w)
    weight[:-1] += 0.5 * dt
    weight[1:] += 0.5 * dt
    if not weight.sum() > 0:
        weight = np.ones_like(w)
    order = np.argsort(w, kind="stable")
    cum = np.cumsum(weight[order])
    cum /= cum[-1]
    idx = np.searchsorted(cum, np.asarray(qs, dtype=float) / 100.0, side="left")
    return w[order][np.clip(idx, 0, w.size - 1)]


def _swing(t: np.ndarray, w: np.ndarray) -> tuple[float, float]:
    """(swing, robust mid-range) of a validated trace."""
    p01, p5, p95, p999 = _weighted_percentiles(t, w, np.array([0.1, 5.0, 95.0, 99.9]))
    s = max(float(p95 - p5), 0.5 * float(p999 - p01))
    if s == 0.0:
        # pulses shorter than 0.1 % of the record (a gel that barely crosses Y*): the
        # percentiles see one level only; a noise-free record's extremes are exact
        lo, hi = float(np.min(w)), float(np.max(w))
        return hi - lo, 0.5 * (lo + hi)
    return s, 0.5 * float(p01 + p999)


def _schmitt(t: np.ndarray, d: np.ndarray, band: float | np.ndarray,
             band_high: float | np.ndarray | None = None) -> np.ndarray:
    """Confirmed upward zero crossings of d with a Schmitt trigger.

    The trigger arms below ``-band`` and confirms above ``band_high`` (default ``band``);
    both may be arrays (one band per sample).
    """
    return _schmitt_candidates(t, d, band, band_high)[0]


def _upward_zeros(t: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Times of every upward zero crossing of d (the trigger's candidates)."""
    up = np.flatnonzero((d[:-1] < 0) & (d[1:] >= 0))
    d0, d1 = d[up], d[up + 1]
    return t[up] + (t[up + 1] - t[up]) * (-d0 / (d1 - d0))


def _schmitt_candidates(t: np.ndarray, d: np.ndarray, band: float | np.ndarray,
                        band_high: float | np.ndarray | None = None
                        ) -> tuple[np.ndarray, np.ndarray]:
    """(confirmed crossings, all candidate upward zero crossings) of d."""
    high = band if band_high is None else band_high
    state = np.zeros(d.size, dtype=np.int8)
    state[d < -band] = -1
    state[d > high] = 1
    nz = np.flatnonzero(state)
    candidates = _upward_zeros(t, d) if d.size > 1 else np.empty(0)
    if nz.size < 2:
        return np.empty(0), candidates
    sn = state[nz]
    k = np.flatnonzero((sn[:-1] == -1) & (sn[1:] == 1))
    if k.size == 0:
        return np.empty(0), candidates
    arm, confirm = nz[k], nz[k + 1]
    up = np.flatnonzero((d[:-1] < 0) & (d[1:] >= 0))  # segment j -> j+1
    j = up[np.searchsorted(up, confirm, side="left") - 1]
    assert np.all(j >= arm)  # d[arm] < 0 < d[confirm]: a zero crossing lies between
    d0, d1 = d[j], d[j + 1]
    return t[j] + (t[j + 1] - t[j]) * (-d0 / (d1 - d0)), candidates


def _auto_window(t: np.ndarray, w: np.ndarray, s: float, mid: float, h: float) -> float:
    first = _schmitt(t, w - mid, max(h, _FIRST_PASS_HYSTERESIS) * s)
    if first.size < 2:
        return float("inf")
    return 2.0 * float(np.median(np.diff(first)))


def _envelope(t: np.ndarray, w: np.ndarray) -> tuple[float, float]:
    """Robust (low, high) levels: time-weighted P1 and P99, the extremes if they coincide."""
    lo, hi = (float(x) for x in _weighted_percentiles(t, w, np.array([1.0, 99.0])))
    if not hi > lo:
        lo, hi = float(np.min(w)), float(np.max(w))
    return lo, hi


def _detrended(t: np.ndarray, w: np.ndarray) -> np.ndarray:
    """``w`` less its least-squares line where that spans more than
    :data:`DRIFT_FRACTION` of the detrended swing (module docstring), else ``w``."""
    tc = t - 0.5 * (t[0] + t[-1])
    # time weights (trapezoid rule): jump pairs and bursts of samples count by the time
    # they cover, not by their number
    wt = 0.5 * (np.diff(tc, prepend=tc[0]) + np.diff(tc, append=tc[-1]))
    if not wt.sum() > 0:
        return w
    tm = float(np.dot(wt, tc)) / float(wt.sum())
    var = float(np.dot(wt, (tc - tm) ** 2))
    if not var > 0:
        return w
    slope = float(np.dot(wt, (tc - tm) * w)) / var
    line = slope * (tc - tm)
    rest = w - line
    s = _swing(t, rest)[0]
    if not abs(slope) * (t[-1] - t[0]) > DRIFT_FRACTION * s:
        return w
    return rest


def _crossings(t: np.ndarray, w: np.ndarray, mean_window: float | None,
               h: float, detrend: bool = True) -> tuple[np.ndarray, float, np.ndarray]:
    """Crossings, the mean window used and the trigger's candidates, for a validated trace."""
    none = np.empty(0)
    if t.size < 2 or not t[-1] > t[0]:
        return none, float("nan") if mean_window is None else mean_window, none
    if detrend:
        w = _detrended(t, w)
    s, mid = _swing(t, w)
    if not s > 0:  # constant signal (up to isolated glitches)
        return none, float("inf") if mean_window is None else mean_window, none
    w0 = w - mid  # integrate around zero: less round-off in the primitive
    window = _auto_window(t, w0, s, 0.0, h) if mean_window is None else mean_window
    mean = _running_mean(t, w0, window)
    d = w0 - mean
    # Bands from the record's actual swing (module docstring): h S, but never more than
    # half the way from the running mean to the envelope on that side, so a pulse train
    # whose mean sits close to one level still arms.
    p_lo, p_hi = _envelope(t, w0)
    big = p_hi - p_lo
    floor = _MIN_HYSTERESIS * s
    band_low = np.maximum(np.minimum(h * big, 0.5 * (mean - p_lo)), floor)
    band_high = np.maximum(np.minimum(h * big, 0.5 * (p_hi - mean)), floor)
    if h == 0:
        band_low = band_high = floor
    crossings, candidates = _schmitt_candidates(t, d, band_low, band_high)
    return crossings, window, candidates


# --------------------------------------------------------------------------- public API


def trigger_crossings(t: np.ndarray, w: np.ndarray, hysteresis: float = DEFAULT_HYSTERESIS,
                      mean_window: float | None = None
                      ) -> tuple[np.ndarray, float, np.ndarray]:
    """``(crossings, mean window used, candidates)`` of a validated trace: the confirmed
    crossings and every upward zero crossing of :math:`w - \bar w` the trigger considered
    (for other receivers; :func:`find_upward_crossings` is the checked public form)."""
    return _crossings(t, w, mean_window, hysteresis)


def integral_at(t: np.ndarray, w: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """Exact integral of the piecewise-linear record from ``t[0]`` to each ``tau``
    (clipped to the record), for a validated trace of at least two samples."""
    return primitive_at(t, w, record_primitive(t, w), np.asarray(tau, dtype=float))


def swing(t: Any, w: Any) -> float:
    """Robust amplitude :math:`\\max(P_{95}-P_5, (P_{99.9}-P_{0.1})/2)` (time-weighted)."""
    t, w = as_trace(t, w)
    if t.size == 0:
        return float("nan")
    return _swing(t, w)[0]


def running_mean(t: Any, w: Any, mean_window: float) -> np.ndarray:
    """Time-weighted centred moving average of ``w`` at the sample times (see module doc)."""
    t, w = as_trace(t, w)
    mw = _check_mean_window(mean_window)
    if mw is None:
        raise InputError("mean_window", None, "must be a positive number")
    if t.size < 2 or not t[-1] > t[0]:
        return w.copy()
    return _running_mean(t, w, mw)


def find_upward_crossings(
    t: Any,
    w: Any,
    *,
    mean_window: float | None = None,
    hysteresis: float = DEFAULT_HYSTERESIS,
    detrend: bool = True,
) -> np.ndarray:
    """Times at which ``w`` crosses its running mean upward (Schmitt-triggered).

    Args:
        t: sample times, non-decreasing; a repeated time is a jump (value before, after).
        w: samples, same length as ``t``.
        mean_window: length of the centred running-mean window; ``None`` picks two typical
            periods from a first pass at the robust mid-range (see the module docstring).
        hysteresis: the trigger bands as a fraction of the record's robust swing
            :math:`P_{99} - P_1`, in [0, 0.5) (module docstring).
        detrend: remove a sensor's linear drift first (module docstring); False for a
            signal with no sensor, such as a concentration whose start is a transient
            (the least-squares line of a transient is no drift).

    Returns:
        Increasing array of crossing times, linearly interpolated between the bracketing
        samples (exact at a jump pair). Empty for a constant or non-oscillating signal.
    """
    t, w = as_trace(t, w)
    h = _check_hysteresis(hysteresis)
    mw = _check_mean_window(mean_window)
    return _crossings(t, w, mw, h, bool(detrend))[0]




def measure_periods(
    t: Any,
    w: Any,
    windows: Any,
    *,
    settle_periods: int = 1,
    settle_time: float = 0.0,
    mean_window: float | None = None,
    hysteresis: float = DEFAULT_HYSTERESIS,
    estimator: str = "median",
    tolerance: float = DEFAULT_TOLERANCE,
) -> WindowPeriods:
    """One period estimate per measurement window (the ``zero-crossing`` receiver).

    Args:
        t, w: the receiver gel's width samples (see :func:`find_upward_crossings`).
        windows: array of shape ``(n, 2)`` of ``[start, end)`` (or a ``StrainSchedule``,
            whose ``windows()`` is used).
        settle_periods: leading periods of each window to skip.
        settle_time: also skip periods that start before ``start + settle_time``.
        mean_window, hysteresis: passed to the crossing detector (run once on the record).
        estimator: ``"median"`` or ``"mean"`` of the settled periods.
        tolerance: relative disagreement of the used periods beyond which a window is
            ``"inconsistent"``.

    Returns:
        :class:`WindowPeriods`; windows without a full period get status
        ``"no-oscillation"`` and period ``nan`` (never an exception).
    """
    t, w = as_trace(t, w)
    win = as_windows(windows)
    receiver = ZeroCrossingReceiver(settle_periods=settle_periods, settle_time=settle_time,
                                    mean_window=mean_window, hysteresis=hysteresis,
                                    estimator=estimator, tolerance=tolerance)
    return receiver.measure(t, w, win)


class ZeroCrossingReceiver(Receiver):
    """Periods between Schmitt-triggered upward crossings of the running mean (module doc).

    Args:
        settle_periods: leading periods of each window to skip.
        settle_time: also skip periods that start before ``start + settle_time``.
        mean_window: running-mean window; ``None`` picks two typical periods.
        hysteresis: trigger band as a fraction of the robust swing, [0, 0.5).
        estimator: ``"median"`` or ``"mean"`` of the settled periods.
        tolerance: relative disagreement beyond which a window is ``"inconsistent"``.
    """

    name = "zero-crossing"

    def __init__(self, *, settle_periods: int = 1, settle_time: float = 0.0,
                 mean_window: float | None = None, hysteresis: float = DEFAULT_HYSTERESIS,
                 estimator: str = "median", tolerance: float = DEFAULT_TOLERANCE):
        self.hysteresis = _check_hysteresis(hysteresis)
        self.mean_window = _check_mean_window(mean_window)
        super().__init__(settle_periods=settle_periods, tolerance=tolerance)
        try:
            st = float(settle_time)
        except (TypeError, ValueError):
            raise InputError("settle_time", settle_time,
                             "must be a non-negative number") from None
        if not (np.isfinite(st) and st >= 0):
            raise InputError("settle_time", settle_time, "must be finite and non-negative")
        if estimator not in ESTIMATORS:
            raise InputError("estimator", estimator, f"must be one of {', '.join(ESTIMATORS)}")
        self.settle_time = st
        self.estimator = estimator

    def measure(self, t: np.ndarray, w: np.ndarray, windows: np.ndarray) -> WindowPeriods:
        crossings, used_window, candidates = _crossings(t, w, self.mean_window,
                                                        self.hysteresis)
        return periods_from_events(crossings, windows, settle_periods=self.settle_periods,
                                   tolerance=self.tolerance, settle_time=self.settle_time,
                                   estimator=self.estimator, candidates=candidates,
                                   mean_window=used_window)
