r"""Fixed points, their stability and the death of the oscillation of two coupled
Brusselators (``hgchan analyze stability``).

Two systems are analysed with the same code, because the first is a special case of the
second:

- the supplement's ``coupled_system`` (rate ratio :math:`k` on gel 2, symmetric coupling
  :math:`Q`, unresponsive gels) is exactly the reduced channel of
  :func:`coupled_system_scene` (``rate_law = "constant"``, ``kappa2 = k``, ``Phi_inf = 1``,
  ``E = 0`` and a threshold :math:`Y^*` so high that the gels never switch);
- the hgchan reduced model of any scene (DESIGN.md §3), whose right-hand side is smooth in
  each of the four switching modes :math:`(m_1, m_2)`.

In one mode both are

.. math::

    \dot X_i = r_i R_X(X_i, Y_i) + w_i (X_j - X_i), \qquad
    \dot Y_i = r_i R_Y(X_i, Y_i) + w_i (Y_j - Y_i),

with rates and coupling weights :math:`(r_1, r_2, w_1, w_2)` read from the kernel's mode
table (:func:`mode_rates`; ``coupled_system``: :math:`(1, k, Q, Q)`).

Fixed points (:func:`fixed_points`)
-----------------------------------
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

Stability and thresholds (:func:`stability_analysis`)
-----------------------------------------------------
Eigenvalues of the mode's Jacobian (:func:`model_jacobian`, equal to the kernel's
``jac_pure``, tested) at each fixed point; a fixed point is stable when
:math:`\max \operatorname{Re}\lambda < 0`. Fixed points are followed over a logarithmic
grid in :math:`Q` as branches (:func:`track_branches`): wherever the sets at neighbouring
grid values do not pair up unambiguously (near folds and where branches cross, e.g. the
transcritical crossing with :math:`(A, B/A)`), the grid is refined by bisection, and the
sets are chained by secant prediction and minimal-distance assignment. Each change of
stability along a branch
(:math:`\max \operatorname{Re}\lambda` crossing 0: Hopf if the critical pair is complex,
real otherwise) and each branch end inside the grid (a fold: two fixed points merge; or a
border collision with :math:`Y^*`) is located by bisection in :math:`Q` to a relative
tolerance ``q_tol``.

Simulation (:func:`amplitude_sweep`)
------------------------------------
The peak-to-peak amplitude of :math:`Y_1` after a settling time, with the compiled RODAS4
reduced channel, over the same grid: from rest at every :math:`Q`, and sweeping :math:`Q` up
and down, each run continuing from the previous run's end state (``initial_state``), which
exposes coexisting attractors (hysteresis). A run is oscillating if its late amplitude
exceeds ``amp_tol`` times the size of the state; a resting end state is matched to the
nearest fixed point. Each change of behaviour along a sweep is refined by bisection, each
trial continuing from the last oscillating state.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

from hgchan.errors import InputError

if TYPE_CHECKING:
    from hgchan.scenes import Scene

__all__ = [
    "Branch",
    "FixedPoint",
    "ModeRates",
    "StabilityAnalysis",
    "SweepPoint",
    "Threshold",
    "Transition",
    "amplitude_sweep",
    "bisect",
    "ModelSystem",
    "kernel_jacobian",
    "kernel_rhs",
    "track_branches",
    "coupled_jacobian",
    "coupled_rhs",
    "coupled_system_scene",
    "fixed_points",
    "mode_rates",
    "model_jacobian",
    "model_rhs",
    "simulate_state",
    "stability_analysis",
]

#: threshold used by :func:`coupled_system_scene`: far above any Y the oscillators reach
NO_SWITCH_Y_STAR = 1e4
#: relative distance below which two fixed points are the same
_SAME = 1e-7
#: residual (relative to the size of the state) accepted from Newton's method
_NEWTON_RESIDUAL = 1e-9


# --------------------------------------------------------------------------- the systems

def coupled_system_scene(A: float = 1.0, B: float = 50.0, k: float = 10.0, Q: float = 0.0,
                         *, Y_star: float = NO_SWITCH_Y_STAR, **changes: Any) -> Scene:
    """The supplement's ``coupled_system`` as a reduced-channel scene.

    ``rate_law = "constant"``, ``kappa1 = 1``, ``kappa2 = k``, ``Phi_inf = 1``, ``E = 0`` and
    ``Y_star`` (default 1e4) above every Y reached, so the gels never switch: the kernel's
    right-hand side and Jacobian are then exactly eq. ``coupled_system`` (tested).
    """
    from hgchan.scenes import Scene

    data = dict(name="coupled-system",
                description=f"supplement's coupled_system: A={A:g}, B={B:g}, k={k:g}",
                A=A, B=B, Q=Q, kappa1=1.0, kappa2=k, Phi_inf=1.0, E=0.0, m=math.inf,
                rate_law="constant", Y_star=Y_star)
    data.update(changes)
    return Scene(**data)


def coupled_rhs(y: Sequence[float], A: float, B: float, k: float, Q: float) -> np.ndarray:
    """Right-hand side of the supplement's eq. ``coupled_system`` (plain numpy)."""
    X1, Y1, X2, Y2 = (float(v) for v in y)
    return np.array([
        A + X1 * X1 * Y1 - (1 + B) * X1 + Q * (X2 - X1),
        B * X1 - X1 * X1 * Y1 + Q * (Y2 - Y1),
        k * (A + X2 * X2 * Y2 - (1 + B) * X2) + Q * (X1 - X2),
        k * (B * X2 - X2 * X2 * Y2) + Q * (Y1 - Y2),
    ])


