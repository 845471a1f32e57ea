"""The ``pll`` receiver (hgchan.receiver.pll): a second-order digital phase-locked loop
on the analytic signal. Its loop equations (the module docstring) are checked on exact
complex exponentials: locked it stays locked, a frequency step is followed with zero
steady-state phase error, and with no input it coasts."""

import numpy as np
import pytest

from _signals import square_width
from hgchan.errors import InputError
from hgchan.receiver import make_receiver
from hgchan.receiver.pll import track_phase

T, H = 47.3, 0.1
OMEGA = 2 * np.pi / T
K = np.arange(3000)


def test_a_locked_loop_stays_locked():
    """z_k = exp(i (0.3 + omega h k)) with omega_0 = omega: the detector error is 0 at
    every step, so theta_k = 0.3 + omega h k and omega_k = omega exactly."""
    theta, omega = track_phase(np.exp(1j * (0.3 + OMEGA * H * K)), H, OMEGA, OMEGA)
    assert np.allclose(theta, 0.3 + OMEGA * H * K, atol=1e-9)
    assert np.allclose(omega, OMEGA, rtol=1e-12)


def test_a_frequency_step_is_followed_with_no_phase_error():
    """A type-2 loop (PI filter) tracks a frequency step with zero steady-state phase
    error: the step to 2 pi / 30 at k = 1000 settles within ~1/(zeta omega_n) = 0.23 T =
    110 samples; 2000 samples later omega matches and the phase error is ~0."""
    omega2 = 2 * np.pi / 30
    phase = np.where(K < 1000, OMEGA * H * K, OMEGA * H * 1000 + omega2 * H * (K - 1000))
    theta, omega = track_phase(np.exp(1j * phase), H, OMEGA, OMEGA)
    assert omega[-1] == pytest.approx(omega2, rel=1e-6)
    assert abs(np.angle(np.exp(1j * (theta[-1] - phase[-1])))) < 1e-6


def test_without_input_the_loop_coasts_at_its_last_frequency():
    z = np.exp(1j * OMEGA * H * K) * (K < 1500)
    theta, omega = track_phase(z, H, 1.1 * OMEGA, OMEGA)
    assert np.all(omega[1500:] == omega[1500])
    assert np.diff(theta[1500:]) == pytest.approx(H * omega[1500], rel=1e-12)


def test_a_pulse_train_is_measured_at_its_period():
    t, w = square_width(T, 0.05, 30 * T)
    got = make_receiver("pll").receive(t, w, np.array([[5 * T, 15 * T]]))[0]
    assert got.status == "ok"
    assert got.period == pytest.approx(T, rel=1e-4)


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), "wide"])
def test_a_bad_bandwidth_names_the_field(bad):
    with pytest.raises(InputError) as info:
        make_receiver("pll", bandwidth=bad)
    assert info.value.field == "bandwidth"
