r"""Fixed points of two coupled Brusselators in one switching mode, and of a scene.

Adding the :math:`X` and :math:`Y` equations of each gel gives
:math:`r_1(A - X_1) + w_1(S_2 - S_1) = 0` and :math:`r_2(A - X_2) + w_2(S_1 - S_2) = 0`
(:math:`S_i = X_i + Y_i`), hence the line :math:`X_1 = A + c(A - X_2)`,
:math:`c = w_1 r_2/(w_2 r_1)`. For given :math:`X_1, X_2` the two :math:`Y` equations are
linear in :math:`(Y_1, Y_2)` with determinant
:math:`r_1 r_2 X_1^2 X_2^2 + w_1 r_2 X_2^2 + w_2 r_1 X_1^2 > 0`. What is left, the
:math:`X_1` equation times that determinant, is a polynomial of degree at most 5 in
:math:`X_2` on :math:`0 \le X_2 \le A(1+c)/c` (:math:`X_1 \ge 0`); the :math:`Y_i` are then
non-negative automatically. All its real roots there are candidates (companion-matrix roots
plus a sign-change scan of the rational residual on a geometric grid, so a root the
companion matrix misplaces is still bracketed), each is polished by Newton's method on the
full 4-dimensional system, and duplicates are merged. :math:`(A, B/A, A, B/A)` is always
among them. :math:`Q = 0` decouples the gels: the single fixed point :math:`(A, B/A)` each.

In the reduced model a fixed point found in mode :math:`(m_1, m_2)` is *admissible* only if
each gel's :math:`Y_i` lies on its mode's side of :math:`Y^*` (swollen :math:`Y_i \le Y^*`,
deswollen :math:`Y_i \ge Y^*`); the others are virtual and left out.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from hgchan.analysis.oscillators.systems import (MODES, ModeRates, mode_rates, model_jacobian,
                                                 model_rhs)
from hgchan.errors import InputError

if TYPE_CHECKING:
    from hgchan.scenes import Scene

__all__ = ["FixedPoint", "ModelSystem", "fixed_points", "mode_fixed_points", "newton_polish",
           "state_distance"]

#: relative distance below which two fixed points are the same
SAME_STATE = 1e-7
#: residual (relative to the size of the state) accepted from Newton's method
_NEWTON_RESIDUAL = 1e-9


@dataclass(frozen=True)
class FixedPoint:
    """One fixed point of the reduced model in one switching mode.

    Attributes:
        Q: the coupling.
        state: ``(X1, Y1, X2, Y2)``.
        mode: ``(m1, m2)``, 0 swollen, 1 deswollen.
        eigenvalues: of the mode's Jacobian there, sorted by decreasing real part.
        residual: max-norm of the right-hand side there (after Newton).
        admissible: each ``Y_i`` lies on its mode's side of ``Y*``.
        on_threshold: some ``Y_i`` equals ``Y*`` (to 1e-9): a boundary equilibrium, whose
            stability the smooth eigenvalues do not decide alone.
        symmetric: equal to ``(A, B/A, A, B/A)``.
    """

    Q: float
    state: np.ndarray
    mode: tuple[int, int]
    eigenvalues: np.ndarray
    residual: float
    admissible: bool
    on_threshold: bool
    symmetric: bool

    @property
    def max_re(self) -> float:
        """Largest real part of the eigenvalues."""
        return float(np.max(self.eigenvalues.real))

    @property
    def stable(self) -> bool:
        return self.max_re < 0

    def describe(self) -> str:
        X1, Y1, X2, Y2 = self.state
        kind = "symmetric" if self.symmetric else "asymmetric"
        return f"{kind} (X1, Y1, X2, Y2) = ({X1:.4g}, {Y1:.4g}, {X2:.4g}, {Y2:.4g})"

    def to_dict(self) -> dict[str, Any]:
        return {"Q": self.Q, "state": [float(v) for v in self.state], "mode": list(self.mode),
                "max_re": self.max_re, "stable": self.stable, "symmetric": self.symmetric,
                "admissible": self.admissible, "on_threshold": self.on_threshold,
                "residual": self.residual,
                "eigenvalues": [[float(e.real), float(e.imag)] for e in self.eigenvalues]}


def _scale(y: np.ndarray) -> float:
    return 1.0 + float(np.max(np.abs(y)))


def state_distance(a: np.ndarray, b: np.ndarray) -> float:
    """Relative max-distance of two states (0 equal, ~1 unrelated)."""
    return float(np.max(np.abs(a - b) / (np.abs(a) + np.abs(b) + 1e-3)))


def newton_polish(y0: np.ndarray, A: float, B: float, rates: ModeRates,
            max_iter: int = 60) -> tuple[np.ndarray, float, bool]:
    """Newton's method on one mode; ``(state, residual, converged)``."""
    y = np.array(y0, dtype=float)
    for _ in range(max_iter):
        F = model_rhs(y, A, B, rates)
        try:
            dy = np.linalg.solve(model_jacobian(y, A, B, rates), -F)
        except np.linalg.LinAlgError:
            return y, float(np.max(np.abs(F))), False
        if not np.all(np.isfinite(dy)):
            return y, math.inf, False
        y = y + dy
        if np.max(np.abs(dy)) <= 1e-15 * _scale(y):
            break
    res = float(np.max(np.abs(model_rhs(y, A, B, rates))))
    ok = bool(np.all(np.isfinite(y)) and res <= _NEWTON_RESIDUAL * _scale(y)
              and np.all(y >= -1e-12 * _scale(y)))
    return (np.maximum(y, 0.0) if ok else y), res, ok


