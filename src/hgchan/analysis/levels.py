r"""Level sets that make the most of a strain range (``hgchan analyze levels``).

Channel model, one window at a time: the sender holds strain :math:`E_x`, the receiver
measures a window period whose logarithm is Gaussian about the period law's value,
:math:`\log T \sim N(\log T(E_x), s^2)` with a relative jitter ``s`` (``jitter``: the
measured spread of the period over its mean, e.g. 0.05), or, with ``absolute = True``,
:math:`T \sim N(T(E_x), s^2)` with ``s`` in tau. The period law :math:`T(E)` is any
monotone function; the CLI uses the strong-coupling formula of the scene
(:meth:`hgchan.decoder.FormulaDecoder.period_of_strain`).

For ``M`` equiprobable levels in ``[E_lo, E_hi]`` :func:`optimise_levels` chooses the
strains that maximise the mutual information :math:`I(X;Y)` between level and measured
period (``criterion = "mi"``) or minimise the symbol error rate of the maximum-likelihood
decision (``criterion = "ser"``). Both are computed by quadrature of the definitions on a
fine grid of the output :math:`y` (:func:`level_metrics`):
:math:`I = \frac1M \sum_x \int f_x \log_2 (f_x / \bar f)\,dy` and
:math:`P_e = 1 - \frac1M \int \max_x f_x\,dy`. The optimiser (L-BFGS-B over all ``M``
strains within the range, the end points not held fixed) starts from the levels equally
spaced in strain, in period and in log period, and keeps the best.

Known answers (tests): the information and the error rate improve when two levels move
apart, so for ``M = 2`` the optimum is the range's end points. With equal-variance
Gaussian noise the ML error rate is :math:`\frac1M \sum_{\text{gaps}} 2 Q(g / 2s)`; ``Q``
is convex for positive arguments, so at a fixed total span the sum is least with equal
gaps (Jensen): the optimum is equally spaced in the noise's domain, in period for an
absolute jitter, in log period for a relative one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from hgchan.errors import InputError

__all__ = ["LevelSet", "level_metrics", "optimise_levels"]

CRITERIA = ("mi", "ser")
#: quadrature points of the output grid
GRID_POINTS = 4001


@dataclass(frozen=True)
class LevelSet:
    """A level set and what the channel model gives it (module docstring)."""

    levels: np.ndarray
    periods: np.ndarray
    mutual_information: float
    ser: float
    criterion: str

    def to_record(self) -> dict[str, Any]:
        return {"levels": self.levels.tolist(), "periods": self.periods.tolist(),
                "mutual_information": self.mutual_information, "ser": self.ser,
                "criterion": self.criterion}


def _means(periods: np.ndarray, absolute: bool) -> np.ndarray:
    return periods if absolute else np.log(periods)


def level_metrics(periods: Any, jitter: float, *, absolute: bool = False
                  ) -> tuple[float, float]:
    """Mutual information (bits) and ML symbol error rate of equiprobable levels whose
    mean periods are ``periods`` under the jitter model of the module docstring."""
    T = np.asarray(periods, dtype=float)
    mu = _means(T, absolute)
    s = float(jitter)
    y = np.linspace(mu.min() - 10 * s, mu.max() + 10 * s, GRID_POINTS)
    f = np.exp(-0.5 * ((y[None, :] - mu[:, None]) / s) ** 2) / (s * math.sqrt(2 * math.pi))
    mix = f.mean(axis=0)
    with np.errstate(divide="ignore", invalid="ignore"):
        terms = np.where(f > 0, f * np.log2(f / mix[None, :]), 0.0)
    mi = float(np.trapezoid(terms.sum(axis=0), y)) / T.size
    ser = 1.0 - float(np.trapezoid(f.max(axis=0), y)) / T.size
    return max(mi, 0.0), min(max(ser, 0.0), 1.0)


def _check(M: int, jitter: float, lo: float, hi: float, criterion: str) -> None:
    if not (isinstance(M, (int, np.integer)) and 2 <= M <= 8):
        raise InputError("levels", M, "must be an integer from 2 to 8")
    if not (math.isfinite(jitter) and jitter > 0):
        raise InputError("noise", jitter, "must be a positive number")
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise InputError("range", [lo, hi], "must be two finite strains, low < high")
    if criterion not in CRITERIA:
        raise InputError("criterion", criterion, f"must be one of {', '.join(CRITERIA)}")


def optimise_levels(period_of_strain: Callable[[float], float], M: int, jitter: float,
                    strain_range: tuple[float, float], *, criterion: str = "mi",
                    absolute: bool = False) -> LevelSet:
    """The best ``M`` strains in ``strain_range`` for ``criterion`` (module docstring)."""
    from scipy.optimize import minimize

    lo, hi = (float(v) for v in strain_range)
    _check(M, float(jitter), lo, hi, criterion)
    law = np.vectorize(lambda e: float(period_of_strain(float(e))))
    Tlo, Thi = float(law(lo)), float(law(hi))
    if not (np.isfinite(Tlo) and np.isfinite(Thi) and Tlo > 0 and Thi > 0 and Tlo != Thi):
        raise InputError("range", [lo, hi], "the period law must give two different "
                         "positive periods at its ends")
    grid = np.linspace(lo, hi, 2001)
    Tg = law(grid)
    if not np.all(np.isfinite(Tg)) or not (np.all(np.diff(Tg) > 0) or np.all(np.diff(Tg) < 0)):
        raise InputError("range", [lo, hi], "the period law must be finite and monotone "
                         "on it")
    order = np.argsort(Tg)

    def strain_at(period_values: np.ndarray) -> np.ndarray:  # inverse law on the grid
        return np.interp(period_values, Tg[order], grid[order])

    def cost(x: np.ndarray) -> float:
        mi, ser = level_metrics(law(np.sort(x)), jitter, absolute=absolute)
        return -mi if criterion == "mi" else math.log(max(ser, 1e-300))

    u = np.linspace(0.0, 1.0, M)
    starts = [lo + (hi - lo) * u, strain_at(Tlo + (Thi - Tlo) * u),
              strain_at(np.exp(np.log(Tlo) + (np.log(Thi) - np.log(Tlo)) * u))]
    best = None
    scale = hi - lo
    for x0 in starts:
        res = minimize(lambda z: cost(lo + scale * z), (np.sort(x0) - lo) / scale,
                       method="L-BFGS-B", bounds=[(0.0, 1.0)] * M,
                       options={"ftol": 1e-13, "gtol": 1e-9, "maxiter": 500})
        if best is None or res.fun < best.fun:
            best = res
    levels = np.sort(lo + scale * np.asarray(best.x))
    periods = law(levels)
    mi, ser = level_metrics(periods, jitter, absolute=absolute)
    return LevelSet(levels, periods, mi, ser, criterion)


def evaluate_levels(period_of_strain: Callable[[float], float], levels: Any, jitter: float,
                    *, absolute: bool = False, criterion: str = "mi") -> LevelSet:
    """:class:`LevelSet` of given ``levels`` (e.g. equally spaced, to compare)."""
    E = np.sort(np.asarray(levels, dtype=float))
    periods = np.array([float(period_of_strain(float(e))) for e in E])
    mi, ser = level_metrics(periods, jitter, absolute=absolute)
    return LevelSet(E, periods, mi, ser, criterion)
