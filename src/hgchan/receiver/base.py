r"""The receiver seam: the observed width of gel 1 -> one period estimate per symbol window.

The receiver sees the width :math:`w(t)` of the receiver gel (the trace itself or, with
measurement noise, camera frames; :func:`hgchan.link.observe_width`) and the measurement
windows :math:`[t_s, t_e)` of the :class:`~hgchan.transmitter.StrainSchedule`. It returns
:class:`WindowPeriods`: per window the periods it measured and one estimate,

.. math::

    \hat T_k = \operatorname{est}\{T_{k,i}\}_{i\ \mathrm{settled}},
    \qquad \text{status} \in \{\text{ok}, \text{unsettled}, \text{inconsistent},
    \text{no-oscillation}\},

with :math:`\hat T_k = \mathrm{nan}` and status ``"no-oscillation"`` where nothing was
measured (an erasure for the decoder, never an exception). The decoder
(:mod:`hgchan.decoder`) turns :math:`\hat T_k` into a symbol; the link
(:func:`hgchan.link.decision_status`) then marks an ``"ok"`` window ``"uncertain"`` when
that decision's confidence is below the protocol's ``uncertain_below``.

How much the receiver trusts a window
-------------------------------------
Every receiver states a relative ``tolerance`` :math:`\epsilon` (default 0.15). A window
whose used periods disagree beyond it,

.. math::

    \max_i \frac{|T_{k,i} - \hat T_k|}{\hat T_k} > \epsilon,

gets status ``"inconsistent"`` (the estimate is still given, flagged; it is never reported
``"ok"``). Each window also carries ``rejected``, the candidate events the receiver threw
away there (for ``zero-crossing``: upward zero crossings of :math:`w - \bar w` the Schmitt
trigger did not confirm, i.e. noise), and a ``quality`` in :math:`[0, 1]`,

.. math::

    q_k = \frac{\#\{i : |T_{k,i} - \hat T_k| \le \epsilon \hat T_k\}}
               {n_{\mathrm{used}}} \cdot \frac{1}{1 + r_k / (n_{\mathrm{used}} + 1)},

the fraction of used periods within the tolerance, discounted by the rejected events
:math:`r_k` per measured period; :math:`q = 0` for ``"no-oscillation"``.

Adding a receiver
-----------------
One new file in this package (or anywhere imported before use) holding one subclass with a
``name``; defining the class registers it, and :func:`make_receiver` and
``hgchan.link.send(..., receiver=NAME)`` then accept that name::

    # src/hgchan/receiver/minima.py
    import numpy as np
    from hgchan.receiver.base import Receiver, WindowPeriod, WindowPeriods

    class MinimaReceiver(Receiver):
        "Periods between the width minima in each window."

        name = "minima"

        def measure(self, t, w, windows):
            out = []
            for k, (start, end) in enumerate(windows):
                ...                                  # marks and periods in [start, end)
                out.append(WindowPeriod(k, start, end, marks, periods, used,
                                        period, spread, status))
            return WindowPeriods(out)

:meth:`Receiver.receive` validates ``t``, ``w`` and the windows (:func:`as_trace`,
:func:`as_windows`) before it calls :meth:`Receiver.measure`, so a subclass gets clean
float arrays. Options are keyword arguments of the constructor (``make_receiver(name,
**options)``); ``settle_periods`` is common to all receivers. Every module of this package
is imported by ``import hgchan.receiver``; keep heavy imports (scipy) inside methods.
Subclasses without their own ``name`` are not registered.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar, Iterator

import numpy as np

from hgchan.errors import InputError
from hgchan.registry import register

__all__ = ["DEFAULT_TOLERANCE", "STATUSES", "Receiver", "check_positive", "estimate",
           "judge_window", "periods_from_events", "WindowPeriod", "WindowPeriods", "as_trace", "as_windows",
           "make_receiver", "receiver_names", "registered_receivers"]

#: what a receiver says about each window
STATUSES = ("ok", "unsettled", "inconsistent", "no-oscillation", "uncertain")

#: default relative tolerance of the periods inside one window (``"inconsistent"`` beyond)
DEFAULT_TOLERANCE = 0.15
_MAD_TO_SIGMA = 1.482602218505602  # 1 / Phi^-1(3/4)

_REGISTRY: dict[str, type[Receiver]] = {}


# --------------------------------------------------------------------------- validation


def as_trace(t: Any, w: Any) -> tuple[np.ndarray, np.ndarray]:
    """Validated float arrays ``(t, w)``: one-dimensional, same length, finite, ``t``
    non-decreasing (a repeated time is a jump). Raises :class:`InputError` naming the field."""
    try:
        t = np.asarray(t, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError("t", t, f"must be an array of numbers ({exc})") from None
    try:
        w = np.asarray(w, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError("w", w, f"must be an array of numbers ({exc})") from None
    if t.ndim != 1:
        raise InputError("t", t.shape, "must be one-dimensional")
    if w.ndim != 1:
        raise InputError("w", w.shape, "must be one-dimensional")
    if t.size != w.size:
        raise InputError("w", (t.size, w.size), "must have as many samples as t (t, w)")
    if not np.all(np.isfinite(t)):
        k = int(np.flatnonzero(~np.isfinite(t))[0])
        raise InputError(f"t[{k}]", float(t[k]), "must be finite")
    if not np.all(np.isfinite(w)):
        k = int(np.flatnonzero(~np.isfinite(w))[0])
        raise InputError(f"w[{k}]", float(w[k]), "must be finite")
    if t.size > 1:
        dec = np.flatnonzero(np.diff(t) < 0)
        if dec.size:
            k = int(dec[0]) + 1
            raise InputError(f"t[{k}]", float(t[k]),
                             f"must be non-decreasing (t[{k - 1}] = {float(t[k - 1])!r})")
    return t, w


def as_windows(windows: Any) -> np.ndarray:
    """Validated ``(n, 2)`` float array of ``[start, end)`` windows (or a schedule's
    ``windows()``). Raises :class:`InputError` naming the field."""
    if hasattr(windows, "windows") and callable(windows.windows):  # a StrainSchedule
        windows = windows.windows()
    try:
        win = np.asarray(windows, dtype=float)
    except (TypeError, ValueError):
        raise InputError("windows", windows, "must be an array of (start, end) pairs") from None
    if win.size == 0:
        return np.empty((0, 2))
    if win.ndim != 2 or win.shape[1] != 2:
        raise InputError("windows", win.shape, "must have shape (n, 2): one (start, end) a row")
    if not np.all(np.isfinite(win)):
        k = int(np.flatnonzero(~np.all(np.isfinite(win), axis=1))[0])
        raise InputError(f"windows[{k}]", win[k].tolist(), "must be finite")
    bad = np.flatnonzero(win[:, 1] < win[:, 0])
    if bad.size:
        k = int(bad[0])
        raise InputError(f"windows[{k}]", win[k].tolist(), "end must not precede start")
    return win


@dataclass(frozen=True)
class WindowPeriod:
    """The period measured in one window.

    Attributes:
        index: position of the window in the list of windows.
        start, end: the window ``[start, end)``.
        crossings: upward crossings inside the window.
        periods: all periods between consecutive crossings inside the window.
        used: the periods the estimate is based on: the settled ones (status ``"ok"``),
            all of them (``"unsettled"``), none (``"no-oscillation"``).
        period: median or mean of ``used``; ``nan`` if there is none.
        spread: scatter of ``used``: 1.4826 * MAD for the median estimator, the sample
            standard deviation for the mean; ``nan`` with fewer than two used periods.
        status: ``"ok"``, ``"unsettled"``, ``"inconsistent"`` or ``"no-oscillation"``.
        rejected: candidate events the receiver discarded in the window (noise).
        quality: trust in the estimate, in [0, 1] (module docstring); 0 for an erasure.
    """

    index: int
    start: float
    end: float
    crossings: np.ndarray
    periods: np.ndarray
    used: np.ndarray
    period: float
    spread: float
    status: str
    rejected: int = 0
    quality: float = float("nan")

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def to_record(self) -> dict[str, Any]:
        """Plain JSON-ready dict; ``nan`` becomes ``None``."""
        def num(x: float) -> float | None:
            return float(x) if np.isfinite(x) else None

        return {
            "index": int(self.index),
            "start": float(self.start),
            "end": float(self.end),
            "crossings": [float(x) for x in self.crossings],
            "periods": [float(x) for x in self.periods],
            "used": [float(x) for x in self.used],
            "period": num(self.period),
            "spread": num(self.spread),
            "status": str(self.status),
            "rejected": int(self.rejected),
            "quality": num(self.quality),
        }


@dataclass(frozen=True)
class WindowPeriods:
    """Per-window period estimates: what the receiver hands the decoder.

    Attributes:
        windows: the measured windows, one :class:`WindowPeriod` each, in order.
        crossings: all upward crossings of the whole record.
        mean_window: the running-mean window that was used (``inf``: global mean).
        track: ``(t, f)``, the instantaneous frequency :math:`f(t)` [1/tau] where the
            receiver has one (``hilbert``, ``pll``), else ``None``.
    """

    windows: list[WindowPeriod]
    crossings: np.ndarray = field(default_factory=lambda: np.empty(0))
    mean_window: float = float("nan")
    track: tuple[np.ndarray, np.ndarray] | None = None

    def __len__(self) -> int:
        return len(self.windows)

    def __iter__(self) -> Iterator[WindowPeriod]:
        return iter(self.windows)

    def __getitem__(self, i: int) -> WindowPeriod:
        return self.windows[i]

    @property
    def periods(self) -> np.ndarray:
        """Period estimate per window (``nan`` where nothing was measured)."""
        return np.array([wp.period for wp in self.windows], dtype=float)

    @property
    def spreads(self) -> np.ndarray:
        return np.array([wp.spread for wp in self.windows], dtype=float)

    @property
    def status(self) -> list[str]:
        return [wp.status for wp in self.windows]

    @property
    def quality(self) -> np.ndarray:
        """Quality score per window, in [0, 1]."""
        return np.array([wp.quality for wp in self.windows], dtype=float)

    @property
    def rejected(self) -> np.ndarray:
        """Rejected candidate events per window."""
        return np.array([wp.rejected for wp in self.windows], dtype=int)

    @property
    def ok(self) -> np.ndarray:
        """Boolean mask of the windows with status ``"ok"``."""
        return np.array([wp.status == "ok" for wp in self.windows], dtype=bool)

    def to_records(self) -> list[dict[str, Any]]:
        """One plain dict per window (floats and lists; ``nan`` as ``None``) for JSON."""
        return [wp.to_record() for wp in self.windows]


# --------------------------------------------------------------------------- the seam


class Receiver:
    """Base class: ``receive(t, w, windows)`` -> :class:`WindowPeriods`.

    Attributes:
        name: registry key (``hgchan.link.send(..., receiver=NAME)``).
        settle_periods: leading periods of each window to leave out of the estimate (the
            oscillation re-synchronises after a strain switch).
        tolerance: relative disagreement of the periods in one window beyond which the
            window is ``"inconsistent"``.
        contract_rtol: the accuracy the receiver states for itself on an exactly periodic
            width (the contract tests in tests/receiver/test_contract.py hold every
            registered receiver to its own figure); a new receiver states its own in its
            file, or keeps the default of exact crossings.

    Args:
        settle_periods: non-negative integer, default 1.
        tolerance: positive number, default :data:`DEFAULT_TOLERANCE`.
    """

    name: ClassVar[str] = ""
    contract_rtol: ClassVar[float] = 1e-9

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        register(_REGISTRY, "receiver", cls)

    def __init__(self, *, settle_periods: int = 1, tolerance: float = DEFAULT_TOLERANCE):
        self.settle_periods = check_settle_periods(settle_periods)
        self.tolerance = check_positive("tolerance", tolerance)

    def receive(self, t: Any, w: Any, windows: Any) -> WindowPeriods:
        """Validate the trace and the windows, then :meth:`measure`."""
        t, w = as_trace(t, w)
        return self.measure(t, w, as_windows(windows))

    def measure(self, t: np.ndarray, w: np.ndarray, windows: np.ndarray) -> WindowPeriods:
        """One :class:`WindowPeriod` per row of ``windows`` (validated float arrays)."""
        raise NotImplementedError


def check_settle_periods(settle_periods: Any) -> int:
    """``settle_periods`` as an int, or :class:`InputError` if not a non-negative integer."""
    if isinstance(settle_periods, bool) or not isinstance(settle_periods, (int, np.integer)):
        raise InputError("settle_periods", settle_periods, "must be a non-negative integer")
    if settle_periods < 0:
        raise InputError("settle_periods", settle_periods, "must be non-negative")
    return int(settle_periods)


def check_positive(field: str, value: Any) -> float:
    """``value`` as a finite positive float, or :class:`InputError` on ``field``."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise InputError(field, value, "must be a positive number") from None
    if not (np.isfinite(x) and x > 0):
        raise InputError(field, value, "must be finite and positive")
    return x