def coupled_jacobian(y: Sequence[float], A: float, B: float, k: float,
                     Q: float) -> np.ndarray:
    """Jacobian of :func:`coupled_rhs`; at :math:`(A, B/A, A, B/A)` the supplement's matrix."""
    X1, Y1, X2, Y2 = (float(v) for v in y)
    return np.array([
        [2 * X1 * Y1 - (1 + B) - Q, X1 * X1, Q, 0.0],
        [B - 2 * X1 * Y1, -X1 * X1 - Q, 0.0, Q],
        [Q, 0.0, k * (2 * X2 * Y2 - (1 + B)) - Q, k * X2 * X2],
        [0.0, Q, k * (B - 2 * X2 * Y2), -k * X2 * X2 - Q],
    ])


@dataclass(frozen=True)
class ModeRates:
    """Reaction multipliers ``r1, r2`` and coupling weights ``w1, w2`` of one mode."""

    r1: float
    r2: float
    w1: float
    w2: float


def mode_rates(params: np.ndarray, m1: int, m2: int) -> ModeRates:
    """The rates of mode ``(m1, m2)`` from a kernel parameter vector
    (:meth:`hgchan.channel.reduced.ReducedChannel.parameters`)."""
    from hgchan.channel import _reduced_kernel as kern

    base = kern.P_TABLE + 4 * (2 * int(m1) + int(m2))
    return ModeRates(*(float(v) for v in params[base:base + 4]))


def model_rhs(y: np.ndarray, A: float, B: float, rates: ModeRates) -> np.ndarray:
    """Right-hand side of one smooth mode (numpy; equals the kernel's ``rhs_pure``)."""
    X1, Y1, X2, Y2 = y
    q1, q2 = X1 * X1 * Y1, X2 * X2 * Y2
    r1, r2, w1, w2 = rates.r1, rates.r2, rates.w1, rates.w2
    return np.array([r1 * (A + q1 - (1 + B) * X1) + w1 * (X2 - X1),
                     r1 * (B * X1 - q1) + w1 * (Y2 - Y1),
                     r2 * (A + q2 - (1 + B) * X2) + w2 * (X1 - X2),
                     r2 * (B * X2 - q2) + w2 * (Y1 - Y2)])


def model_jacobian(y: np.ndarray, A: float, B: float, rates: ModeRates) -> np.ndarray:
    """Jacobian of :func:`model_rhs` (equals the kernel's ``jac_pure``)."""
    X1, Y1, X2, Y2 = y
    r1, r2, w1, w2 = rates.r1, rates.r2, rates.w1, rates.w2
    return np.array([
        [r1 * (2 * X1 * Y1 - (1 + B)) - w1, r1 * X1 * X1, w1, 0.0],
        [r1 * (B - 2 * X1 * Y1), -r1 * X1 * X1 - w1, 0.0, w1],
        [w2, 0.0, r2 * (2 * X2 * Y2 - (1 + B)) - w2, r2 * X2 * X2],
        [0.0, w2, r2 * (B - 2 * X2 * Y2), -r2 * X2 * X2 - w2],
    ])


def kernel_jacobian(y: np.ndarray, params: np.ndarray, m1: int, m2: int) -> np.ndarray:
    """The compiled kernel's Jacobian ``jac_pure`` in mode ``(m1, m2)``."""
    from hgchan.channel import _reduced_kernel as kern

    J = np.empty((4, 4))
    kern.jac_pure(np.ascontiguousarray(y, dtype=float), params, int(m1), int(m2), J)
    return J


def kernel_rhs(y: np.ndarray, params: np.ndarray, m1: int, m2: int) -> np.ndarray:
    """The compiled kernel's right-hand side ``rhs_pure`` in mode ``(m1, m2)``."""
    from hgchan.channel import _reduced_kernel as kern

    out = np.empty(4)
    kern.rhs_pure(np.ascontiguousarray(y, dtype=float), params, int(m1), int(m2), out)
    return out


# --------------------------------------------------------------------------- fixed points

MODES: tuple[tuple[int, int], ...] = ((0, 0), (0, 1), (1, 0), (1, 1))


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


def _distance(a: np.ndarray, b: np.ndarray) -> float:
    """Relative max-distance of two states (0 equal, ~1 unrelated)."""
    return float(np.max(np.abs(a - b) / (np.abs(a) + np.abs(b) + 1e-3)))


def _newton(y0: np.ndarray, A: float, B: float, rates: ModeRates,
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
        y, _, ok = _newton(y0, A, B, rates)
        if ok and not any(_distance(y, f) < _SAME for f in found):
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
                          symmetric=_distance(y, self.symmetric_state) < 1e-9)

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
            if not any(_distance(fp.state, u.state) < _SAME
                       and self._unit[fp.mode] == self._unit[u.mode] for u in unique):
                unique.append(fp)
        return unique

    def newton(self, y0: np.ndarray, mode: tuple[int, int], Q: float) -> FixedPoint | None:
        """Newton from ``y0``; ``None`` if it fails or leaves the mode's side of ``Y*``."""
        y, _, ok = _newton(np.asarray(y0, float), self.A, self.B, self.rates(mode, Q))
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


# --------------------------------------------------------------------------- bisection

def bisect(predicate, lo: float, hi: float, *, rtol: float = 1e-4, p_lo: bool | None = None,
           max_iter: int = 200) -> tuple[float, float, int]:
    """Bisect (geometrically when ``lo > 0``) until ``hi - lo <= rtol * hi``.

    ``predicate(lo) != predicate(hi)`` is assumed; ``p_lo`` is ``predicate(lo)`` if known
    (else evaluated once). Returns the final bracket ``(lo, hi)`` (``predicate`` keeps its
    end values) and the number of evaluations.
    """
    if not 0 <= lo < hi:
        raise InputError("bisect", (lo, hi), "needs 0 <= lo < hi")
    n = 0
    if p_lo is None:
        p_lo = bool(predicate(lo))
        n += 1
    while hi - lo > rtol * hi and n < max_iter:
        mid = _mid(lo, hi)
        n += 1
        if bool(predicate(mid)) == p_lo:
            lo = mid
        else:
            hi = mid
    return lo, hi, n


