"""Full model against the reduced model on one scene, and the reduced model fitted to it.

:func:`compare_models` runs the scene's physical groups through both models at a constant
strain (the paper's "compare_full_model" figure overlays Y at x = ell of the full model
with Y2 of the reduced one) and measures their periods. :func:`fit_reduced` calibrates the
cheap model on the expensive one: the coupling Q that matches the period (where the
period depends on Q at all), the rate multiplier that matches it exactly, and the phase of
Y that remains between the two once the periods agree.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hgchan import numeric
from hgchan.errors import InputError
from hgchan.numeric import finite_or_none
from hgchan.receiver import find_upward_crossings
from hgchan.scenes import Scene
from hgchan.transmitter import StrainSchedule

FULL_EFFECTS = dict(gel_interior="resolved", swelling="poroelastic", water="diffusive")
REDUCED_EFFECTS = dict(gel_interior="well-mixed", swelling="instant", advection=False,
                       catalyst_in_water=False)


def steady_period(t: np.ndarray, signal: np.ndarray, settle: float) -> tuple[float, int]:
    """:func:`hgchan.numeric.steady_period` of the signal's upward mean crossings after
    ``settle``: ``(median period, periods counted)``, nan with fewer than two crossings."""
    return numeric.steady_period(find_upward_crossings(t, signal), settle)


def as_full(scene: Scene) -> Scene:
    """The scene's physical groups with the full model's effects (advection as it was)."""
    return scene.replace(**FULL_EFFECTS)


def as_reduced(scene: Scene, *, storage: bool, Q: float | None = None) -> Scene:
    water = "quasi-static-storage" if storage else "quasi-static"
    return scene.replace(**REDUCED_EFFECTS, water=water,
                         Q=scene.coupling if Q is None else Q)


@dataclass
class ModelComparison:
    """Both models on one scene at one strain."""

    scene: Scene
    strain: float
    full: Any
    reduced: Any
    full_period: float
    reduced_period: float
    Q_used: float
    storage: bool
    notes: list[str] = field(default_factory=list)

    @property
    def period_ratio(self) -> float:
        return self.reduced_period / self.full_period

    def to_dict(self) -> dict[str, Any]:
        num = finite_or_none
        return {"scene": self.scene.name, "strain": self.strain, "Q_used": self.Q_used,
                "Q_physical": self.scene.physical_coupling, "storage": self.storage,
                "full_period": num(self.full_period),
                "reduced_period": num(self.reduced_period),
                "period_ratio": num(self.period_ratio), "notes": self.notes,
                "full_wall_time": self.full.stats["wall_time"],
                "reduced_wall_time": self.reduced.stats["wall_time"]}


def compare_models(scene: Scene, *, duration: float = 600.0, strain: float | None = None,
                   Q: float | None = None, storage: bool = False, cells: int | None = None,
                   settle: float | None = None, **full_options: Any) -> ModelComparison:
    """Run the full and the reduced model of a scene and compare their periods."""
    from hgchan.channel import channel_for

    from hgchan.errors import checked
    from hgchan.numeric import MAX_DURATION

    duration = checked("duration", duration, low=0, high=MAX_DURATION, low_open=True)
    E = scene.E if strain is None else float(strain)
    schedule = StrainSchedule.constant(E, duration)
    settle = duration / 3 if settle is None else settle
    if cells is not None:
        full_options["cells"] = cells
    full = channel_for(as_full(scene), "full", **full_options).transmit(schedule)
    red_scene = as_reduced(scene, storage=storage, Q=Q)
    reduced = channel_for(red_scene, "reduced").transmit(schedule)
    t_full, n_full = steady_period(full.t, full.width[:, 0], settle)
    t_red, n_red = steady_period(reduced.t, reduced.width[:, 0], settle)
    notes = [f"Q = ell/(delta Da) = {scene.physical_coupling:g} from the physical groups; "
             f"the reduced model used Q = {red_scene.coupling:g}"]
    if n_full < 2:
        notes.append(f"the full model completed fewer than 3 periods after tau = {settle:g}: "
                     "run longer (--duration)")
    return ModelComparison(scene, E, full, reduced, t_full, t_red, red_scene.coupling,
                           storage, notes)


@dataclass
class ReducedFit:
    """The reduced model calibrated on a full-model period."""

    target_period: float
    Q: float | None
    Q_message: str
    rate_scale: float
    period_at_Q: float
    phase_lag: float = math.nan
    """Phase of the rate-fitted reduced Y2 behind the full model's Y at x = ell, in periods
    (in [-0.5, 0.5); nan without a full trace)."""


def phase_lag(t_a: np.ndarray, a: np.ndarray, t_b: np.ndarray, b: np.ndarray,
              period: float, settle: float) -> float:
    """Phase of b's upward mean crossings behind a's, in periods, in [-0.5, 0.5): the
    circular mean of (crossing of b - last crossing of a) / period."""
    ca = find_upward_crossings(t_a, a)
    cb = find_upward_crossings(t_b, b)
    ca, cb = ca[ca > settle], cb[cb > settle]
    if ca.size == 0 or cb.size == 0 or not math.isfinite(period):
        return math.nan
    angle = 2 * np.pi * (cb - ca[-1]) / period
    lag = float(np.angle(np.mean(np.exp(1j * angle)))) / (2 * np.pi)
    return (lag + 0.5) % 1.0 - 0.5


def fit_reduced(scene: Scene, target_period: float, *, strain: float = 0.0,
                storage: bool = False, duration: float | None = None,
                full_trace: Any = None) -> ReducedFit:
    """Fit the reduced model's Q (and a rate multiplier) to a measured period.

    The period depends on Q only at weak coupling; above Q ~ 1 it is flat (docs/design.md §4), so
    a Q fit is reported as "not identifiable" when the target lies outside the range the
    reduced model reaches over Q in [1e-3, 1e4]. The rate multiplier k (both kappas times k)
    rescales time exactly: T(k) = T(1)/k at the scene's Q.
    """
    from scipy.optimize import brentq

    from hgchan.channel import channel_for

    if not (math.isfinite(target_period) and target_period > 0):
        raise InputError("target_period", target_period, "must be a positive period")
    dur = duration or max(12 * target_period, 600.0)

    def period(Q: float, rate: float = 1.0) -> float:
        sc = as_reduced(scene, storage=storage, Q=Q).replace(
            kappa1=scene.kappa1 * rate, kappa2=scene.kappa2 * rate)
        tr = channel_for(sc, "reduced").transmit(StrainSchedule.constant(strain, dur))
        return steady_period(tr.t, tr.width[:, 0], dur / 3)[0]

    base = period(scene.coupling)
    grid = np.logspace(-3, 4, 15)
    values = np.array([period(q) for q in grid])
    diff = values - target_period
    ok = np.isfinite(diff)
    Q_fit, message = None, ""
    idx = np.flatnonzero(ok[:-1] & ok[1:] & (np.sign(diff[:-1]) != np.sign(diff[1:])))
    if idx.size:
        k = int(idx[0])
        Q_fit = float(10 ** brentq(lambda lq: period(10 ** lq) - target_period,
                                   math.log10(grid[k]), math.log10(grid[k + 1]), xtol=1e-3))
        message = f"Q = {Q_fit:.4g} reproduces the period"
    else:
        lo, hi = np.nanmin(values), np.nanmax(values)
        message = (f"not identifiable: over Q in [1e-3, 1e4] the reduced period spans "
                   f"{lo:.4g}..{hi:.4g}, the target is {target_period:.4g}")
    rate = base / target_period
    lag = math.nan
    if full_trace is not None:
        sc = as_reduced(scene, storage=storage).replace(kappa1=scene.kappa1 * rate,
                                                        kappa2=scene.kappa2 * rate)
        horizon = float(full_trace.t[-1])
        red = channel_for(sc, "reduced").transmit(StrainSchedule.constant(strain, horizon))
        lag = phase_lag(full_trace.t, full_trace.extra["Y_walls"][:, 1], red.t, red.Y[:, 1],
                        target_period, horizon / 3)
    return ReducedFit(target_period, Q_fit, message, rate, base, lag)
