r"""Fixed-point branches over the coupling Q and the thresholds on them (Hopf, real
crossings, folds, border collisions).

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
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from hgchan.analysis.oscillators.fixed_points import FixedPoint, ModelSystem, state_distance
from hgchan.analysis.oscillators.systems import MODES
from hgchan.errors import InputError

__all__ = ["Branch", "Threshold", "bisect", "branch_thresholds", "geometric_mid",
           "merge_folds", "track_branches", "true_intervals"]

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
        mid = geometric_mid(lo, hi)
        n += 1
        if bool(predicate(mid)) == p_lo:
            lo = mid
        else:
            hi = mid
    return lo, hi, n


def geometric_mid(lo: float, hi: float) -> float:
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
        c = geometric_mid(q[0], q[-1])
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
        return true_intervals(np.array(self.Q), np.array(self.max_re) < 0)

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
        d = np.array([[state_distance(x, y) for y in b] for x in a])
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
        qm = geometric_mid(qa, qb)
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
                        cost[i, j] = min(state_distance(fp.state, pred),
                                         state_distance(fp.state, br.states[-1]))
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


def branch_thresholds(system: ModelSystem, br: Branch, qs: Sequence[float],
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
        fp = at(geometric_mid(lo, hi))
        freq, kind = 0.0, "real"
        if fp is not None:
            lead = fp.eigenvalues[0]
            freq = float(abs(lead.imag))
            kind = "hopf" if freq > 1e-6 * (1.0 + abs(lead.real)) else "real"
        out.append(Threshold(kind, geometric_mid(lo, hi), lo, hi, (br.id,),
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
        out.append(Threshold(kind, geometric_mid(lo, hi), lo, hi, (br.id,), side))
    return out


def merge_folds(thresholds: list[Threshold], q_tol: float) -> list[Threshold]:
    """One fold ends two branches, a fixed point crossing Y* ends one branch and starts
    another in the next mode: report each once. The two reports are merged with the
    latest one of their kind, even when a threshold of another kind lies between them
    (a Hopf point within the fold's tolerance).

    >>> fold = lambda q, b: Threshold("fold", q, q - 0.01, q + 0.01, (b,), None)
    >>> hopf = Threshold("hopf", 10.001, 10.0, 10.002, (3,), "below", 0.5)
    >>> [t.kind for t in merge_folds([fold(10.0, 1), fold(10.002, 2), hopf], 1e-3)]
    ['fold', 'hopf']
    """
    out: list[Threshold] = []
    for t in sorted(thresholds, key=lambda t: t.Q):
        same = [k for k, o in enumerate(out) if o.kind == t.kind]
        prev = out[same[-1]] if same else None
        if (prev is not None and t.kind in ("fold", "border")
                and abs(t.Q - prev.Q) <= 4 * q_tol * max(t.Q, prev.Q)):
            out[same[-1]] = Threshold(t.kind, prev.Q, min(prev.Q_lo, t.Q_lo),
                                      max(prev.Q_hi, t.Q_hi), prev.branches + t.branches,
                                      prev.stable_side or t.stable_side)
        else:
            out.append(t)
    return out


def true_intervals(qs: np.ndarray, mask: np.ndarray) -> list[tuple[float, float]]:
    """Maximal runs ``(first, last)`` of grid values where ``mask`` holds.

    >>> true_intervals([1, 2, 3, 4, 5], [True, True, False, True, False])
    [(1, 2), (4, 4)]
    """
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
