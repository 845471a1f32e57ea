r"""Fixed points, their stability and the death of the oscillation of two coupled
Brusselators over the coupling Q (``hgchan analyze stability``), with findings in words.

:func:`stability_analysis` puts together the fixed points
(:mod:`~hgchan.analysis.oscillators.fixed_points`), their branches and thresholds
(:mod:`~hgchan.analysis.oscillators.branches`) and the simulated sweeps
(:mod:`~hgchan.analysis.oscillators.hysteresis`) of one system
(:mod:`~hgchan.analysis.oscillators.systems`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

from hgchan.analysis.oscillators.branches import (Branch, Threshold, branch_thresholds,
                                                  merge_folds, track_branches, true_intervals)
from hgchan.analysis.oscillators.fixed_points import ModelSystem
from hgchan.analysis.oscillators.hysteresis import (SweepPoint, Transition, amplitude_sweep,
                                                    refine_transitions)
from hgchan.errors import InputError
from hgchan.numeric import finite_or_none

if TYPE_CHECKING:
    from hgchan.scenes import Scene

__all__ = ["StabilityAnalysis", "findings", "stability_analysis"]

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
                "symmetric_max_re": [finite_or_none(v) for v in self.symmetric_max_re],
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
        thresholds.extend(branch_thresholds(system, br, qs, q_tol, all_q))
    thresholds = merge_folds(thresholds, q_tol)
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
            result.transitions.extend(refine_transitions(
                scene, points, starts, duration=duration, settle=settle, amp_tol=amp_tol,
                rtol=rtol, q_tol=sim_q_tol))
    return result


# --------------------------------------------------------------------------- findings

def _g(x: float) -> str:
    return f"{x:.4g}"



def findings(a: StabilityAnalysis) -> list[str]:
    """What the analysis found, in plain words, one sentence (or two) per item."""
    lines: list[str] = []
    s = a.scene
    qmin, qmax = float(a.qs[0]), float(a.qs[-1])
    finite = np.isfinite(a.symmetric_max_re)
    if np.any(finite):
        v = a.symmetric_max_re[finite]
        stable = true_intervals(a.qs[finite], v < 0)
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
        ivals = true_intervals(qs, osc)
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
        ivals = true_intervals(both, diff)
        if ivals:
            where = ", ".join(f"{_g(lo)}..{_g(hi)}" for lo, hi in ivals)
            lines.append(f"Hysteresis: the up and down sweeps disagree for Q in {where} (grid "
                         "points): an oscillation and a stable fixed point coexist there; "
                         "which one the system shows depends on where it starts.")
        else:
            lines.append("No hysteresis: the up and down sweeps agree at every grid point.")
    return lines