def estimate(p: np.ndarray, estimator: str = "median") -> tuple[float, float]:
    """(estimate, spread) of periods ``p``: median and 1.4826 MAD, or mean and sample std;
    ``nan`` where undefined."""
    if p.size == 0:
        return float("nan"), float("nan")
    if estimator == "median":
        est = float(np.median(p))
        spread = _MAD_TO_SIGMA * float(np.median(np.abs(p - est))) if p.size > 1 else np.nan
    else:
        est = float(np.mean(p))
        spread = float(np.std(p, ddof=1)) if p.size > 1 else np.nan
    return est, float(spread)


def judge_window(index: int, start: float, end: float, crossings: np.ndarray,
                 periods: np.ndarray, settled: np.ndarray, *, tolerance: float,
                 estimator: str = "median", rejected: int = 0,
                 unsettled_ok: bool = False, consistent: bool = True) -> WindowPeriod:
    """The :class:`WindowPeriod` of one window from its periods and which are settled.

    Status: ``"no-oscillation"`` without periods; ``"unsettled"`` if none is settled (the
    estimate then uses all, unless ``unsettled_ok``: a receiver that needs only one period
    per symbol says ``"ok"`` then); ``"inconsistent"`` if a used period deviates from the
    estimate by more than ``tolerance`` (relative), or if the receiver's own consistency
    test failed (``consistent=False``); else ``"ok"``. Quality: module docstring.
    """
    periods = np.asarray(periods, dtype=float)
    if periods.size == 0:
        return WindowPeriod(index, start, end, crossings, periods, np.empty(0), float("nan"),
                            float("nan"), "no-oscillation", int(rejected), 0.0)
    settled = np.asarray(settled, dtype=bool)
    if settled.any():
        status, used = "ok", periods[settled]
    else:
        status, used = ("ok" if unsettled_ok else "unsettled"), periods
    est, spread = estimate(used, estimator)
    within = np.abs(used - est) <= tolerance * est
    if not (within.all() and consistent):
        status = "inconsistent"
    quality = float(within.mean()) / (1.0 + rejected / (used.size + 1.0))
    return WindowPeriod(index, start, end, crossings, periods, used, est, spread, status,
                        int(rejected), quality)


