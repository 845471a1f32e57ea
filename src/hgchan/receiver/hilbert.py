r"""The ``hilbert`` receiver: instantaneous phase of the analytic signal -> periods per window.

The width is sampled on a uniform grid (:func:`hgchan.receiver._signal.uniform`; of step
at most :math:`T_{lo}/32` however long the record, built and transformed a piece at a time
where that is finer than the record's own grid: :func:`~hgchan.receiver._signal.grid_step`,
:func:`~hgchan.receiver._signal.record_analytic`; 5040 letters had a step of 14 tau and
54 wrong symbols, all flagged; 0 now), smoothed
into a near-sinusoid :math:`\tilde w` and turned into the analytic signal

.. math::

    z(t) = \tilde w(t) + i\,\mathcal H[\tilde w](t) = a(t)\,e^{i\varphi(t)},\qquad
    f(t) = \frac{1}{2\pi}\frac{d\varphi}{dt}

(``scipy.signal.hilbert``). **Relaxation oscillations are not sinusoids**: the receiver
gel's width is a pulse train (swollen ~5 % of each period) whose harmonics are as strong as
its fundamental, and the phase of such a signal races through the pulse and crawls between
pulses, or even wraps twice a period. Two things handle that
(:func:`hgchan.receiver._signal.analytic`): the width is low-passed (corner below every
fundamental, 4th-order roll-off) so the second harmonic is 16x weaker than the fundamental
and the phase is monotone; and the receiver never decides from :math:`f(t)` sample by sample
but from the times :math:`t_n` at which :math:`\varphi` passes whole cycles
:math:`2\pi n` (:func:`~hgchan.receiver._signal.cycle_times`): for any periodic waveform
these are exactly one period apart, whatever its shape. The periods per window are the
differences of consecutive :math:`t_n` in the window, judged like the zero-crossing's
(:func:`hgchan.receiver.base.periods_from_events`: settle, tolerance, quality).

Where the envelope :math:`a(t)` falls below a fifth of its median the phase is noise: no
cycle is counted there (a gel that stops oscillating gives erasures, not periods); those
passages are the window's ``rejected`` events. The filter smears a period change over about
one period, so the first period after a switch is skipped (``settle_periods``).
:attr:`WindowPeriods.track` holds :math:`(t, f(t))` for plots.
"""

from __future__ import annotations

import numpy as np

from hgchan.receiver._signal import cycle_times, record_analytic, typical_period
from hgchan.receiver.base import (
    Receiver,
    WindowPeriods,
    periods_from_events,
)

#: fraction of the median envelope below which the phase is not trusted
ENVELOPE_GATE = 0.2
#: the coarsest grid step used, in shortest periods (:func:`hgchan.receiver._signal.grid_step`)
H_MAX = 1.0 / 32.0


def analytic_phase(t: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(grid, unwrapped phase, envelope)`` of a validated trace; empty if it does not
    oscillate (fewer than two zero-crossing trigger crossings)."""
    t_hat, t_lo, t_hi, _ = typical_period(t, w)
    if not np.isfinite(t_hi):
        return np.empty(0), np.empty(0), np.empty(0)
    grid, z = record_analytic(t, w, 0.9 * t_lo, 1.1 * t_hi, t_hat, H_MAX * t_lo)
    if grid.size < 4:
        return np.empty(0), np.empty(0), np.empty(0)
    return grid, np.unwrap(np.angle(z)), np.abs(z)


def gated_cycles(grid: np.ndarray, phase: np.ndarray, envelope: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray]:
    """``(trusted cycle passages, all passages)``: a passage counts where the envelope is
    at least :data:`ENVELOPE_GATE` times its median."""
    events = cycle_times(grid, phase)
    if events.size == 0:
        return events, events
    a = np.interp(events, grid, envelope)
    return events[a >= ENVELOPE_GATE * float(np.median(envelope))], events


class HilbertReceiver(Receiver):
    """Whole-cycle passages of the analytic signal's phase (module docstring).

    Args:
        settle_periods: leading periods of each window to skip.
        tolerance: relative disagreement beyond which a window is ``"inconsistent"``.
    """

    name = "hilbert"
    #: the band-pass rings for about two periods: where the oscillation stops at the end of
    #: the last window, its last passages move by about 1 %
    contract_rtol = 2e-2

    def measure(self, t: np.ndarray, w: np.ndarray, windows: np.ndarray) -> WindowPeriods:
        grid, phase, env = analytic_phase(t, w)
        events, candidates = gated_cycles(grid, phase, env)
        track = None
        if grid.size > 1:
            track = (grid, np.gradient(phase, grid) / (2.0 * np.pi))
        return periods_from_events(events, windows, settle_periods=self.settle_periods,
                                   tolerance=self.tolerance, candidates=candidates,
                                   track=track)
