r"""Steady oscillation of the two gels at a constant strain (``hgchan simulate``).

The sender gel is held at one strain :math:`E` for ``duration`` (tau); after a ``settle``
time the period of each gel is measured from its own :math:`Y_i(\tau)`: the upward crossings
of the running mean (:func:`hgchan.receiver.find_upward_crossings`), one period between
consecutive crossings that both lie at or after ``settle``. :math:`Y_i` is used rather than
the width because with :math:`m = \infty` the sender gel's width does not switch
(:math:`\Phi_2^- = \Phi_2^+ = (1+E)^3`, docs/design.md §5.8); gel 1's width period (what the
receiver sees) is reported too.

The gels are *locked* when they oscillate the same number of times after ``settle`` (within
one crossing) and :math:`|T_1/T_2 - 1| < 10^{-3}`.

Beside the measurement: the strong-coupling formula at :math:`E` with the paper's and the
volume weighting (``nan`` where the formula does not apply, :math:`(1+B)^2/(4A) \le Y^*`),
and the single-oscillator period :math:`(1+B)^2/(4A^2)` (leading order in :math:`1/B`: a
few per cent low at :math:`B = 15`, docs/design.md §5.1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from hgchan.errors import InputError
from hgchan.numeric import MAX_DURATION, finite_or_none

if TYPE_CHECKING:
    from hgchan.channel import ChannelTrace
    from hgchan.scenes import Scene

__all__ = ["LOCK_RTOL", "SignalPeriod", "SteadyState", "steady_state"]

#: relative period mismatch below which two gels counting the same oscillations are locked
LOCK_RTOL = 1e-3


@dataclass(frozen=True)
class SignalPeriod:
    """The period of one signal (``"Y1"``, ``"Y2"``, ``"a1"``) after the settle time.

    Attributes:
        signal: which time series.
        crossings: all upward mean crossings of the record.
        settled: the crossings at or after the settle time.
        periods: differences of consecutive settled crossings.
        mean: mean of ``periods`` (nan if there is none).
        spread: sample standard deviation of ``periods`` (nan with fewer than two).
    """

    signal: str
    crossings: np.ndarray
    settled: np.ndarray
    periods: np.ndarray
    mean: float
    spread: float

    @property
    def count(self) -> int:
        """Number of measured periods."""
        return int(self.periods.size)

    def to_dict(self) -> dict[str, Any]:
        return {"signal": self.signal, "mean": finite_or_none(self.mean),
                "spread": finite_or_none(self.spread),
                "count": self.count, "crossings_after_settle": int(self.settled.size),
                "periods": [float(p) for p in self.periods]}


def _signal_period(signal: str, t: np.ndarray, values: np.ndarray,
                   settle: float) -> SignalPeriod:
    from hgchan.receiver import find_upward_crossings

    crossings = find_upward_crossings(t, values, detrend=False)  # Y itself: no sensor
    settled = crossings[crossings >= settle]
    periods = np.diff(settled)
    mean = float(np.mean(periods)) if periods.size else math.nan
    spread = float(np.std(periods, ddof=1)) if periods.size > 1 else math.nan
    return SignalPeriod(signal, crossings, settled, periods, mean, spread)


@dataclass(frozen=True)
class SteadyState:
    """Measured steady periods of both gels at one strain, beside the formulas.

    Attributes:
        scene: the simulated scene.
        strain: the sender gel's constant strain E.
        duration, settle: simulated time and the leading part left out of the measurement.
        gel1, gel2: period of Y1 (receiver) and Y2 (sender).
        width1: period of gel 1's width, what the receiver measures.
        locked: same number of oscillations (within one) and :math:`|T_1/T_2-1| <` 1e-3.
        ratio: :math:`T_1/T_2` (nan if either is unmeasured).
        formula_paper, formula_volume, formula_storage: strong-coupling period at
            ``strain``, paper, volume and storage weighting (the last the full model's: its
            water gap stores species, docs/design.md §5.7); nan where the formula does not
            apply.
        single_oscillator: :math:`(1+B)^2/(4A^2)`, one Brusselator at rate 1.
        trace: the channel's time series.
    """

    scene: Scene
    strain: float
    duration: float
    settle: float
    gel1: SignalPeriod
    gel2: SignalPeriod
    width1: SignalPeriod
    locked: bool
    ratio: float
    formula_paper: float
    formula_volume: float
    formula_storage: float
    single_oscillator: float
    trace: ChannelTrace

    @property
    def gels(self) -> tuple[SignalPeriod, SignalPeriod]:
        return self.gel1, self.gel2

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-ready dict (``nan`` as ``None``), without the time series."""
        from hgchan.link import coupling_record

        return {
            "scene": self.scene.name, "model": self.trace.model,
            **coupling_record(self.scene, self.trace.model), "strain": self.strain,
            "duration": self.duration, "settle": self.settle,
            "gel1": self.gel1.to_dict(), "gel2": self.gel2.to_dict(),
            "width1": self.width1.to_dict(),
            "locked": self.locked, "ratio": finite_or_none(self.ratio),
            "formula_paper": finite_or_none(self.formula_paper),
            "formula_volume": finite_or_none(self.formula_volume),
            "formula_storage": finite_or_none(self.formula_storage),
            "single_oscillator": finite_or_none(self.single_oscillator),
            "solver": dict(self.trace.stats),
        }