def _mid(lo: float, hi: float) -> float:
    return math.sqrt(lo * hi) if lo > 0 else 0.5 * (lo + hi)


# --------------------------------------------------------------------------- branches

@dataclass
class Branch:
    """A fixed point followed over the Q grid by continuation.

    Attributes:
        id: index in :attr:`StabilityAnalysis.branches`.
        mode: switching mode of the reduced model.
        Q, states, max_re: grid values where the branch exists, its states and the largest
            real part of its eigenvalues; ``imag`` the imaginary part of that eigenvalue.
        symmetric: the branch is ``(A, B/A, A, B/A)``.
    """

    id: int
    mode: tuple[int, int]
    Q: list[float] = field(default_factory=list)
    states: list[np.ndarray] = field(default_factory=list)
    max_re: list[float] = field(default_factory=list)
    imag: list[float] = field(default_factory=list)
    symmetric: bool = True
    switching: bool = False
    on_threshold: bool = False

    def append(self, fp: FixedPoint) -> None:
        self.symmetric = self.symmetric and fp.symmetric
        self.on_threshold = self.on_threshold or fp.on_threshold
        self.Q.append(fp.Q)
        self.states.append(fp.state)
        self.max_re.append(fp.max_re)
        self.imag.append(float(abs(fp.eigenvalues[0].imag)))

    def middle(self) -> int:
        """Index of the point nearest the (geometric) middle of the branch's Q range."""
        q = np.array(self.Q)
        c = _mid(q[0], q[-1])
        return int(np.argmin(np.abs(np.log(q / c)) if q[0] > 0 else np.abs(q - c)))

    @property
    def label(self) -> str:
        mode = f", mode {self.mode[0]}{self.mode[1]}" if self.switching else ""
        if self.symmetric:
            return f"branch {self.id} (symmetric, A, B/A{mode})"
        mid = self.states[self.middle()]
        rich = "gel 1 X-rich, gel 2 Y-rich" if mid[1] < mid[3] else "gel 1 Y-rich, gel 2 X-rich"
        return f"branch {self.id} (asymmetric, {rich}{mode})"

    def stable_intervals(self) -> list[tuple[float, float]]:
        """Grid intervals ``(Q_first, Q_last)`` where the branch is stable."""
        return _intervals(np.array(self.Q), np.array(self.max_re) < 0)

    def to_dict(self) -> dict[str, Any]:
        return {"id": self.id, "label": self.label, "mode": list(self.mode),
                "symmetric": self.symmetric, "Q": self.Q,
                "states": [[float(v) for v in s] for s in self.states],
                "max_re": self.max_re, "critical_imag": self.imag,
                "stable_intervals": self.stable_intervals()}


@dataclass(frozen=True)
class Threshold:
    """A change of stability or of the number of fixed points, located by bisection.

    Attributes:
        kind: ``"hopf"`` (complex pair crosses), ``"real"`` (real eigenvalue crosses),
            ``"fold"`` (two fixed points merge and vanish) or ``"border"`` (a fixed point
            reaches ``Y*`` and stops being admissible).
        Q, Q_lo, Q_hi: estimate and final bisection bracket (``Q_hi - Q_lo <= q_tol Q_hi``).
        branches: the branch(es) it belongs to (a fold ends two).
        stable_side: ``"above"`` or ``"below"``: where in Q the branch is stable near the
            threshold (``None`` if stable on neither side).
        frequency: ``|Im lambda|`` of the critical eigenvalue (Hopf).
    """

    kind: str
    Q: float
    Q_lo: float
    Q_hi: float
    branches: tuple[int, ...]
    stable_side: str | None
    frequency: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "Q": self.Q, "Q_lo": self.Q_lo, "Q_hi": self.Q_hi,
                "branches": list(self.branches), "stable_side": self.stable_side,
                "frequency": self.frequency}


def _coord(q: float, log: bool) -> float:
    return math.log(q) if log else q


def _clear(sa: list[FixedPoint], sb: list[FixedPoint]) -> bool:
    """Whether the fixed points at two nearby Q pair up unambiguously (same number in each
    mode, each one's nearest partner mutual, close, and much closer than the next)."""
    for mode in MODES:
        a = [f.state for f in sa if f.mode == mode]
        b = [f.state for f in sb if f.mode == mode]
        if len(a) != len(b):
            return False
        if not a:
            continue
        d = np.array([[_distance(x, y) for y in b] for x in a])
        near = np.argmin(d, axis=1)
        if len(set(near.tolist())) != len(a):
            return False
        for i, j in enumerate(near):
            d1 = d[i, j]
            d2 = min([d[i, k] for k in range(len(b)) if k != j], default=math.inf)
            d2 = min(d2, min([d[k, j] for k in range(len(a)) if k != i], default=math.inf))
            if d1 > 0.05 or d1 > 0.25 * d2:
                return False
    return True


