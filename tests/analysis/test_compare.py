"""Model comparison helpers: phase lag and the reduced-model fit."""

import numpy as np
import pytest

from hgchan.analysis.compare import fit_reduced, phase_lag
from hgchan.scenes import load_scene


@pytest.mark.parametrize("shift", [0.0, 0.1, 0.25, -0.3, 0.45])
def test_phase_lag_of_shifted_sines(shift):
    t = np.linspace(0.0, 500.0, 20001)
    period = 37.0
    a = np.sin(2 * np.pi * t / period)
    b = np.sin(2 * np.pi * (t / period - shift))
    assert phase_lag(t, a, t, b, period, 100.0) == pytest.approx(shift, abs=2e-3)


def test_rate_fit_reproduces_a_target_period(reference_period):
    scene = load_scene("paper-send-signal")
    # twice the independent reference period at E = 0.2 (2 x 42.015): every rate halved
    # (reactions and coupling alike) doubles the period along the same orbit
    fit = fit_reduced(scene, 2 * reference_period(0.2), strain=0.2, duration=1200.0)
    assert fit.rate_scale == pytest.approx(0.5, rel=1e-3)
    # the period is flat in Q above ~1 but grows at weak coupling, so 84 is reachable
    assert fit.Q is None or fit.Q < 1.0