def _formula(scene: Scene, strain: float, weighting: str) -> float:
    from hgchan.physics.periods import strong_coupling_period

    try:
        return strong_coupling_period(
            strain, A=scene.A, B=scene.B, Y_star=scene.Y_star, Phi_inf=scene.Phi_inf,
            m=scene.m, weighting=weighting, kappa1=scene.kappa1, kappa2=scene.kappa2,
            rate_law=scene.rate_law, **({"ell": scene.ell} if weighting == "storage" else {}))
    except InputError:
        return math.nan


def _check(name: str, value: Any, lo: float, hi: float, what: str) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise InputError(name, value, f"must be a number {what}") from None
    if not (math.isfinite(x) and lo <= x < hi):
        raise InputError(name, value, f"must be {what}")
    return x


def steady_state(scene: Scene, strain: float | None = None, duration: float = 1000.0,
                 settle: float | None = None, *, model: str | None = None,
                 **channel_options: Any) -> SteadyState:
    """Simulate ``scene`` at a constant strain and measure each gel's steady period.

    Args:
        scene: the scene.
        strain: the sender gel's strain E in [0, 1); ``None`` takes the scene's ``E``.
        duration: simulated time (tau).
        settle: leading time left out of the measurement; ``None`` = ``duration / 3``.
        model: channel model to force (default: the cheapest that supports the scene).
        channel_options: passed to the channel (``rtol``, ``atol``, ...).

    Raises:
        InputError: strain, duration or settle out of range, or no model for the scene.
        NumericalError: the integration failed.
    """
    from hgchan.channel import channel_for
    from hgchan.physics.periods import single_oscillator_period
    from hgchan.transmitter import StrainSchedule

    strain = scene.E if strain is None else strain
    E = _check("strain", strain, 0.0, 1.0, "in [0, 1)")
    T = _check("duration", duration, math.ulp(0.0), MAX_DURATION * (1 + 1e-15),
               f"positive, at most {MAX_DURATION:g} tau")
    if settle is None:
        S = T / 3.0
    else:
        S = _check("settle", settle, 0.0, T, f"in [0, duration = {T:g})")

    trace = channel_for(scene, model, **channel_options).transmit(
        StrainSchedule.constant(E, T))
    gel1 = _signal_period("Y1", trace.t, trace.Y[:, 0], S)
    gel2 = _signal_period("Y2", trace.t, trace.Y[:, 1], S)
    width1 = _signal_period("a1", trace.t, trace.width[:, 0], S)

    ratio = gel1.mean / gel2.mean if gel1.count and gel2.count else math.nan
    locked = bool(gel1.count and gel2.count
                  and abs(gel1.settled.size - gel2.settled.size) <= 1
                  and abs(ratio - 1.0) < LOCK_RTOL)
    return SteadyState(
        scene=scene, strain=E, duration=T, settle=S, gel1=gel1, gel2=gel2, width1=width1,
        locked=locked, ratio=ratio,
        formula_paper=_formula(scene, E, "paper"), formula_volume=_formula(scene, E, "volume"),
        formula_storage=_formula(scene, E, "storage"),
        single_oscillator=single_oscillator_period(scene.A, scene.B), trace=trace)
