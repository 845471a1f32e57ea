"""Small numeric helpers shared by every stage (one copy each).

Plain numpy and the standard library only, so any module may import this one.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

#: the longest simulated time (tau) a command accepts: the reduced model integrates about
#: 10**6 tau in 3 s of CPU (benchmarks), so 10**9 tau is close to an hour; a longer run is
#: almost surely a typo (``--duration 1e300``), refused at once rather than left to run
MAX_DURATION = 1e9
#: the most symbols a command sends in one go (``compare-protocols``, ``compare-receivers``:
#: a fixed count, drawn and held at once): 10**7 symbols of 250 tau are 2.5e9 tau
MAX_SYMBOLS = 10**7


def finite_or_none(x: Any) -> float | None:
    """``float(x)``, or ``None`` where ``x`` is NaN, infinite or missing (JSON-ready).

    >>> finite_or_none(2), finite_or_none(float("nan")), finite_or_none(None)
    (2.0, None, None)
    """
    if x is None:
        return None
    try:
        v = float(x)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def steady_period(crossings: np.ndarray, after: float = -math.inf) -> tuple[float, int]:
    """Median interval between the crossing times later than ``after``.

    Returns ``(period, intervals)``; the period is NaN with fewer than two crossings. The
    median, not the mean, so one missed or extra crossing does not move it.

    >>> steady_period(np.array([0.0, 1.0, 3.0, 5.0, 7.0]), after=0.5)
    (2.0, 3)
    >>> steady_period(np.array([4.0]))
    (nan, 0)
    """
    c = np.asarray(crossings, dtype=float)
    c = c[c > after]
    if c.size < 2:
        return math.nan, 0
    return float(np.median(np.diff(c))), int(c.size - 1)


def bit_labels(radix: int, labels: Any = None) -> np.ndarray:
    """Bits carried by each symbol value: an ``(radix, ceil(log2 radix))`` 0/1 array.

    Args:
        radix: M, the number of symbol values.
        labels: the integer each symbol value carries (a mapping, e.g. Gray); ``None`` is the
            natural binary mapping (value ``d`` carries the bits of ``d``).
    """
    k = max(1, math.ceil(math.log2(radix)))
    values = np.arange(radix) if labels is None else np.asarray(labels, dtype=int)
    if values.shape != (radix,) or np.any(values < 0) or np.any(values >= 2 ** k):
        from hgchan.errors import InputError

        raise InputError("labels", list(np.asarray(labels).tolist()),
                         f"must give one integer in [0, {2 ** k}) per symbol value")
    shifts = np.arange(k - 1, -1, -1)
    return ((values[:, None] >> shifts[None, :]) & 1).astype(np.int8)
