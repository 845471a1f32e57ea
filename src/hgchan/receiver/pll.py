r"""The ``pll`` receiver: a digital phase-locked loop -> phase and frequency at every sample.

The loop tracks the analytic signal :math:`z_k = a_k e^{i\varphi_k}` of the smoothed width
(:func:`hgchan.receiver._signal.analytic`; see :mod:`hgchan.receiver.hilbert` for why a
relaxation oscillation is smoothed first) on a grid of step :math:`h` with at least 64
samples per shortest period, however long the record
(:func:`hgchan.receiver._signal.record_analytic`: on 5040 letters the old grid's step of
14 tau had 15 116 of 15 120 symbols wrong, all flagged; 0 now). Phase detector,
proportional-integral loop filter and numerically controlled oscillator:

.. math::

    e_k = \operatorname{Im}\!\left(\frac{z_k}{|z_k|}\,e^{-i\theta_k}\right)
        = \sin(\varphi_k - \theta_k),\qquad
    \theta_{k+1} = \theta_k + h\,(\omega_k + 2\zeta\omega_n e_k),\qquad
    \omega_{k+1} = \omega_k + h\,\omega_n^2 e_k,

a second-order loop (natural frequency :math:`\omega_n = 2\pi\beta/\hat T`, damping
:math:`\zeta = 1/\sqrt 2`, ``bandwidth`` :math:`\beta = 1` by default): it follows a
frequency step with zero steady-state phase error within about :math:`1/(\zeta\omega_n)`,
i.e. :math:`\hat T/(2\pi\zeta\beta) \approx 0.23\,\hat T`. The earlier default
:math:`\beta = 0.25` (0.9 :math:`\hat T`) lagged a whole period behind every switch and
lost the symbols at :math:`\Delta\tau = 60` (viterbi: 12 of 100 wrong without noise, 14
with 10 % noise; 0 from :math:`\beta = 0.5` up); its input is band-passed already
(:func:`~hgchan.receiver._signal.analytic`), so the wider loop lets no more noise through
(0 errors at 10 % noise, :math:`\Delta\tau` = 60 and 250, :math:`\beta` from 0.5 to 4). It starts locked: :math:`\theta_0 =
\varphi_0`, :math:`\omega_0 = 2\pi/\hat T` (:math:`\hat T` the record's typical period).
Where the envelope is below a fifth of its median the detector is switched off
(:math:`e = 0`: the loop coasts at its last frequency) and no cycle is counted there.

The periods per window are the spacings of the times at which :math:`\theta` passes whole
cycles, judged like every receiver's (:func:`hgchan.receiver.base.periods_from_events`).
:attr:`WindowPeriods.track` holds :math:`(t_k, \omega_k / 2\pi)`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from hgchan.receiver._signal import cycle_times, record_analytic, typical_period
from hgchan.receiver.base import (
    DEFAULT_TOLERANCE,
    Receiver,
    WindowPeriods,
    check_positive,
    periods_from_events,
)
from hgchan.receiver.hilbert import ENVELOPE_GATE

_ZETA = 1.0 / np.sqrt(2.0)


def track_phase(z: np.ndarray, h: float, omega0: float, omega_n: float
                ) -> tuple[np.ndarray, np.ndarray]:
    """``(theta, omega)`` of the loop at every sample of ``z`` (module docstring); samples
    where ``z`` is 0 leave the loop coasting."""
    mag = np.abs(z)
    u = np.where(mag > 0, z / np.where(mag > 0, mag, 1.0), 0.0)
    theta = np.empty(z.size)
    omega = np.empty(z.size)
    th = float(np.angle(u[0])) if mag[0] > 0 else 0.0
    om = omega0
    kp, ki = 2.0 * _ZETA * omega_n * h, omega_n ** 2 * h
    block = 2 ** 16  # Python floats for one block at a time (a long record's would be GB)
    for k0 in range(0, z.size, block):
        ur, ui = u.real[k0:k0 + block].tolist(), u.imag[k0:k0 + block].tolist()
        for j in range(len(ur)):
            k = k0 + j
            theta[k], omega[k] = th, om
            c, s = np.cos(th), np.sin(th)
            e = ui[j] * c - ur[j] * s  # Im(u e^{-i theta})
            th += h * om + kp * e
            om += ki * e
    return theta, omega


class PLLReceiver(Receiver):
    """Digital phase-locked loop on the analytic signal (module docstring).

    Args:
        settle_periods: leading periods of each window to skip.
        tolerance: relative disagreement beyond which a window is ``"inconsistent"``.
        bandwidth: loop natural frequency as a fraction of the typical frequency.
    """

    name = "pll"
    #: the loop's band-pass rings as the hilbert receiver's does (about 1 % at a record's end)
    contract_rtol = 2e-2

    def __init__(self, *, settle_periods: int = 1, tolerance: float = DEFAULT_TOLERANCE,
                 bandwidth: Any = 1.0):
        super().__init__(settle_periods=settle_periods, tolerance=tolerance)
        self.bandwidth = check_positive("bandwidth", bandwidth)

    def measure(self, t: np.ndarray, w: np.ndarray, windows: np.ndarray) -> WindowPeriods:
        t_hat, t_lo, t_hi, _ = typical_period(t, w)
        grid = np.empty(0)
        if np.isfinite(t_hat):
            grid, z = record_analytic(t, w, 0.9 * t_lo, 1.1 * t_hi, t_hat, t_lo / 64.0)
        if grid.size < 4:
            return periods_from_events(np.empty(0), windows, settle_periods=self.settle_periods,
                                       tolerance=self.tolerance)
        env = np.abs(z)
        z[env < ENVELOPE_GATE * float(np.median(env))] = 0.0
        del env
        step = max(1, int(t_lo / 64.0 / (grid[1] - grid[0])))
        g, zs = grid[::step], z[::step]
        h = float(g[1] - g[0])
        theta, omega = track_phase(zs, h, 2.0 * np.pi / t_hat,
                                   2.0 * np.pi * self.bandwidth / t_hat)
        candidates = cycle_times(g, theta)
        trusted = np.interp(candidates, g, np.abs(zs)) > 0
        return periods_from_events(candidates[trusted], windows,
                                   settle_periods=self.settle_periods,
                                   tolerance=self.tolerance, candidates=candidates,
                                   track=(g, omega / (2.0 * np.pi)))
