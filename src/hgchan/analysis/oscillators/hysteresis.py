r"""Simulated amplitude over the coupling Q, from rest and sweeping up and down
(coexisting attractors: hysteresis).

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
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

from hgchan.analysis.oscillators.branches import Branch, bisect, geometric_mid
from hgchan.analysis.oscillators.fixed_points import ModelSystem, fixed_points, state_distance
from hgchan.errors import InputError
from hgchan.numeric import finite_or_none

if TYPE_CHECKING:
    from hgchan.scenes import Scene

__all__ = ["QUASI_STATIC_KICK", "SweepPoint", "Transition", "amplitude_sweep",
           "refine_transitions", "simulate_state"]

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
                "distance": finite_or_none(self.distance),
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
                d = state_distance(end, s)
                if d < dist:
                    best, dist = br, d
    if best is None:  # Q not on the branch grid: use the fixed points at q
        fps = fixed_points(scene.replace(Q=q))
        if fps:
            f = min(fps, key=lambda f: state_distance(end, f.state))
            return SweepPoint(q, sweep, amp1, amp2, osc, end, None,
                              state_distance(end, f.state), f.symmetric)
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
    if fp is None or state_distance(fp.state, state) > 0.2:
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


def refine_transitions(scene: Scene, points: list[SweepPoint], starts: list[np.ndarray],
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
        kind = "dies" if before.oscillating else "starts"
        out.append(Transition(sweep, kind, geometric_mid(lo, hi),
                              lo, hi, resting.settled_to, resting.symmetric,
                              resting.end_state))
    return out
