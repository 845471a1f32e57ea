r"""The supplement's analyses of two coupled Brusselators (``hgchan analyze``).

One module per concept:

- :mod:`~hgchan.analysis.oscillators.systems`: the supplement's ``coupled_system`` and the
  reduced model in one switching mode (right-hand sides and Jacobians, from
  :mod:`hgchan.physics.kinetics`);
- :mod:`~hgchan.analysis.oscillators.fixed_points`: every fixed point of a mode and of a
  scene;
- :mod:`~hgchan.analysis.oscillators.branches`: fixed points followed over Q, and the
  thresholds on them (Hopf, real crossings, folds, border collisions);
- :mod:`~hgchan.analysis.oscillators.hysteresis`: simulated amplitude over Q from rest and
  sweeping up and down;
- :mod:`~hgchan.analysis.oscillators.stability`: all of the above for one system, with
  findings in words (``hgchan analyze stability``);
- :mod:`~hgchan.analysis.oscillators.locking`: period locking (``hgchan analyze locking``);
- :mod:`~hgchan.analysis.oscillators.spectra`: Welch spectra and phase planes
  (``hgchan analyze spectrum``).

The figures are in :mod:`hgchan.plotting.oscillators`. Every public name is re-exported
here (``from hgchan.analysis.oscillators import stability_analysis``).
"""

from __future__ import annotations

from hgchan.analysis.oscillators.branches import (Branch, Threshold, bisect, geometric_mid,
                                                  track_branches, true_intervals)
from hgchan.analysis.oscillators.fixed_points import (FixedPoint, ModelSystem, fixed_points,
                                                      mode_fixed_points, newton_polish,
                                                      state_distance)
from hgchan.analysis.oscillators.hysteresis import (QUASI_STATIC_KICK, SweepPoint, Transition,
                                                    amplitude_sweep, simulate_state)
from hgchan.analysis.oscillators.locking import (LockingAnalysis, LockingPoint, Plateau,
                                                 find_plateaus, locking_analysis,
                                                 measure_periods)
from hgchan.analysis.oscillators.spectra import (Spectrum, SpectrumRun, resample_uniform,
                                                 spectrum_runs, welch_psd)
from hgchan.analysis.oscillators.stability import (StabilityAnalysis, findings,
                                                   stability_analysis)
from hgchan.analysis.oscillators.systems import (MODES, NO_SWITCH_Y_STAR, ModeRates,
                                                 coupled_jacobian, coupled_rhs,
                                                 coupled_system_scene, kernel_jacobian,
                                                 kernel_rhs, mode_rates, model_jacobian,
                                                 model_rhs)

__all__ = [
    "MODES", "NO_SWITCH_Y_STAR", "QUASI_STATIC_KICK",
    "Branch", "FixedPoint", "LockingAnalysis", "LockingPoint", "ModeRates", "ModelSystem",
    "Plateau", "Spectrum", "SpectrumRun", "StabilityAnalysis", "SweepPoint", "Threshold",
    "Transition",
    "amplitude_sweep", "bisect", "coupled_jacobian", "coupled_rhs", "coupled_system_scene",
    "find_plateaus", "findings", "fixed_points", "geometric_mid", "kernel_jacobian",
    "kernel_rhs", "locking_analysis", "measure_periods", "mode_fixed_points", "mode_rates",
    "model_jacobian", "model_rhs", "newton_polish", "resample_uniform", "simulate_state",
    "spectrum_runs", "stability_analysis", "state_distance", "track_branches",
    "true_intervals", "welch_psd",
]
