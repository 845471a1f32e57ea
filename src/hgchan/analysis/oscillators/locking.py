r"""Period locking of the supplement's coupled relaxation oscillators (``hgchan analyze
locking``; supplement figure ``t1_t2_plot``).

For each coupling :math:`Q` of a grid the supplement's ``coupled_system``
(:func:`~hgchan.analysis.oscillators.systems.coupled_system_scene`, gel 2 a factor :math:`k` faster)
is simulated with the compiled reduced channel, sweeping :math:`Q` upward and starting each
run from the previous run's end state (or from rest, ``continuation=False``). The periods
:math:`T_1` of :math:`Y_1` and :math:`T_2` of :math:`Y_2` come from the upward crossings of
each signal's running mean (:func:`hgchan.receiver.find_upward_crossings`) after a settling
time:

- :math:`T_1` is the mean spacing of gel 1's settled crossings;
- :math:`T_2` the mean spacing of gel 2's crossings that lie between gel 1's first and last
  settled crossing, so that over a locked record both means cover the same whole number of
  super-periods and :math:`T_1/T_2` is exact;
- the *rotation number* :math:`N_2/N_1` counts gel 2's periods per gel 1 period over that
  span (an integer when locked :math:`n:1`).

Beside each simulated point: the supplement's asymptotic :math:`T_2` and locking ratio
(:func:`hgchan.physics.locking.locking_ratio`, with :math:`\varepsilon = 1/B`). A *plateau*
is a maximal run of consecutive grid points whose simulated :math:`T_1/T_2` lies within
``plateau_tol`` (default :math:`10^{-2}`) of the same integer.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from hgchan.errors import InputError, checked
from hgchan.numeric import MAX_DURATION
from hgchan.numeric import finite_or_none

__all__ = ["LockingAnalysis", "LockingPoint", "Plateau", "locking_analysis", "measure_periods"]


@dataclass(frozen=True)
class LockingPoint:
    """Simulated and predicted periods at one coupling.

    Attributes:
        Q: coupling.
        T1, T2: simulated mean periods of Y1 and Y2 (nan if not oscillating).
        T1_spread, T2_spread: their sample standard deviations.
        ratio: T1/T2; ``rotation``: gel 2 periods per gel 1 period (module docstring).
        n1: number of gel 1 periods measured.
        oscillating: both gels oscillate after the settling time.
        prediction: the supplement's asymptotic T2, n and T1 = n T2.
    """

    Q: float
    T1: float
    T2: float
    T1_spread: float
    T2_spread: float
    ratio: float
    rotation: float
    n1: int
    oscillating: bool
    prediction: Any

    def to_dict(self) -> dict[str, Any]:
        f = finite_or_none
        return {"Q": self.Q, "T1": f(self.T1), "T2": f(self.T2),
                "T1_spread": f(self.T1_spread), "T2_spread": f(self.T2_spread),
                "ratio": f(self.ratio), "rotation": f(self.rotation),
                "gel1_periods": self.n1, "oscillating": self.oscillating,
                "predicted": self.prediction.to_dict()}


@dataclass(frozen=True)
class Plateau:
    """A run of grid points locked at the same integer ratio ``n``.

    ``Q_lo``..``Q_hi`` are its first and last grid points; ``max_deviation`` the largest
    :math:`|T_1/T_2 - n|` on it.
    """

    n: int
    Q_lo: float
    Q_hi: float
    points: int
    max_deviation: float

    def to_dict(self) -> dict[str, Any]:
        return {"n": self.n, "Q_lo": self.Q_lo, "Q_hi": self.Q_hi, "points": self.points,
                "max_deviation": self.max_deviation}


def measure_periods(t: np.ndarray, Y: np.ndarray, settle: float
                    ) -> tuple[float, float, float, float, float, float, int]:
    """``(T1, T2, T1_spread, T2_spread, ratio, rotation, n1)`` from a trace's ``Y`` columns
    (module docstring); nan where fewer than two settled gel 1 crossings exist."""
    from hgchan.receiver import find_upward_crossings

    c1 = find_upward_crossings(t, Y[:, 0])
    c2 = find_upward_crossings(t, Y[:, 1])
    c1 = c1[c1 >= settle]
    nan = math.nan
    if c1.size < 2:
        return nan, nan, nan, nan, nan, nan, 0
    d1 = np.diff(c1)
    span = c2[(c2 >= c1[0]) & (c2 <= c1[-1])]
    if span.size < 2:
        return float(d1.mean()), nan, float(d1.std()), nan, nan, nan, int(d1.size)
    d2 = np.diff(span)
    T1, T2 = float(d1.mean()), float(d2.mean())
    n2 = np.count_nonzero((c2 >= c1[0]) & (c2 < c1[-1]))
    return (T1, T2, float(d1.std()), float(d2.std()), T1 / T2, n2 / d1.size, int(d1.size))


@dataclass
class LockingAnalysis:
    """The result of :func:`locking_analysis`."""

    A: float
    B: float
    k: float
    points: list[LockingPoint]
    plateaus: list[Plateau]
    duration: float
    settle: float
    plateau_tol: float
    continuation: bool

    def findings(self) -> list[str]:
        """Plain-words summary: plateaus, agreement with the supplement, validity."""
        lines = []
        osc = [p for p in self.points if p.oscillating]
        dead = [p for p in self.points if not p.oscillating]
        if self.plateaus:
            desc = ", ".join(f"{pl.n} (Q {pl.Q_lo:.4g}..{pl.Q_hi:.4g}, {pl.points} pts, "
                             f"max |T1/T2 - n| {pl.max_deviation:.1e})"
                             for pl in self.plateaus)
            lines.append(f"Simulated T1/T2 locks to integers on plateaus: {desc}.")
        else:
            lines.append("No locking plateau found on the grid.")
        if dead:
            lines.append(f"No oscillation at Q = {', '.join(f'{p.Q:.4g}' for p in dead)} "
                         "(the system rests at a fixed point there; see analyze stability).")
        if osc:
            rel = [p.prediction.T2 / p.T2 - 1 for p in osc if math.isfinite(p.T2)]
            if rel:
                lines.append(f"Asymptotic T2 against simulated: relative error "
                             f"{min(rel):+.1%} .. {max(rel):+.1%}.")
            hits = [p for p in osc if math.isfinite(p.ratio)
                    and round(p.ratio) == p.prediction.n]
            lines.append(f"Predicted locking ratio n equals the rounded simulated T1/T2 at "
                         f"{len(hits)} of {len(osc)} oscillating grid points.")
        warn = sorted({w for p in self.points for w in p.prediction.warnings})
        for w in warn:
            lines.append(f"validity: {w}")
        return lines

    def to_dict(self) -> dict[str, Any]:
        return {"A": self.A, "B": self.B, "k": self.k, "eps": 1.0 / self.B,
                "duration": self.duration, "settle": self.settle,
                "plateau_tol": self.plateau_tol, "continuation": self.continuation,
                "points": [p.to_dict() for p in self.points],
                "plateaus": [p.to_dict() for p in self.plateaus],
                "findings": self.findings()}


def find_plateaus(points: Sequence[LockingPoint], tol: float = 1e-2) -> list[Plateau]:
    """Maximal runs of consecutive points with ``|T1/T2 - n| < tol`` for one integer n."""
    out: list[Plateau] = []
    run: list[LockingPoint] = []
    n_run = None

    def close() -> None:
        if run:
            dev = max(abs(p.ratio - n_run) for p in run)
            out.append(Plateau(int(n_run), run[0].Q, run[-1].Q, len(run), float(dev)))

    for p in points:
        n = round(p.ratio) if math.isfinite(p.ratio) else None
        ok = n is not None and n >= 1 and abs(p.ratio - n) < tol
        if ok and n == n_run:
            run.append(p)
            continue
        close()
        run, n_run = ([p], n) if ok else ([], None)
    close()
    return out


def locking_analysis(qs: Sequence[float], *, A: float = 1.0, B: float = 50.0, k: float = 10.0,
                     duration: float | None = None, settle: float | None = None,
                     continuation: bool = True, rtol: float = 1e-7,
                     plateau_tol: float = 1e-2) -> LockingAnalysis:
    """Simulated and predicted T1, T2 over ``qs`` (module docstring).

    Args:
        qs: couplings (sorted increasing).
        A, B, k: the supplement's parameters (``eps = 1/B``).
        duration: simulated time per run; default 30 uncoupled slow periods
            :math:`(1+B)^2/(4A^2)`. ``settle``: leading part left out, default a third.
        continuation: start each run from the previous end state (else from rest).
        rtol: integrator tolerance (atol = rtol * 1e-3).
        plateau_tol: ``|T1/T2 - n|`` below which a point is on an integer plateau.
    """
    from hgchan.analysis.oscillators.hysteresis import simulate_state
    from hgchan.analysis.oscillators.systems import coupled_system_scene
    from hgchan.physics.locking import locking_ratio
    from hgchan.physics.periods import single_oscillator_period

    qs = np.sort(np.asarray(qs, dtype=float))
    if qs.size < 1 or np.any(~np.isfinite(qs)) or np.any(qs < 0):
        raise InputError("Q", list(qs), "need finite non-negative values")
    T0 = single_oscillator_period(A, B)
    duration = 30.0 * T0 if duration is None else float(duration)
    duration = checked("duration", duration, low=0, high=MAX_DURATION, low_open=True)
    settle = duration / 3.0 if settle is None else float(settle)
    if not 0 <= settle < duration:
        raise InputError("settle", settle, f"must lie in [0, duration = {duration:g})")
    scene = coupled_system_scene(A, B, k)
    state = None
    points = []
    for q in qs:
        trace = simulate_state(scene.replace(Q=float(q)), duration, state, rtol=rtol)
        T1, T2, s1, s2, ratio, rot, n1 = measure_periods(trace.t, trace.Y, settle)
        osc = math.isfinite(T1) and math.isfinite(T2)
        points.append(LockingPoint(float(q), T1, T2, s1, s2, ratio, rot, n1, osc,
                                   locking_ratio(float(q), k, A, 1.0 / B)))
        if continuation:
            state = np.array([trace.X[-1, 0], trace.Y[-1, 0], trace.X[-1, 1], trace.Y[-1, 1]])
    return LockingAnalysis(A, B, k, points, find_plateaus(points, plateau_tol), duration,
                           settle, plateau_tol, continuation)
