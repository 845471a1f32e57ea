"""hgchan.analysis.oscillators.spectra: Welch peaks of known sinusoids, resampling at jumps."""


import numpy as np
import pytest

from hgchan.analysis.oscillators.spectra import resample_uniform, welch_psd

def test_welch_peak_of_a_sinusoid_on_an_irregular_grid(rng):
    t = np.sort(rng.uniform(0.0, 3000.0, 40000))
    T = 7.3
    y = 2.0 + np.sin(2 * np.pi * t / T)
    sp = welch_psd(t, y)
    (period, power), *_ = sp.dominant_periods(3)
    assert period == pytest.approx(T, rel=2e-3)
    assert power == 1.0
    assert sp.broadband_fraction() < 1e-3
    # two tones: both found, the stronger first
    y2 = np.sin(2 * np.pi * t / 7.3) + 0.3 * np.sin(2 * np.pi * t / 1.9)
    peaks = welch_psd(t, y2).dominant_periods(2)
    assert [p for p, _ in peaks] == pytest.approx([7.3, 1.9], rel=3e-3)
    # white noise has no lines
    assert welch_psd(t, rng.normal(size=t.size)).broadband_fraction() > 0.5


def test_resample_uniform_keeps_the_value_after_a_jump():
    t = np.array([0.0, 1.0, 1.0, 2.0])
    y = np.array([0.0, 0.0, 1.0, 1.0])
    tu, yu = resample_uniform(t, y, dt=0.5)
    assert np.allclose(tu, [0, 0.5, 1.0, 1.5, 2.0])
    assert np.allclose(yu, [0, 0, 1, 1, 1])
