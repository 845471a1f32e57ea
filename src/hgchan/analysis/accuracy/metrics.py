"""How far one rung's result lies from another's: per-window periods, crossing times,
steady periods; and the Pareto front of time against error."""

from __future__ import annotations

import math

import numpy as np

__all__ = ["crossing_error", "pareto_front", "steady_error", "window_error"]


def window_error(p: np.ndarray, ref: np.ndarray) -> tuple[float, int]:
    """Max relative difference of per-window periods where both are finite; count compared."""
    p, ref = np.asarray(p, float), np.asarray(ref, float)
    if p.shape != ref.shape:
        return math.nan, 0
    ok = np.isfinite(p) & np.isfinite(ref)
    if not ok.any():
        return math.nan, 0
    return float(np.max(np.abs(p[ok] / ref[ok] - 1.0))), int(ok.sum())


def crossing_error(c: np.ndarray, ref: np.ndarray) -> float:
    """Max difference of upward crossing times over the reference's median period (nan if
    the counts differ or the reference has fewer than two crossings)."""
    c, ref = np.asarray(c, float), np.asarray(ref, float)
    if c.size != ref.size or ref.size < 2:
        return math.nan
    return float(np.max(np.abs(c - ref)) / np.median(np.diff(ref)))


def pareto_front(times: list[float], errors: list[float]) -> list[int]:
    """Indices of the points no other point beats in both time and error (finite only)."""
    pts = [(t, e, i) for i, (t, e) in enumerate(zip(times, errors))
           if t is not None and e is not None and math.isfinite(t) and math.isfinite(e)]
    front = []
    for t, e, i in pts:
        dominated = any((t2 <= t and e2 <= e) and (t2 < t or e2 < e) for t2, e2, _ in pts)
        if not dominated:
            front.append(i)
    return sorted(front, key=lambda i: times[i])


def steady_error(a: np.ndarray | None, b: np.ndarray | None) -> float:
    """:func:`window_error` of two steady-period arrays (nan if either is missing)."""
    if a is None or b is None:
        return math.nan
    return window_error(a, b)[0]
