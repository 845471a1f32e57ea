r"""Theory beside Monte Carlo: the symbol error rate of the zero-crossing/formula receiver
predicted from the period jitter at steady state and a Gaussian decision model.

**Jitter at steady state.** For each level :math:`E_j` the channel runs at that constant
strain (no symbol changes, so no inter-symbol interference) with the scene's noise
(chemical Langevin noise and/or measurement noise) for ``windows`` windows of the
protocol's :math:`\Delta\tau` after a warm-up; the receiver measures each window as it
would in a message (same settle periods, same median of the used periods). That gives,
per level, the centre :math:`\mu_j` (median) and width :math:`s_j` (1.4826 times the
median absolute deviation: the Gaussian core, not the outliers) of the *window
estimate* :math:`\hat T` (the averaging over the :math:`m \approx \Delta\tau/T_j - 2`
used periods and its correlations are in :math:`s_j`, not modelled), and the fraction
:math:`\varepsilon_j` of windows without a period (erasures).

**Gaussian decision model.** The formula decoder decides the level whose strain is
nearest the strain the formula reads from :math:`\hat T`; :math:`T(E)` is monotone, so the
decision regions are period intervals bounded by the formula periods of the strain
midpoints, :math:`\theta_{j\pm} = T_\mathrm{formula}((E_j + E_{j\pm1})/2)` (none beyond the
outer levels). With :math:`\hat T \sim \mathcal N(\mu_j, s_j^2)`,

.. math::

    P_j = \varepsilon_j + (1 - \varepsilon_j)\left[
        Q\!\left(\frac{\mu_j - \theta_{j-}^{\mathrm{lo}}}{s_j}\right)
      + Q\!\left(\frac{\theta_{j+}^{\mathrm{hi}} - \mu_j}{s_j}\right)\right],
    \qquad Q(x) = \tfrac12 \operatorname{erfc}(x/\sqrt2),

where :math:`\theta^{\mathrm{lo}} < \theta^{\mathrm{hi}}` are the interval's ends in
period (a missing end contributes 0), and for equiprobable symbols

.. math::

    \mathrm{SER}_\mathrm{theory} = \frac1M \sum_j P_j .

**Where it parts from Monte Carlo.** The model has no transient: in a message the first
period after a strain step is between levels (the receiver drops ``settle_periods`` of
them) and short symbols hold too few periods, so at small :math:`\Delta\tau` the measured
SER exceeds the prediction; a Gaussian tail also misjudges heavy tails (false crossings
under strong measurement noise give periods far from :math:`\mu_j`). Both widths are reported: the core
(MAD) prediction ``ser`` and the full-spread (standard deviation) one ``ser_std``, which
overweights those outliers as Gaussian tails; measured SERs at large :math:`\Delta\tau`
under measurement noise lie between the two, where the errors are the outliers alone
(``hgchan compare-receivers --theory`` prints both beside the measured SER and its 95 %
interval, with :func:`verdict`).

**Steady-state window model (erasures and the observed noise, no Gaussian).** The
Gaussian model turns a heavy-tailed window estimate into a normal one, and it misreads
erasures, which are a different mechanism. :func:`window_model` keeps the observation
model whole instead: per level, the receiver measures ``4 R`` windows of :math:`\Delta\tau`
placed at uniformly random phases on one steady record of :math:`R` symbol lengths (the
sensor's frames, noise, drift and quantisation as in a message), and

.. math::

    P_j = \varepsilon_j + \Pr\nolimits_j\bigl(\hat T \notin (\theta^{\mathrm{lo}}_j,
          \theta^{\mathrm{hi}}_j)\bigr),

the share of windows without a period (erasure) plus the share whose estimate leaves the
decision interval, counted, not fitted; ``ser_window`` is their mean over the levels. What
it leaves out is the message itself: the transient after a strain step. Measured on
paper-ternary (zero-crossing/formula, 1000 symbols a cell, measurement noise 5 and 10 %,
dtau 60, 90, 120, 180, 250) it lands within 1.5x of the measured SER wherever both are
at least 1e-3 (the Gaussian model: 0 against 0.064 at dtau 120 and 10 %), although most
windows of the slow levels hold no settled period there: the zero-crossing receiver
measures inside the window, and the transient changes little. Where it cannot give a
number it says so: when no window of any level failed, ``ser_window`` is ``None`` and
``window_bound`` the rule-of-three upper end :math:`3/(M \cdot 4R)` (95 %), with the reason.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

_MAD_TO_SIGMA = 1.482602218505602  # 1 / Phi^-1(3/4): the MAD of a Gaussian -> its sigma

__all__ = ["LevelJitter", "WindowModel", "decision_error", "gaussian_q", "level_jitter",
           "predict_ser", "thresholds", "verdict", "window_model"]




def gaussian_q(x: float) -> float:
    r""":math:`Q(x) = P(Z > x)` for a standard normal :math:`Z`.

    >>> round(gaussian_q(0.0), 12), round(gaussian_q(1.0), 6)
    (0.5, 0.158655)
    """
    return 0.5 * math.erfc(x / math.sqrt(2.0))


def decision_error(mean: float, sigma: float, low: float | None, high: float | None
                   ) -> float:
    r"""P(a Gaussian estimate :math:`\mathcal N(\mu, \sigma^2)` leaves ``(low, high)``);
    ``None`` is an open end. ``sigma = 0``: 0 inside, 1 outside.

    >>> round(decision_error(0.0, 1.0, -2.0, 2.0), 6)   # 2 Q(2)
    0.0455
    """
    if not np.isfinite(mean):
        return 1.0
    if sigma <= 0:
        inside = (low is None or mean > low) and (high is None or mean < high)
        return 0.0 if inside else 1.0
    p = 0.0
    if low is not None:
        p += gaussian_q((mean - low) / sigma)
    if high is not None:
        p += gaussian_q((high - mean) / sigma)
    return min(p, 1.0)


def thresholds(scene: Any, protocol: Any) -> list[tuple[float | None, float | None]]:
    """Per level, the period interval the formula decoder maps to it (module docstring)."""
    from hgchan.decoder import FormulaDecoder

    formula = FormulaDecoder(scene, protocol)
    levels = np.asarray(protocol.levels, dtype=float)
    mids = [formula.period_of_strain(0.5 * (a + b)) for a, b in zip(levels[:-1], levels[1:])]
    out = []
    for j in range(levels.size):
        bounds = [mids[j - 1] if j > 0 else None, mids[j] if j < len(mids) else None]
        finite = [b for b in bounds if b is not None]
        lo = min(finite) if len(finite) == 2 else None
        hi = max(finite) if len(finite) == 2 else None
        if len(finite) == 1:   # an outer level: open on the side away from its neighbour
            ref = formula.period_of_strain(float(levels[j]))
            lo, hi = (finite[0], None) if ref > finite[0] else (None, finite[0])
        out.append((lo, hi))
    return out


@dataclass(frozen=True)
class LevelJitter:
    """Window estimates at one constant level: mean, standard deviation, erasure share."""

    level: float
    mean: float
    sigma: float
    sigma_std: float
    erasures: float
    windows: int
    used_periods: float


def level_jitter(scene: Any, protocol: Any, level: float, windows: int = 60,
                 seed: int = 0, warmup: float = 300.0, settle_periods: int = 1
                 ) -> LevelJitter:
    """Run the channel at constant strain ``level`` and measure ``windows`` windows of
    ``protocol.dtau`` with the zero-crossing receiver (module docstring)."""
    from hgchan.channel import channel_for
    from hgchan.link import observe_width
    from hgchan.receiver import make_receiver
    from hgchan.transmitter import StrainSchedule

    dtau = protocol.dtau + protocol.guard
    run = scene.replace(seed=int(seed)) if scene.chemical_noise else scene
    total = warmup + windows * dtau
    trace = channel_for(run).transmit(StrainSchedule.constant(float(level), total))
    t, w = observe_width(trace.t, trace.receiver_width, scene.measurement_noise, seed)
    starts = warmup + dtau * np.arange(windows) + protocol.guard
    win = np.column_stack([starts, warmup + dtau * (np.arange(windows) + 1)])
    periods = make_receiver("zero-crossing", settle_periods=settle_periods).receive(t, w, win)
    T = np.asarray(periods.periods, dtype=float)
    ok = np.isfinite(T)
    used = np.mean([len(p.used) for p in periods]) if len(periods) else float("nan")
    centre = float(np.median(T[ok])) if ok.any() else float("nan")
    sigma = float(_MAD_TO_SIGMA * np.median(np.abs(T[ok] - centre))) if ok.sum() > 1 else 0.0
    sigma_std = float(np.std(T[ok], ddof=1)) if ok.sum() > 1 else 0.0
    return LevelJitter(float(level), centre, sigma, sigma_std, float(1 - ok.mean()),
                       int(windows), float(used))


@dataclass(frozen=True)
class WindowModel:
    """The steady-state window model at one level (module docstring)."""

    level: float
    p_error: float
    erasures: float
    outside: float
    unsettled: float
    windows: int


def window_model(scene: Any, protocol: Any, level: float,
                 bounds: tuple[float | None, float | None], *, symbols: int = 150,
                 seed: int = 0, warmup: float = 300.0, settle_periods: int = 1
                 ) -> WindowModel:
    """Measure ``4 * symbols`` windows at random phases on a steady record of ``symbols``
    symbol lengths at ``level`` and count erasures and estimates outside ``bounds``."""
    from hgchan.channel import channel_for
    from hgchan.receiver import make_receiver
    from hgchan.receiver.sensor import Sensor
    from hgchan.transmitter import StrainSchedule

    dtau = protocol.dtau
    run = scene.replace(seed=int(seed)) if scene.chemical_noise else scene
    total = warmup + symbols * (dtau + protocol.guard) + dtau
    trace = channel_for(run).transmit(StrainSchedule.constant(float(level), total))
    t, w = Sensor.of_scene(scene, int(seed)).observe(trace.t, trace.receiver_width)
    n = 4 * int(symbols)
    starts = warmup + np.random.default_rng(seed).uniform(0.0, total - warmup - dtau, n)
    win = np.column_stack([starts, starts + dtau])
    periods = make_receiver("zero-crossing", settle_periods=settle_periods).receive(t, w, win)
    T = np.asarray(periods.periods, dtype=float)
    erased = ~np.isfinite(T)
    lo, hi = bounds
    out = np.zeros(n, dtype=bool)
    if lo is not None:
        out |= ~erased & (T < lo)
    if hi is not None:
        out |= ~erased & (T > hi)
    unsettled = float(np.mean([st == "unsettled" for st in periods.status]))
    return WindowModel(float(level), float(np.mean(erased | out)), float(erased.mean()),
                       float(out.mean()), unsettled, n)


def predict_ser(scene: Any, protocol: Any, windows: int = 60, seed: int = 0,
                window_symbols: int = 150) -> dict[str, Any]:
    """The theory's SER (module docstring) with the per-level inputs: the Gaussian
    model's ``ser`` and ``ser_std``, and the steady-state window model's ``ser_window``
    (``None`` below its resolution, with ``window_bound`` and ``window_reason``)."""
    bounds = thresholds(scene, protocol)
    rows, total, total_std, total_win = [], 0.0, 0.0, 0.0
    M = len(protocol.levels)
    failed = 0
    for j, level in enumerate(protocol.levels):
        jit = level_jitter(scene, protocol, level, windows, seed=seed + 7919 * j)
        lo, hi = bounds[j]
        p, p_std = (jit.erasures + (1 - jit.erasures) * decision_error(jit.mean, s, lo, hi)
                    for s in (jit.sigma, jit.sigma_std))
        total, total_std = total + p / M, total_std + p_std / M
        wm = window_model(scene, protocol, level, bounds[j], symbols=window_symbols,
                          seed=seed + 104729 + 7919 * j)
        total_win += wm.p_error / M
        failed += int(round(wm.p_error * wm.windows))
        rows.append({"level": float(level), "mean_period": jit.mean, "sigma": jit.sigma,
                     "sigma_std": jit.sigma_std, "erasures": jit.erasures,
                     "used_periods": jit.used_periods, "threshold_low": lo,
                     "threshold_high": hi, "p_error": p, "p_error_std": p_std,
                     "p_error_window": wm.p_error, "erasures_window": wm.erasures,
                     "outside_window": wm.outside, "unsettled_window": wm.unsettled})
    return {"ser": total, "ser_std": total_std, "levels": rows, "windows_per_level": windows,
            "ser_window": total_win if failed else None,
            "window_bound": None if failed else 3.0 / (4 * int(window_symbols) * M),
            "window_reason": None if failed else (
                f"no window of {4 * int(window_symbols)} a level failed: the SER is below "
                f"{3.0 / (4 * int(window_symbols) * M):.2g} (95 %, rule of three), the "
                "model's resolution"),
            "window_windows_per_level": 4 * int(window_symbols)}


def verdict(predicted: float, low: float, high: float) -> str:
    """Where a prediction stands against a measured 95 % interval.

    >>> verdict(0.05, 0.02, 0.08), verdict(0.2, 0.02, 0.08), verdict(0.0, 0.02, 0.08)
    ('inside', 'above (x2.5 the upper end)', 'below (x0 the lower end)')
    """
    if low <= predicted <= high:
        return "inside"
    if predicted > high:
        return f"above (x{predicted / high:.2g} the upper end)"
    return f"below (x{predicted / low:.2g} the lower end)" if low > 0 else "below"