def _candidates(A: float, B: float, rates: ModeRates) -> list[np.ndarray]:
    """States from the 1-D reduction (module docstring), before Newton polishing."""
    from numpy.polynomial import Polynomial as P
    from scipy.optimize import brentq

    r1, r2, w1, w2 = rates.r1, rates.r2, rates.w1, rates.w2
    sym = np.array([A, B / A, A, B / A])
    if w1 == 0.0 and w2 == 0.0:
        return [sym]
    if w1 <= 0.0 or w2 <= 0.0:
        raise InputError("Q", (w1, w2), "coupling weights of both gels must be positive "
                         "together or zero together")
    c = w1 * r2 / (w2 * r1)
    x2 = P([0.0, 1.0])
    x1 = A + c * (A - x2)
    a11, a22 = -r1 * x1 ** 2 - w1, -r2 * x2 ** 2 - w2
    b1, b2 = -r1 * B * x1, -r2 * B * x2
    det = a11 * a22 - w1 * w2
    y1n = b1 * a22 - w1 * b2
    y2n = a11 * b2 - b1 * w2
    poly = (r1 * (A - (1 + B) * x1) + w1 * (x2 - x1)) * det + r1 * x1 ** 2 * y1n
    hi = A * (1.0 + c) / c
    xs: list[float] = []
    coef = poly.coef
    if np.any(coef != 0):
        poly = P(coef / np.max(np.abs(coef)))
        if poly.trim().degree() > 0:
            for r in poly.trim().roots():
                if (abs(r.imag) <= 1e-6 * max(1.0, abs(r.real))
                        and -1e-9 * hi <= r.real <= hi * (1 + 1e-9)):
                    xs.append(min(max(r.real, 0.0), hi))

        # safety net: sign changes of the rational residual on a geometric grid
        def resid(x):
            return poly(x) / det(x)

        grid = np.concatenate([[0.0], np.geomspace(1e-9 * hi, hi, 3000)])
        vals = resid(grid)
        sign = np.sign(vals)
        for i in np.flatnonzero(sign[:-1] * sign[1:] < 0):
            xs.append(float(brentq(resid, grid[i], grid[i + 1], xtol=1e-15 * hi)))
        xs.extend(float(grid[i]) for i in np.flatnonzero(vals == 0))
    out = [np.array([x1(x), y1n(x) / det(x), x, y2n(x) / det(x)]) for x in xs]
    out.append(sym)  # always a fixed point
    return out


def mode_fixed_points(A: float, B: float, rates: ModeRates) -> list[np.ndarray]:
    """All real non-negative fixed points of one smooth mode, Newton-polished, distinct."""
    found: list[np.ndarray] = []
    for y0 in _candidates(A, B, rates):
        y, _, ok = newton_polish(y0, A, B, rates)
        if ok and not any(state_distance(y, f) < SAME_STATE for f in found):
            found.append(y)
    return sorted(found, key=lambda v: (v[2], v[0]))


def _params(scene: Scene, strain: float | None) -> np.ndarray:
    from hgchan.channel.reduced import ReducedChannel

    return ReducedChannel(scene).parameters(scene.E if strain is None else strain)