def _refined(system: ModelSystem, qs: Sequence[float], *, min_ratio: float = 1e-4,
             max_points: int = 4000) -> list[tuple[float, list[FixedPoint]]]:
    """The fixed points on ``qs``, with points inserted (bisecting) wherever neighbouring
    sets do not pair up clearly, down to a relative spacing ``min_ratio``."""
    qs = [float(q) for q in qs]
    out = [(qs[0], system.fixed_points(qs[0]))]
    budget = [max_points]

    def fill(qa, sa, qb, sb):
        close = (qb - qa) <= min_ratio * max(qb, 1e-300)
        if close or budget[0] <= 0 or _clear(sa, sb):
            out.append((qb, sb))
            return
        qm = _mid(qa, qb)
        sm = system.fixed_points(qm)
        budget[0] -= 1
        fill(qa, sa, qm, sm)
        fill(qm, sm, qb, sb)

    for qb in qs[1:]:
        qa, sa = out[-1]
        fill(qa, sa, qb, system.fixed_points(qb))
    return out


def track_branches(system: ModelSystem, qs: Sequence[float]
                   ) -> tuple[list[Branch], list[list[FixedPoint]]]:
    """Follow every fixed point over the grid ``qs`` (increasing).

    The fixed points are found on the grid, refined wherever neighbouring sets do not pair
    up clearly (near folds and crossings), and chained: each active branch is predicted at
    the next Q by secant extrapolation (in log Q) and assigned to the fixed points of its
    mode by minimal total distance (Hungarian). Unassigned fixed points start branches,
    unassigned branches end. Returns the branches (on the refined points) and the fixed
    points on the original grid.
    """
    from scipy.optimize import linear_sum_assignment

    grid = [float(q) for q in qs]
    log = grid[0] > 0
    refined = _refined(system, grid)
    branches: list[Branch] = []
    active: dict[int, int] = {}  # branch -> consecutive refined points it was not found at
    for q, fps in refined:
        taken: set[int] = set()
        still: dict[int, int] = {}
        ids = list(active)
        if ids and fps:
            cost = np.full((len(ids), len(fps)), 1e9)
            for i, bid in enumerate(ids):
                br = branches[bid]
                pred = br.states[-1]
                if len(br.Q) > 1 and br.Q[-1] != br.Q[-2]:
                    u0, u1, u = (_coord(br.Q[-2], log), _coord(br.Q[-1], log), _coord(q, log))
                    pred = np.maximum(br.states[-1] + (br.states[-1] - br.states[-2])
                                      * (u - u1) / (u1 - u0), 0.0)
                for j, fp in enumerate(fps):
                    if fp.mode == br.mode:
                        cost[i, j] = min(_distance(fp.state, pred),
                                         _distance(fp.state, br.states[-1]))
            for i, j in zip(*linear_sum_assignment(cost)):
                if cost[i, j] < 0.2:
                    branches[ids[i]].append(fps[j])
                    taken.add(int(j))
                    still[ids[i]] = 0
        # a branch missing at one or two refined points (e.g. where it crosses another
        # branch and the two coincide to round-off) stays active
        for bid in ids:
            if bid not in still and active[bid] < 2:
                still[bid] = active[bid] + 1
        for j, fp in enumerate(fps):
            if j not in taken:
                br = Branch(id=len(branches), mode=fp.mode, switching=system.switching)
                br.append(fp)
                branches.append(br)
                still[br.id] = 0
        active = still
    on_grid = {q: fps for q, fps in refined}
    return branches, [on_grid[q] for q in grid]


def _count(system: ModelSystem, q: float, mode: tuple[int, int]) -> int:
    return sum(1 for f in system.fixed_points(q) if f.mode == mode)


def _branch_thresholds(system: ModelSystem, br: Branch, qs: Sequence[float],
                       q_tol: float, all_q: Sequence[float]) -> list[Threshold]:
    out: list[Threshold] = []
    log = br.Q[0] > 0
    # stability changes along the branch: Newton from the interpolated state
    for i in range(len(br.Q) - 1):
        a, b = br.max_re[i], br.max_re[i + 1]
        if (a < 0) == (b < 0):
            continue
        qa, qb, ya, yb = br.Q[i], br.Q[i + 1], br.states[i], br.states[i + 1]

        def at(q: float, qa=qa, qb=qb, ya=ya, yb=yb) -> FixedPoint | None:
            ua, ub = _coord(qa, log), _coord(qb, log)
            f = (_coord(q, log) - ua) / (ub - ua)
            return system.newton(ya + f * (yb - ya), br.mode, q)

        def unstable(q: float, b=b, at=at) -> bool:
            fp = at(q)
            return (b >= 0) if fp is None else fp.max_re >= 0

        lo, hi, _ = bisect(unstable, qa, qb, rtol=q_tol, p_lo=a >= 0)
        fp = at(_mid(lo, hi))
        freq, kind = 0.0, "real"
        if fp is not None:
            lead = fp.eigenvalues[0]
            freq = float(abs(lead.imag))
            kind = "hopf" if freq > 1e-6 * (1.0 + abs(lead.real)) else "real"
        out.append(Threshold(kind, _mid(lo, hi), lo, hi, (br.id,),
                             "below" if a < 0 else "above", freq))
    # ends inside the grid: the number of fixed points of the mode changes
    allq = list(all_q)
    for end in (0, -1):
        j = allq.index(br.Q[end])
        if (end == 0 and j == 0) or (end == -1 and j == len(allq) - 1):
            continue
        inside, outside = allq[j], allq[j - 1] if end == 0 else allq[j + 1]
        n_in = _count(system, inside, br.mode)

        def same(q: float, n_in=n_in) -> bool:
            return _count(system, q, br.mode) == n_in

        lo, hi = sorted((inside, outside))
        lo, hi, _ = bisect(same, lo, hi, rtol=q_tol, p_lo=(end == -1))
        y = br.states[end]
        ys = system.Y_star
        kind = "border" if min(abs(y[1] - ys), abs(y[3] - ys)) < 1e-2 * max(1.0, ys) else "fold"
        side = None if br.max_re[end] >= 0 else ("above" if end == 0 else "below")
        out.append(Threshold(kind, _mid(lo, hi), lo, hi, (br.id,), side))
    return out


