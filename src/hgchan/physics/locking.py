r"""Asymptotic periods of two coupled relaxation Brusselators (supplement, "Coupled relaxation
oscillations in :math:`\mathbb{R}^4`").

The system is the supplement's ``coupled_system``: gel 2 reacts a factor :math:`k > 1` faster,
both are coupled symmetrically with strength :math:`Q`, and :math:`\varepsilon = 1/B \ll 1`.
On the slow branch :math:`X_i \approx \varepsilon A`, so :math:`\dot Y_1 \approx A +
Q(Y_2 - Y_1)`, :math:`\dot Y_2 \approx kA + Q(Y_1 - Y_2)`, whose solution is

.. math::

    Y_{1,2}(t) = \frac{Y_{10}(0)+Y_{20}(0)}{2} + \frac{A(k+1)}{2}t
        \mp \frac{A(k-1)}{4Q}\left(1-e^{-2Qt}\right)
        \pm \frac{Y_{10}(0)-Y_{20}(0)}{2}e^{-2Qt}

(:func:`slow_branch`; :math:`Q \to 0` gives :math:`Y_{10}(0) + At` and
:math:`Y_{20}(0) + Akt`).

Fast period :math:`T_2` (:func:`fast_period`): the root of
:math:`Y_{20}(T_2) = Y_{max} = (1+\varepsilon)^2/(4A\varepsilon^2)` with
:math:`Y_{10}(0) = Y_{20}(0) = 2\varepsilon^{-1/2}`; the left side increases strictly with
:math:`T_2`, so the root is unique when :math:`Y_{max} > 2\varepsilon^{-1/2}`.

Gel 1 at the end of the :math:`n`-th fast period (:func:`y_hat`), from the recursion
:math:`\hat Y^{(n)} = a\hat Y^{(n-1)} + b` with :math:`a = (1+e^{-2QT_2})/2`,
:math:`\hat Y^{(0)} = 2\varepsilon^{-1/2}`:

.. math::

    \hat Y^{(n)} = 2\varepsilon^{-1/2} + \left(1 - a^n\right)
        \left[\frac{A(k+1)T_2}{1-e^{-2QT_2}} - \frac{A(k-1)}{2Q}\right].

This is the supplement's closed form with :math:`e^{2QT}(\coth QT - 1) = 2/(1-e^{-2QT})`,
except that the supplement prints :math:`A^2(k-1)/(2Q)` in the last term; the recursion it
states gives :math:`A(k-1)/(2Q)` (the two agree at the supplement's :math:`A = 1`).

Locking ratio (:func:`locking_ratio`): gel 1 is kicked into its fast jump at the end of the
:math:`n`-th fast period when

.. math::

    \hat Y^{(n)} > \frac{A}{Q + 4A^2\varepsilon^2}
        \left[1 + 2(1+k)\varepsilon + (k^2-4k+1)\varepsilon^2\right]

(:func:`locking_threshold`); :math:`T_1 = nT_2` for the lowest such :math:`n`, unless
:math:`\hat Y^{(n)}` would first exceed the uncoupled oscillator's :math:`Y_{max}`, in which case
gel 1 fires on its own and :math:`n = k` (:math:`T_1/T_2 = k` as for uncoupled gels).

Every prediction carries the :class:`Condition` s it rests on, each checked at the given
parameters (:func:`fast_period_conditions`, :func:`strong_coupling_conditions` for the
strong-coupling formula of :mod:`hgchan.physics.periods`); a violated condition does not
raise, it is reported in ``warnings``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from hgchan.errors import InputError

__all__ = [
    "Condition",
    "LockingPrediction",
    "fast_period",
    "fast_period_conditions",
    "locking_ratio",
    "locking_threshold",
    "slow_branch",
    "strong_coupling_conditions",
    "y_hat",
    "y_hat_recursive",
    "y_max",
]

#: :math:`\varepsilon` above which the relaxation asymptotics are flagged as not small
EPS_SMALL = 0.1
#: a ratio below which "a << b" is taken to hold
MUCH_LESS = 0.2


@dataclass(frozen=True)
class Condition:
    """One validity condition of an asymptotic formula, checked at given parameters.

    Attributes:
        name: short identifier (``"eps-small"``).
        holds: whether it holds at the parameters.
        detail: the condition with the numbers, e.g. ``"eps = 0.02 <= 0.1"``.
    """

    name: str
    holds: bool
    detail: str

    def to_dict(self) -> dict[str, object]:
        return {"name": self.name, "holds": self.holds, "detail": self.detail}


def _violations(conditions: tuple[Condition, ...]) -> list[str]:
    return [f"{c.name}: {c.detail}" for c in conditions if not c.holds]


def _positive(name: str, value: float) -> float:
    x = float(value)
    if not (math.isfinite(x) and x > 0):
        raise InputError(name, value, "must be positive and finite")
    return x


def _nonnegative(name: str, value: float) -> float:
    x = float(value)
    if not (math.isfinite(x) and x >= 0):
        raise InputError(name, value, "must be non-negative and finite")
    return x


def y_max(A: float, eps: float) -> float:
    r"""Top of the slow branch, :math:`(1+\varepsilon)^2/(4A\varepsilon^2)` (the fold)."""
    return (1.0 + eps) ** 2 / (4.0 * A * eps * eps)


def _decay_term(Q: float, t):
    r""":math:`(1 - e^{-2Qt})/(4Q)`, with its limit :math:`t/2` at :math:`Q = 0`."""
    t = np.asarray(t, dtype=float)
    if Q == 0.0:
        return 0.5 * t
    return -np.expm1(-2.0 * Q * t) / (4.0 * Q)


def slow_branch(t, Q: float, k: float, A: float, y10: float, y20: float):
    """``(Y10(t), Y20(t))`` on the slow branch from ``Y10(0) = y10``, ``Y20(0) = y20``.

    Exact solution of :math:`\\dot Y_1 = A + Q(Y_2-Y_1)`, :math:`\\dot Y_2 = kA + Q(Y_1-Y_2)`
    (module docstring); ``Q = 0`` gives the uncoupled lines ``y10 + A t``, ``y20 + A k t``.
    """
    Q = _nonnegative("Q", Q)
    t = np.asarray(t, dtype=float)
    mean = 0.5 * (y10 + y20) + 0.5 * A * (k + 1.0) * t
    drift = A * (k - 1.0) * _decay_term(Q, t)
    decay = 0.5 * (y10 - y20) * np.exp(-2.0 * Q * t)
    return mean - drift + decay, mean + drift - decay


def fast_period_conditions(Q: float, k: float, A: float, eps: float) -> tuple[Condition, ...]:
    """The assumptions behind :func:`fast_period` and :func:`locking_ratio`, checked."""
    ym = y_max(A, eps)
    start = 2.0 / math.sqrt(eps)
    return (
        Condition("eps-small", eps <= EPS_SMALL,
                  f"eps = 1/B = {eps:.4g} {'<=' if eps <= EPS_SMALL else '>'} {EPS_SMALL:g} "
                  "(relaxation asymptotics need eps << 1)"),
        Condition("k-greater-than-1", k > 1.0,
                  f"k = {k:.4g} {'>' if k > 1 else '<='} 1 (gel 2 must be the fast oscillator)"),
        Condition("relaxation-branch", ym > start,
                  f"Y_max = (1+eps)^2/(4 A eps^2) = {ym:.4g} "
                  f"{'>' if ym > start else '<='} 2 eps^(-1/2) = {start:.4g}"),
        Condition("weak-coupling", Q <= MUCH_LESS * k,
                  f"Q = {Q:.4g} {'<=' if Q <= MUCH_LESS * k else '>'} {MUCH_LESS:g} k = "
                  f"{MUCH_LESS * k:.4g} (the jump estimate dX2/dt ~ -k X2 needs Q << k)"),
    )


def fast_period(Q: float, k: float, A: float, eps: float) -> float:
    r"""Asymptotic period :math:`T_2` of the fast oscillator (gel 2).

    The root of :math:`Y_{20}(T_2) = (1+\varepsilon)^2/(4A\varepsilon^2)` with
    :math:`Y_{10}(0) = Y_{20}(0) = 2\varepsilon^{-1/2}` (module docstring). At ``Q = 0`` it is
    :math:`(Y_{max} - 2\varepsilon^{-1/2})/(Ak)`. ``nan`` when the root does not exist
    (:math:`Y_{max} \le 2\varepsilon^{-1/2}`); check :func:`fast_period_conditions`.
    """
    Q = _nonnegative("Q", Q)
    k, A, eps = _positive("k", k), _positive("A", A), _positive("eps", eps)
    target = y_max(A, eps) - 2.0 / math.sqrt(eps)
    if not target > 0:
        return math.nan
    if Q == 0.0:
        return target / (A * k)

    def g(T: float) -> float:  # Y20(T) - Y_max, strictly increasing
        return 0.5 * A * (k + 1.0) * T + A * (k - 1.0) * float(_decay_term(Q, T)) - target

    # Y20 grows at least at rate A min(1, k) and at most A max(1, k)
    lo = target / (A * max(1.0, k))
    hi = target / (A * min(1.0, k))
    if g(lo) >= 0:
        return lo
    from scipy.optimize import brentq

    return float(brentq(g, lo, hi, xtol=1e-13 * hi, rtol=1e-15, maxiter=200))


def y_hat(n, Q: float, k: float, A: float, eps: float, T2: float | None = None):
    r""":math:`\hat Y^{(n)}`, gel 1's :math:`Y` at the end of the :math:`n`-th fast period.

    Closed form of the recursion (module docstring); ``T2`` defaults to
    :func:`fast_period`. ``n`` may be an array; :math:`\hat Y^{(0)} = 2\varepsilon^{-1/2}`.
    At ``Q = 0`` it is :math:`2\varepsilon^{-1/2} + nAT_2` (gel 1 grows at rate ``A``).
    """
    Q = _nonnegative("Q", Q)
    if T2 is None:
        T2 = fast_period(Q, k, A, eps)
    n = np.asarray(n, dtype=float)
    start = 2.0 / math.sqrt(eps)
    if Q == 0.0:
        return start + n * A * T2
    one_minus_e = -math.expm1(-2.0 * Q * T2)
    a = 1.0 - 0.5 * one_minus_e
    bracket = A * (k + 1.0) * T2 / one_minus_e - A * (k - 1.0) / (2.0 * Q)
    return start - np.expm1(n * math.log(a)) * bracket


def y_hat_recursive(n: int, Q: float, k: float, A: float, eps: float,
                    T2: float | None = None) -> np.ndarray:
    r""":math:`\hat Y^{(0)}, \dots, \hat Y^{(n)}` by iterating the supplement's
    :math:`Y_{10}^{(m)}(T_2)` with :func:`slow_branch` (a check on :func:`y_hat`)."""
    if T2 is None:
        T2 = fast_period(Q, k, A, eps)
    start = 2.0 / math.sqrt(eps)
    out = [start]
    for _ in range(int(n)):
        y1, _ = slow_branch(T2, Q, k, A, out[-1], start)
        out.append(float(y1))
    return np.array(out)


def locking_threshold(Q: float, k: float, A: float, eps: float) -> float:
    r"""Right side of the locking inequality,
    :math:`A[1 + 2(1+k)\varepsilon + (k^2-4k+1)\varepsilon^2]/(Q + 4A^2\varepsilon^2)`."""
    Q = _nonnegative("Q", Q)
    return (A * (1.0 + 2.0 * (1.0 + k) * eps + (k * k - 4.0 * k + 1.0) * eps * eps)
            / (Q + 4.0 * A * A * eps * eps))


@dataclass(frozen=True)
class LockingPrediction:
    r"""The supplement's prediction of the two periods at one coupling.

    Attributes:
        Q, k, A, eps: the parameters (:math:`\varepsilon = 1/B`).
        T2: asymptotic fast period (:func:`fast_period`).
        n: predicted :math:`T_1/T_2`: an integer when locked, ``k`` when gel 1 fires on its
            own before the coupling kicks it (``uncoupled``).
        T1: :math:`nT_2`.
        threshold: right side of the locking inequality.
        y_hat: :math:`\hat Y^{(1)}, \dots` up to the deciding period.
        uncoupled: ``n = k`` because :math:`\hat Y^{(n)}` passes :math:`Y_{max}` (or never
            reaches the threshold) first.
        conditions: validity conditions, checked.
    """

    Q: float
    k: float
    A: float
    eps: float
    T2: float
    n: float
    T1: float
    threshold: float
    y_hat: tuple[float, ...]
    uncoupled: bool
    conditions: tuple[Condition, ...] = field(default=())

    @property
    def warnings(self) -> list[str]:
        """The violated conditions, one line each."""
        return _violations(self.conditions)

    def to_dict(self) -> dict[str, object]:
        def num(x: float) -> float | None:
            return float(x) if math.isfinite(x) else None

        return {"Q": self.Q, "k": self.k, "A": self.A, "eps": self.eps, "T2": num(self.T2),
                "n": num(self.n), "T1": num(self.T1), "threshold": num(self.threshold),
                "uncoupled": self.uncoupled, "y_hat": [float(y) for y in self.y_hat],
                "conditions": [c.to_dict() for c in self.conditions],
                "warnings": self.warnings}


def locking_ratio(Q: float, k: float, A: float, eps: float, *,
                  n_max: int | None = None) -> LockingPrediction:
    r"""Predicted locking ratio :math:`n = T_1/T_2` and both periods (module docstring).

    The lowest :math:`n \ge 1` with :math:`\hat Y^{(n)} >` :func:`locking_threshold`; if
    :math:`\hat Y^{(n)}` exceeds the uncoupled :math:`Y_{max}` first, or no :math:`n \le`
    ``n_max`` (default :math:`\lceil 4k \rceil + 4`) qualifies, :math:`n = k`.
    """
    Q = _nonnegative("Q", Q)
    k, A, eps = _positive("k", k), _positive("A", A), _positive("eps", eps)
    conditions = fast_period_conditions(Q, k, A, eps)
    T2 = fast_period(Q, k, A, eps)
    threshold = locking_threshold(Q, k, A, eps)
    if not math.isfinite(T2):
        return LockingPrediction(Q, k, A, eps, T2, math.nan, math.nan, threshold, (), False,
                                 conditions)
    if n_max is None:
        n_max = int(math.ceil(4.0 * k)) + 4
    ym = y_max(A, eps)
    values = y_hat(np.arange(1, n_max + 1), Q, k, A, eps, T2)
    n, uncoupled, used = k, True, values
    for i, y in enumerate(values):
        if y > ym:
            used = values[: i + 1]
            break
        if y > threshold:
            n, uncoupled, used = float(i + 1), False, values[: i + 1]
            break
    return LockingPrediction(Q, k, A, eps, T2, n, n * T2, threshold,
                             tuple(float(y) for y in used), uncoupled, conditions)


def strong_coupling_conditions(A: float, B: float, Y_star: float,
                               Q: float | None = None) -> tuple[Condition, ...]:
    r"""Validity conditions of the strong-coupling period formula
    (:func:`hgchan.physics.periods.strong_coupling_period`), checked.

    From the supplement's derivation: the slow branch must pass the threshold,
    :math:`(1+B)^2/(4A) > Y^*`; :math:`\varepsilon = 1/B \ll 1`; the branch must start well
    below the threshold, :math:`\varepsilon^{-1/2} \ll Y^*`; and the gels must be synchronised,
    :math:`Q \gtrsim \varepsilon^2` (checked as :math:`Q \ge 5/B^2` when ``Q`` is given).
    """
    A, B, Y_star = _positive("A", A), _positive("B", B), _positive("Y_star", Y_star)
    eps = 1.0 / B
    ym = (1.0 + B) ** 2 / (4.0 * A)
    root = math.sqrt(B)
    out = [
        Condition("threshold-reached", ym > Y_star,
                  f"(1+B)^2/(4A) = {ym:.4g} {'>' if ym > Y_star else '<='} Y* = {Y_star:.4g}"),
        Condition("eps-small", eps <= EPS_SMALL,
                  f"eps = 1/B = {eps:.4g} {'<=' if eps <= EPS_SMALL else '>'} {EPS_SMALL:g}"),
        Condition("branch-start-below-threshold", root <= MUCH_LESS * Y_star,
                  f"eps^(-1/2) = {root:.4g} {'<=' if root <= MUCH_LESS * Y_star else '>'} "
                  f"{MUCH_LESS:g} Y* = {MUCH_LESS * Y_star:.4g} (needs eps^(-1/2) << Y*)"),
    ]
    if Q is not None:
        Q = _nonnegative("Q", Q)
        need = 5.0 * eps * eps
        out.append(Condition("strong-coupling", Q >= need,
                             f"Q = {Q:.4g} {'>=' if Q >= need else '<'} 5 eps^2 = {need:.4g} "
                             "(synchronised gels need Q >~ eps^2)"))
    return tuple(out)