class ModelSystem:
    """The reduced model of a scene at one strain, as a function of the coupling Q.

    The rates of each mode come from the compiled kernel's table at Q = 1; the coupling
    weights are linear in Q (for both ``gap`` variants), so the rates at any Q are
    ``(r1, r2, Q w1, Q w2)``.
    """

    def __init__(self, scene: Scene, strain: float | None = None):
        self.scene = scene
        self.A, self.B, self.Y_star = scene.A, scene.B, scene.Y_star
        self.strain = scene.E if strain is None else float(strain)
        p1 = _params(scene.replace(Q=1.0), self.strain)
        self._unit = {m: mode_rates(p1, *m) for m in MODES}
        self.symmetric_state = np.array([self.A, self.B / self.A] * 2)

    @property
    def switching(self) -> bool:
        """Whether the modes differ (the gels respond to Y crossing Y*)."""
        return len(set(self._unit.values())) > 1

    def rates(self, mode: tuple[int, int], Q: float) -> ModeRates:
        u = self._unit[tuple(mode)]
        return ModeRates(u.r1, u.r2, Q * u.w1, Q * u.w2)

    def slowest_rate(self) -> float:
        return min(min(u.r1, u.r2) for u in self._unit.values())

    def rhs(self, y: np.ndarray, mode: tuple[int, int], Q: float) -> np.ndarray:
        return model_rhs(np.asarray(y, float), self.A, self.B, self.rates(mode, Q))

    def jacobian(self, y: np.ndarray, mode: tuple[int, int], Q: float) -> np.ndarray:
        return model_jacobian(np.asarray(y, float), self.A, self.B, self.rates(mode, Q))

    def make(self, y: np.ndarray, mode: tuple[int, int], Q: float) -> FixedPoint:
        ev = np.linalg.eigvals(self.jacobian(y, mode, Q))
        ev = ev[np.lexsort((-ev.imag, -ev.real))]
        res = float(np.max(np.abs(self.rhs(y, mode, Q))))
        ys = self.Y_star
        tol = 1e-9 * max(1.0, ys)
        on = bool(abs(y[1] - ys) <= tol or abs(y[3] - ys) <= tol)
        adm = all((y[1 + 2 * g] <= ys + tol) if mode[g] == 0 else (y[1 + 2 * g] >= ys - tol)
                  for g in (0, 1))
        return FixedPoint(Q=float(Q), state=y, mode=tuple(mode), eigenvalues=ev, residual=res,
                          admissible=adm, on_threshold=on,
                          symmetric=state_distance(y, self.symmetric_state) < 1e-9)

    def fixed_points(self, Q: float, *, include_virtual: bool = False) -> list[FixedPoint]:
        """All fixed points at coupling ``Q`` (admissible ones unless ``include_virtual``)."""
        out: list[FixedPoint] = []
        cache: dict[ModeRates, list[np.ndarray]] = {}
        for mode in MODES:
            rates = self.rates(mode, Q)
            if rates not in cache:
                cache[rates] = mode_fixed_points(self.A, self.B, rates)
            for y in cache[rates]:
                fp = self.make(y, mode, Q)
                if fp.admissible or include_virtual:
                    out.append(fp)
        # identical modes (e.g. Phi_inf = 1, m = inf) give the same state twice: keep one
        unique: list[FixedPoint] = []
        for fp in out:
            if not any(state_distance(fp.state, u.state) < SAME_STATE
                       and self._unit[fp.mode] == self._unit[u.mode] for u in unique):
                unique.append(fp)
        return unique

    def newton(self, y0: np.ndarray, mode: tuple[int, int], Q: float) -> FixedPoint | None:
        """Newton from ``y0``; ``None`` if it fails or leaves the mode's side of ``Y*``."""
        y, _, ok = newton_polish(np.asarray(y0, float), self.A, self.B, self.rates(mode, Q))
        if not ok:
            return None
        fp = self.make(y, mode, Q)
        return fp if fp.admissible else None


def fixed_points(scene: Scene, *, strain: float | None = None,
                 include_virtual: bool = False) -> list[FixedPoint]:
    """All fixed points of the scene's reduced model at its coupling (module docstring).

    Args:
        scene: the scene (its ``coupling`` is Q); :func:`coupled_system_scene` for the
            supplement's system.
        strain: the sender's strain (default the scene's ``E``).
        include_virtual: also return fixed points of a mode that lie on the wrong side of
            ``Y*`` for it (never reached by the switching model).
    """
    return ModelSystem(scene, strain).fixed_points(scene.coupling,
                                                   include_virtual=include_virtual)