def _merge_folds(thresholds: list[Threshold], q_tol: float) -> list[Threshold]:
    """One fold ends two branches, a fixed point crossing Y* ends one branch and starts
    another in the next mode: report each once."""
    out: list[Threshold] = []
    for t in sorted(thresholds, key=lambda t: t.Q):
        prev = out[-1] if out else None
        if (prev is not None and t.kind == prev.kind and t.kind in ("fold", "border")
                and abs(t.Q - prev.Q) <= 4 * q_tol * max(t.Q, prev.Q)):
            out[-1] = Threshold(t.kind, prev.Q, min(prev.Q_lo, t.Q_lo), max(prev.Q_hi, t.Q_hi),
                                prev.branches + t.branches, prev.stable_side or t.stable_side)
        else:
            out.append(t)
    return out


# --------------------------------------------------------------------------- simulation

def simulate_state(scene: Scene, duration: float, initial_state: Sequence[float] | None = None,
                   *, rtol: float = 1e-6, atol: float | None = None,
                   strain: float | None = None):
    """Integrate the reduced channel at a constant strain; returns the ChannelTrace."""
    from hgchan.channel.reduced import ReducedChannel
    from hgchan.transmitter import StrainSchedule

    ch = ReducedChannel(scene, rtol=rtol, atol=rtol * 1e-3 if atol is None else atol,
                        initial_state=initial_state)
    return ch.transmit(StrainSchedule.constant(scene.E if strain is None else strain,
                                               duration))


def _end_state(trace) -> np.ndarray:
    return np.array([trace.X[-1, 0], trace.Y[-1, 0], trace.X[-1, 1], trace.Y[-1, 1]])


@dataclass(frozen=True)
class SweepPoint:
    """One simulation of a sweep.

    Attributes:
        Q: coupling.
        sweep: ``"rest"`` (from the scene's initial state), ``"up"`` or ``"down"``
            (continued from the previous Q's end state).
        amplitude: peak-to-peak Y1 after the settling time; ``amplitude2`` the same for Y2.
        oscillating: ``amplitude`` above ``amp_tol`` times the size of the state, and not
            decaying (the last quarter's swing at least half the previous quarter's).
        end_state: ``(X1, Y1, X2, Y2)`` at the end.
        settled_to: index of the nearest fixed point's branch when resting (else None),
            ``distance`` its relative distance.
        symmetric: that fixed point is ``(A, B/A, A, B/A)``.
    """

    Q: float
    sweep: str
    amplitude: float
    amplitude2: float
    oscillating: bool
    end_state: np.ndarray
    settled_to: int | None = None
    distance: float = math.nan
    symmetric: bool = False

    def to_dict(self) -> dict[str, Any]:
        return {"Q": self.Q, "sweep": self.sweep, "amplitude_Y1": self.amplitude,
                "amplitude_Y2": self.amplitude2, "oscillating": self.oscillating,
                "end_state": [float(v) for v in self.end_state],
                "settled_to_branch": self.settled_to,
                "distance": self.distance if math.isfinite(self.distance) else None,
                "symmetric": self.symmetric}


def _classify(trace, settle: float, amp_tol: float) -> tuple[float, float, bool]:
    t = trace.t
    late = t >= settle
    if np.count_nonzero(late) < 4:
        late = t >= t[-1] * 0.5
    y1, y2 = trace.Y[late, 0], trace.Y[late, 1]
    amp1, amp2 = float(np.ptp(y1)), float(np.ptp(y2))
    size = 1.0 + float(np.max(np.abs(trace.Y[late])))
    osc = amp1 > amp_tol * size or amp2 > amp_tol * size
    if osc:  # decaying: the last quarter of the window swings much less than the third
        tl = t[late]
        q3 = tl[0] + 0.5 * (tl[-1] - tl[0])
        q4 = tl[0] + 0.75 * (tl[-1] - tl[0])
        a3 = np.ptp(trace.Y[late][(tl >= q3) & (tl < q4)], axis=0) if np.any(
            (tl >= q3) & (tl < q4)) else np.zeros(2)
        a4 = np.ptp(trace.Y[late][tl >= q4], axis=0)
        if np.all(a4 < 0.5 * a3) or np.all(a4 <= amp_tol * size):
            osc = False
    return amp1, amp2, osc


def _settle_point(q: float, sweep: str, trace, settle: float, amp_tol: float,
                  branches: list[Branch] | None, scene: Scene) -> SweepPoint:
    amp1, amp2, osc = _classify(trace, settle, amp_tol)
    end = _end_state(trace)
    if osc or not branches:
        return SweepPoint(q, sweep, amp1, amp2, osc, end)
    best, dist = None, math.inf
    for br in branches:
        for bq, s in zip(br.Q, br.states):
            if math.isclose(bq, q, rel_tol=1e-12):
                d = _distance(end, s)
                if d < dist:
                    best, dist = br, d
    if best is None:  # Q not on the branch grid: use the fixed points at q
        fps = fixed_points(scene.replace(Q=q))
        if fps:
            f = min(fps, key=lambda f: _distance(end, f.state))
            return SweepPoint(q, sweep, amp1, amp2, osc, end, None,
                              _distance(end, f.state), f.symmetric)
        return SweepPoint(q, sweep, amp1, amp2, osc, end)
    return SweepPoint(q, sweep, amp1, amp2, osc, end, best.id, dist, best.symmetric)


