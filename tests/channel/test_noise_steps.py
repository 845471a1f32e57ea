"""Step control with chemical noise: what the extra steps of a noisy run buy.

A noisy run takes more steps than ``span / noise_dt`` (the cap alone): on PRR at
``chemical_noise = 0.01`` (seed 3, rtol 1e-5) 648k accepted and 174k rejected steps, against
15.6k + 0.6k quiet and 225k for the cap (2.9x the cap, 42x quiet). The cause is no defect
of the splitting or of the controller (the cap does not reset the controller's h, no event
chatters: 218 events with and without noise, and the predictive controller is not it:
without it 593k + 207k). Each kick moves the state by far more than the tolerance
(sigma sqrt(a h) ~ 1.5e-3 against rtol X ~ 7e-7 in the slow phase, X ~ 0.07), off the slow
manifold, and the next step's error estimate is that of the relaxation it starts. In the
phase X > 20 (Y slaved at the rate X^2 ~ 2500) this gives 216k steps over 48 tau, median
h 1.5e-4; in the slow phase 408k over 2134 tau, median h 5e-3.

Those steps in a stiff phase are what keeps the noise right there. The split scheme (an
exact relaxation over h, then a kick with the variance of h) gives an Ornstein-Uhlenbeck
mode of rate lambda the stationary variance s^2 h / (1 - exp(-2 |lambda| h)) instead of
s^2 / (2 |lambda|): a factor 2z / (1 - exp(-2z)), z = |lambda| h, 1 + z for small z and
2z for large. At h = noise_dt it is 12 for |lambda| = 600. Measuring the error of a step
against the size of the last kick (10 % of it) brings PRR to 244k steps (1.01x quiet + cap)
but the stiff focus below to a variance of Y 6.3x the linear-noise value (1.6x today):
:func:`test_stiff_noise_variance_stays_near_the_linear_noise_approximation` fails then.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import solve_continuous_lyapunov

from hgchan.channel import channel_for
from hgchan.scenes import Scene
from hgchan.transmitter import StrainSchedule

#: the Brusselator's reactions (1: -> X, 2: B + X -> Y, 3: 2X + Y -> 3X, 4: X ->)
NU = np.array([[1.0, 0.0], [-1.0, 1.0], [1.0, -1.0], [-1.0, 0.0]])


def _linear_noise(A, B, sigma):
    """Stationary covariance of the linearised CLE at the fixed point (A, B/A) and the
    Jacobian's eigenvalues: J S + S J^T + D = 0, D = sigma^2 sum_j a_j nu_j nu_j^T."""
    X, Y = A, B / A
    J = np.array([[B - 1.0, A * A], [-B, -A * A]])
    a = np.array([A, B * X, X * X * Y, X])
    D = sigma**2 * np.einsum("j,ji,jk->ik", a, NU, NU)
    return solve_continuous_lyapunov(J, -D), np.linalg.eigvals(J).real


def test_stiff_noise_variance_stays_near_the_linear_noise_approximation():
    """A stiff stable focus, A = 30, B = 300 (eigenvalues -1.5 and -599.5: |lambda| noise_dt
    = 6 in the fast mode), uncoupled and unresponsive gels: the stationary covariance of a
    noisy run against the linear-noise approximation. The splitting over-estimates the
    fast mode's variance by 2z / (1 - exp(-2z)) (module docstring): 12 at h = noise_dt.
    The error control keeps h |lambda| near 1 after the kicks (mean h 1.6e-3 over 1000
    tau): Y's variance 1.57x, X's 1.19x. Bounds 2 and 1.5 (the slow mode, 600 samples per
    gel and seed over 400 tau: ~6 % statistical error on a variance)."""
    A, B, sigma = 30.0, 300.0, 0.01
    predicted, eig = _linear_noise(A, B, sigma)
    assert min(eig) < -599 and max(eig) > -1.6
    ratios = []
    for seed in (0, 1):
        scene = Scene(A=A, B=B, Q=0.0, Phi_inf=1.0, Y_star=1e4, X0=A, Y0=B / A,
                      chemical_noise=sigma, seed=seed)
        trace = channel_for(scene).transmit(StrainSchedule.constant(0.0, 410.0))
        grid = np.arange(10.0, 410.0, 0.05)
        samples = np.concatenate([np.column_stack([np.interp(grid, trace.t, trace.X[:, g]),
                                                   np.interp(grid, trace.t, trace.Y[:, g])])
                                  for g in (0, 1)])
        measured = np.cov(samples.T)
        ratios.append(np.diag(measured) / np.diag(predicted))
        assert np.allclose(samples.mean(axis=0), [A, B / A], rtol=2e-3)
    ratio = np.mean(ratios, axis=0)
    assert 0.9 < ratio[0] < 1.5, ratio
    assert 1.0 < ratio[1] < 2.0, ratio
