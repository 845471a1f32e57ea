"""Small numeric helpers shared by every stage (one copy each).

Plain numpy and the standard library only, so any module may import this one.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np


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