#: relative perturbation of a resting state carried to the next Q of a quasi-static sweep
QUASI_STATIC_KICK = 1e-6
_KICK = np.array([1.0, -1.0, 1.0, -1.0])


def _carry_rest(system: ModelSystem | None, state: np.ndarray, q: float) -> np.ndarray:
    """Quasi-static step of a resting state to coupling ``q``: the same fixed point at ``q``
    (Newton from ``state`` in the mode of its gels), kicked by :data:`QUASI_STATIC_KICK`;
    ``state`` itself if there is no such fixed point (it vanished: the run shows where the
    system goes)."""
    if system is None:
        return state
    ys = system.Y_star
    mode = (int(state[1] > ys), int(state[3] > ys))
    fp = system.newton(state, mode, q)
    if fp is None or _distance(fp.state, state) > 0.2:
        return state
    return fp.state * (1.0 + QUASI_STATIC_KICK * _KICK)


def amplitude_sweep(scene: Scene, qs: Sequence[float], *, sweep: str = "rest",
                    duration: float, settle: float, amp_tol: float = 1e-4,
                    rtol: float = 1e-6, branches: list[Branch] | None = None,
                    initial_state: Sequence[float] | None = None,
                    quasi_static: bool = True
                    ) -> tuple[list[SweepPoint], list[np.ndarray]]:
    """Simulated amplitude of Y1 over ``qs`` (module docstring).

    ``sweep = "rest"`` starts every run from ``initial_state`` (default the scene's uniform
    ``X0, Y0``); ``"up"`` / ``"down"`` walk ``qs`` in increasing / decreasing order and start
    each run from the previous end state. With ``quasi_static`` a run that ended at rest
    hands on the same fixed point continued to the next Q (slightly kicked) rather than its
    old position, which could lie outside the new fixed point's basin when the basin is
    small (near a subcritical Hopf point) and make the result depend on the grid step.
    Returns the points in the order of ``qs`` (sorted) and the start state of each run.
    """
    if sweep not in ("rest", "up", "down"):
        raise InputError("sweep", sweep, "must be 'rest', 'up' or 'down'")
    order = np.sort(np.asarray(qs, float))
    if sweep == "down":
        order = order[::-1]
    rest = (np.array([scene.X0, scene.Y0, scene.X0, scene.Y0]) if initial_state is None
            else np.asarray(initial_state, float))
    state = rest.copy()
    system = ModelSystem(scene) if quasi_static and sweep != "rest" else None
    points, starts = [], []
    resting = False
    for q in order:
        start = rest.copy() if sweep == "rest" else state
        if resting:
            start = _carry_rest(system, state, float(q))
        trace = simulate_state(scene.replace(Q=float(q)), duration, start, rtol=rtol)
        point = _settle_point(float(q), sweep, trace, settle, amp_tol, branches, scene)
        points.append(point)
        starts.append(start)
        state = _end_state(trace)
        resting = not point.oscillating
    if sweep == "down":
        points, starts = points[::-1], starts[::-1]
    return points, starts


@dataclass(frozen=True)
class Transition:
    """A change of simulated behaviour along a sweep, refined by bisection.

    Attributes:
        sweep: ``"up"``, ``"down"`` or ``"rest"``.
        kind: ``"dies"`` (oscillating before, resting after, in the sweep's direction) or
            ``"starts"``.
        Q_lo, Q_hi: final bracket; ``Q`` their geometric mean.
        settled_to: branch the resting side settles to, ``symmetric`` whether it is
            ``(A, B/A, A, B/A)``, ``rest_state`` its end state.
    """

    sweep: str
    kind: str
    Q: float
    Q_lo: float
    Q_hi: float
    settled_to: int | None
    symmetric: bool
    rest_state: np.ndarray

    def to_dict(self) -> dict[str, Any]:
        return {"sweep": self.sweep, "kind": self.kind, "Q": self.Q, "Q_lo": self.Q_lo,
                "Q_hi": self.Q_hi, "settled_to_branch": self.settled_to,
                "symmetric": self.symmetric,
                "rest_state": [float(v) for v in self.rest_state]}


def _refine_transitions(scene: Scene, points: list[SweepPoint], starts: list[np.ndarray],
                        *, duration: float, settle: float, amp_tol: float, rtol: float,
                        q_tol: float, quasi_static: bool = True) -> list[Transition]:
    """Bisect each change of behaviour between neighbouring points of one sweep.

    ``points`` and ``starts`` are in increasing Q. Trials start as the sweep's run at the
    later of the two points (in the sweep's direction) did: from the end state of the
    earlier run (``rest``: the rest state); a resting end state is first carried to the
    trial's Q (quasi-static, :func:`amplitude_sweep`).
    """
    system = ModelSystem(scene) if quasi_static else None
    out = []
    for i in range(len(points) - 1):
        lo_pt, hi_pt = points[i], points[i + 1]
        if lo_pt.oscillating == hi_pt.oscillating:
            continue
        sweep = lo_pt.sweep
        before, after = (hi_pt, lo_pt) if sweep == "down" else (lo_pt, hi_pt)
        start = starts[i] if sweep == "down" else starts[i + 1]
        carry = sweep != "rest" and not before.oscillating

        def osc(q: float, start=start, carry=carry, before=before) -> bool:
            y0 = _carry_rest(system, before.end_state, q) if carry else start
            trace = simulate_state(scene.replace(Q=q), duration, y0, rtol=rtol)
            return _classify(trace, settle, amp_tol)[2]

        lo, hi, _ = bisect(osc, lo_pt.Q, hi_pt.Q, rtol=q_tol, p_lo=lo_pt.oscillating)
        resting = after if before.oscillating else before
        out.append(Transition(sweep, "dies" if before.oscillating else "starts", _mid(lo, hi),
                              lo, hi, resting.settled_to, resting.symmetric,
                              resting.end_state))
    return out