def periods_from_events(events: np.ndarray, windows: np.ndarray, *, settle_periods: int,
                        tolerance: float, settle_time: float = 0.0,
                        estimator: str = "median", candidates: np.ndarray | None = None,
                        mean_window: float = float("nan"),
                        track: tuple[np.ndarray, np.ndarray] | None = None) -> WindowPeriods:
    """Per-window periods between consecutive ``events`` (one per cycle: crossings, or
    the times the phase passes a whole cycle) that both lie in the window.

    Period ``i`` of a window (0-based) is settled if ``i >= settle_periods`` and it starts
    at or after ``start + settle_time``; :func:`judge_window` gives the status.
    ``candidates`` (sorted) are the events considered before rejection: their excess
    over ``events`` in a window is its ``rejected`` count.
    """
    lo = np.searchsorted(events, windows[:, 0], side="left")
    hi = np.searchsorted(events, windows[:, 1], side="left")
    cand = np.empty(0) if candidates is None else candidates
    n_cand = (np.searchsorted(cand, windows[:, 1], side="left")
              - np.searchsorted(cand, windows[:, 0], side="left"))
    out: list[WindowPeriod] = []
    for k in range(windows.shape[0]):
        start, end = float(windows[k, 0]), float(windows[k, 1])
        c = events[lo[k]:hi[k]]
        periods = np.diff(c)
        settled = (np.arange(periods.size) >= settle_periods) & (c[:-1] >= start + settle_time)
        rejected = max(int(n_cand[k]) - c.size, 0) if candidates is not None else 0
        out.append(judge_window(k, start, end, c.copy(), periods, settled,
                                tolerance=tolerance, estimator=estimator, rejected=rejected))
    return WindowPeriods(out, events, float(mean_window), track)


def registered_receivers() -> dict[str, type[Receiver]]:
    """All receivers by name (a copy of the registry)."""
    return dict(_REGISTRY)


def receiver_names() -> list[str]:
    """The registered receiver names, sorted."""
    return sorted(_REGISTRY)


def make_receiver(name: str, **options: Any) -> Receiver:
    """The receiver registered as ``name``, built with ``options``.

    Raises:
        InputError: no receiver has that name (the message lists the known ones).
    """
    cls = _REGISTRY.get(name) if isinstance(name, str) else None
    if cls is None:
        raise InputError("receiver", name,
                         f"unknown receiver; known: {', '.join(receiver_names())}")
    return cls(**options)