# --------------------------------------------------------------------------- the analysis

@dataclass
class StabilityAnalysis:
    """Everything ``hgchan analyze stability`` reports for one system.

    Attributes:
        name: ``"coupled_system"`` or the scene's name.
        scene: the scene analysed (Q replaced along the grid).
        qs: the Q grid.
        branches: fixed-point branches over the grid.
        thresholds: stability changes, folds and border collisions (bisected).
        sweeps: simulated points per sweep (``"rest"``, ``"up"``, ``"down"``).
        transitions: changes of simulated behaviour (bisected).
        symmetric_max_re: max Re lambda of (A, B/A, A, B/A) on the grid (nan where it is not
            admissible).
        q_tol: relative bisection tolerance.
    """

    name: str
    scene: Scene
    qs: np.ndarray
    branches: list[Branch]
    thresholds: list[Threshold]
    sweeps: dict[str, list[SweepPoint]]
    transitions: list[Transition]
    symmetric_max_re: np.ndarray
    q_tol: float
    duration: float = math.nan
    settle: float = math.nan

    def branch(self, bid: int | None) -> Branch | None:
        return None if bid is None else self.branches[bid]

    def findings(self) -> list[str]:
        """Plain-words findings (see :func:`findings`)."""
        return findings(self)

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "scene": self.scene.model_dump(),
                "Q": [float(q) for q in self.qs], "q_tol": self.q_tol,
                "duration": self.duration, "settle": self.settle,
                "symmetric_max_re": [float(v) if math.isfinite(v) else None
                                     for v in self.symmetric_max_re],
                "branches": [b.to_dict() for b in self.branches],
                "thresholds": [t.to_dict() for t in self.thresholds],
                "sweeps": {k: [p.to_dict() for p in v] for k, v in self.sweeps.items()},
                "transitions": [t.to_dict() for t in self.transitions],
                "findings": self.findings()}


def stability_analysis(scene: Scene, qs: Sequence[float], *, name: str | None = None,
                       simulate: bool = True, sweeps: Sequence[str] = ("rest", "up", "down"),
                       duration: float | None = None, settle: float | None = None,
                       q_tol: float = 1e-4, sim_q_tol: float = 1e-3, amp_tol: float = 1e-4,
                       rtol: float = 1e-6, strain: float | None = None) -> StabilityAnalysis:
    """Fixed points, their stability over ``qs``, and (``simulate``) the simulated amplitude.

    Args:
        scene: the reduced-model scene (:func:`coupled_system_scene` for the supplement's).
        qs: the Q grid (positive, increasing after sorting).
        duration, settle: simulated time per run and its leading part left out; default 12
            and 6 periods of the slower uncoupled gel.
        q_tol, sim_q_tol: relative bisection tolerances of the fixed-point thresholds and
            of the simulated transitions.
        amp_tol: oscillating when the late peak-to-peak amplitude exceeds this fraction of
            the state's size.
    """
    from hgchan.physics.periods import single_oscillator_period

    qs = np.unique(np.asarray(qs, dtype=float))
    if qs.size < 2 or np.any(~np.isfinite(qs)) or np.any(qs < 0):
        raise InputError("Q", list(qs), "need at least two finite non-negative values")
    if not 0 < q_tol < 1:
        raise InputError("q_tol", q_tol, "must lie in (0, 1)")
    system = ModelSystem(scene, strain)
    branches, per_q = track_branches(system, qs)
    all_q = sorted({q for br in branches for q in br.Q} | {float(q) for q in qs})
    thresholds: list[Threshold] = []
    for br in branches:
        thresholds.extend(_branch_thresholds(system, br, qs, q_tol, all_q))
    thresholds = _merge_folds(thresholds, q_tol)
    sym = np.full(qs.size, math.nan)
    for i, fps in enumerate(per_q):
        for fp in fps:
            if fp.symmetric:
                sym[i] = fp.max_re
    T_slow = single_oscillator_period(scene.A, scene.B, rate=system.slowest_rate())
    duration = 12.0 * T_slow if duration is None else float(duration)
    settle = 0.5 * duration if settle is None else float(settle)
    result = StabilityAnalysis(name or scene.name, scene, qs, branches, thresholds, {}, [],
                               sym, q_tol, duration, settle)
    if simulate:
        for sw in sweeps:
            points, starts = amplitude_sweep(scene, qs, sweep=sw, duration=duration,
                                             settle=settle, amp_tol=amp_tol, rtol=rtol,
                                             branches=branches)
            result.sweeps[sw] = points
            result.transitions.extend(_refine_transitions(
                scene, points, starts, duration=duration, settle=settle, amp_tol=amp_tol,
                rtol=rtol, q_tol=sim_q_tol))
    return result


# --------------------------------------------------------------------------- findings

def _g(x: float) -> str:
    return f"{x:.4g}"


def _intervals(qs: np.ndarray, mask: np.ndarray) -> list[tuple[float, float]]:
    out, start = [], None
    for q, m in zip(qs, mask):
        if m and start is None:
            start = q
        if m:
            last = q
        if not m and start is not None:
            out.append((start, last))
            start = None
    if start is not None:
        out.append((start, last))
    return out


def findings(a: StabilityAnalysis) -> list[str]:
    """What the analysis found, in plain words, one sentence (or two) per item."""
    lines: list[str] = []
    s = a.scene
    qmin, qmax = float(a.qs[0]), float(a.qs[-1])
    finite = np.isfinite(a.symmetric_max_re)
    if np.any(finite):
        v = a.symmetric_max_re[finite]
        stable = _intervals(a.qs[finite], v < 0)
        if stable:
            where = ", ".join(f"{_g(lo)}..{_g(hi)}" for lo, hi in stable)
            lines.append(f"The symmetric fixed point (A, B/A) = ({_g(s.A)}, {_g(s.B / s.A)}) "
                         f"is stable for Q in {where} (grid {_g(qmin)}..{_g(qmax)}).")
        else:
            lines.append(f"The symmetric fixed point (A, B/A) = ({_g(s.A)}, {_g(s.B / s.A)}) "
                         f"is unstable at every Q in {_g(qmin)}..{_g(qmax)} "
                         f"(max Re lambda from {_g(v.min())} to {_g(v.max())}).")
    else:
        lines.append("The symmetric state (A, B/A) is not an admissible fixed point of this "
                     "scene's switching model (it lies on the wrong side of Y* for its mode).")
    if any(b.symmetric and b.on_threshold for b in a.branches):
        lines.append(f"Note: B/A = {_g(s.B / s.A)} equals Y* = {_g(s.Y_star)}: (A, B/A) lies on "
                     "the switching threshold (a boundary equilibrium); it is listed in every "
                     "mode, and its stability is that of the switching system, which the "
                     "smooth modes' eigenvalues do not decide alone.")
    others = [b for b in a.branches if not b.symmetric]
    if others:
        lines.append(f"{len(others)} other fixed-point branch(es) exist on the grid:")
        for b in others:
            ivals = b.stable_intervals()
            st = ("stable for Q in " + ", ".join(f"{_g(lo)}..{_g(hi)}" for lo, hi in ivals)
                  if ivals else "unstable throughout")
            i = b.middle()
            mid = b.states[i]
            lines.append(f"  {b.label}, Q {_g(b.Q[0])}..{_g(b.Q[-1])}, {st}; at Q = "
                         f"{_g(b.Q[i])}: X1={_g(mid[0])}, Y1={_g(mid[1])}, "
                         f"X2={_g(mid[2])}, Y2={_g(mid[3])}.")
    else:
        lines.append("No other fixed point exists on the grid.")
    for t in a.thresholds:
        what = {"hopf": f"Hopf bifurcation (frequency {_g(t.frequency)})",
                "real": "real eigenvalue crosses zero",
                "fold": "fold (two fixed points merge)",
                "border": "border collision: the fixed point reaches Y* (and continues, if "
                          "at all, in the other mode)"}[t.kind]
        side = {"above": "stable above it", "below": "stable below it",
                None: "unstable on both sides"}[t.stable_side]
        on = ", ".join(str(b) for b in t.branches)
        lines.append(f"Threshold on branch {on}: {what} at Q = {_g(t.Q)} "
                     f"(bisection bracket {t.Q_lo:.6g}..{t.Q_hi:.6g}, rel. tol "
                     f"{a.q_tol:g}); {side}.")
    any_stable = [q for i, q in enumerate(a.qs)
                  if any(b.Q.count(q) and b.max_re[b.Q.index(q)] < 0 for b in a.branches)]
    if not any_stable:
        lines.append("No fixed point is stable anywhere on the grid.")
    for name, pts in a.sweeps.items():
        osc = np.array([p.oscillating for p in pts])
        qs = np.array([p.Q for p in pts])
        desc = {"rest": "from rest (X = Y = 0) at each Q",
                "up": "sweeping Q up, continuing from the previous end state",
                "down": "sweeping Q down, continuing from the previous end state"}[name]
        ivals = _intervals(qs, osc)
        where = ", ".join(f"{_g(lo)}..{_g(hi)}" for lo, hi in ivals) or "nowhere"
        lines.append(f"Simulation {desc}: oscillating for Q in {where}.")
    for t in a.transitions:
        br = a.branch(t.settled_to)
        if t.symmetric:
            to = "the symmetric fixed point (A, B/A)"
        elif br is not None:
            to = f"the fixed point of {br.label}"
        else:
            to = "a resting state"
        X1, Y1, X2, Y2 = t.rest_state
        direction = {"up": "sweeping up", "down": "sweeping down", "rest": "from rest"}[
            t.sweep]
        if (t.kind == "dies") == (t.sweep != "down"):
            low, high = "oscillates", "rests"
        else:
            low, high = "rests", "oscillates"
        lines.append(f"{direction}: the system {low} below Q = {t.Q:.5g} and {high} above "
                     f"(bracket {t.Q_lo:.5g}..{t.Q_hi:.5g}); the resting state is {to}, "
                     f"Y1 = {_g(Y1)}, Y2 = {_g(Y2)}, X1 = {_g(X1)}, X2 = {_g(X2)}.")
    if "up" in a.sweeps and "down" in a.sweeps:
        up = {p.Q: p.oscillating for p in a.sweeps["up"]}
        down = {p.Q: p.oscillating for p in a.sweeps["down"]}
        both = np.array(sorted(set(up) & set(down)))
        diff = np.array([up[q] != down[q] for q in both])
        ivals = _intervals(both, diff)
        if ivals:
            where = ", ".join(f"{_g(lo)}..{_g(hi)}" for lo, hi in ivals)
            lines.append(f"Hysteresis: the up and down sweeps disagree for Q in {where} (grid "
                         "points): an oscillation and a stable fixed point coexist there; "
                         "which one the system shows depends on where it starts.")
        else:
            lines.append("No hysteresis: the up and down sweeps agree at every grid point.")
    return lines
