"""The supplement's t1_t2_plot threshold ("beyond Q ~ 0.12 the numerical solutions become
stable") against an independent integration.

Reference: eq. ``coupled_system`` of the supplement (A = 1, B = 50, k = 10) written out
here, integrated by scipy's LSODA (rtol 1e-8, analytic Jacobian; not hgchan's RODAS4
kernel), swept upward in Q with continuation (each run starts from the last oscillating
end state, as :func:`hgchan.analysis.oscillators.locking_analysis` does), and the death of
the oscillation bisected to 2e-4. Measured when this test was written (bisected to 1e-4):
Q_d in [0.11230, 0.11240] with LSODA and the same bracket with scipy's Radau (100 s, not
run here); 6000 tau per run instead of 3000 (~25 locked periods of ~120 tau) gives
[0.11230, 0.11250] at 2e-4.
Beyond Q_d the trajectory rests on the *asymmetric* fixed point (X1 ~ 10.8, Y2 ~ 100),
checked here to be a stable fixed point of the same written-out equations.
"""

import math

import numpy as np
import pytest

A, B, K = 1.0, 50.0, 10.0
CLAIM_Q = 0.12  # supplement, caption of t1_t2_plot


def _rhs(t, y, Q):
    X1, Y1, X2, Y2 = y
    return [A + X1 * X1 * Y1 - (1 + B) * X1 + Q * (X2 - X1),
            B * X1 - X1 * X1 * Y1 + Q * (Y2 - Y1),
            K * (A + X2 * X2 * Y2 - (1 + B) * X2) + Q * (X1 - X2),
            K * (B * X2 - X2 * X2 * Y2) + Q * (Y1 - Y2)]


def _jac(t, y, Q):
    X1, Y1, X2, Y2 = y
    return np.array([[2 * X1 * Y1 - 1 - B - Q, X1 * X1, Q, 0.0],
                     [B - 2 * X1 * Y1, -X1 * X1 - Q, 0.0, Q],
                     [Q, 0.0, K * (2 * X2 * Y2 - 1 - B) - Q, K * X2 * X2],
                     [0.0, Q, K * (B - 2 * X2 * Y2), -K * X2 * X2 - Q]])


def _run(Q, y0, duration=3000.0):
    from scipy.integrate import solve_ivp

    sol = solve_ivp(_rhs, (0.0, duration), y0, method="LSODA", jac=_jac, args=(Q,),
                    rtol=1e-8, atol=1e-10)
    assert sol.status == 0, sol.message
    late = sol.t > 2 * duration / 3
    return float(np.ptp(sol.y[1, late])), sol.y[:, -1]


#: an independent LSODA bisection of the death (the module's fixture, ~8-17 s)
pytestmark = pytest.mark.slow

@pytest.fixture(scope="module")
def death():
    """(Q_lo, Q_hi, state beyond): the oscillation alive at Q_lo, dead at Q_hi."""
    amp, state = _run(0.1, [1.0, 50.0, 1.2, 50.0])
    assert amp > 100  # relaxation swing of Y1 (~600) at Q = 0.1
    lo, hi, dead_state = 0.1, 0.15, None
    while hi - lo > 2e-4:
        mid = 0.5 * (lo + hi)
        amp, end = _run(mid, state)
        if amp > 1.0:
            lo, state = mid, end
        else:
            hi, dead_state = mid, end
    return lo, hi, dead_state


def test_the_oscillation_dies_near_the_supplements_q(death):
    lo, hi, rest = death
    # independent number: 0.1124 (bisection above); the caption's "Q ~ 0.12" is a figure
    # read off a plot: within 10 %
    assert 0.110 < lo < hi < 0.115
    assert abs(math.sqrt(lo * hi) / CLAIM_Q - 1) < 0.1
    # it rests on a fixed point of the written-out equations, stable (all eigenvalues of
    # the Jacobian in the left half-plane), and asymmetric (not (A, B/A) in both gels)
    from scipy.optimize import fsolve

    fp = fsolve(lambda y: _rhs(0.0, y, hi), rest, fprime=lambda y: _jac(0.0, y, hi),
                xtol=1e-13)
    assert np.max(np.abs(_rhs(0.0, fp, hi))) < 1e-8
    assert np.allclose(fp, rest, rtol=1e-4)
    assert np.max(np.linalg.eigvals(_jac(0.0, fp, hi)).real) < 0
    assert fp[0] > 5 * A and fp[3] > 1.5 * B / A


def test_hgchan_locking_agrees_with_the_reference_either_side(death):
    # hgchan's kernel (RODAS4) with the same continuation: alive 2 % below the reference's
    # Q_d, resting 2 % above (the reference brackets Q_d to 0.1 %)
    from hgchan.analysis.oscillators import locking_analysis

    lo, hi, _ = death
    la = locking_analysis([0.1, 0.98 * lo, 1.02 * hi], duration=3000.0)
    assert [p.oscillating for p in la.points] == [True, True, False]


def test_the_paper_runners_bracket_contains_the_reference(death):
    # the claim row of `hgchan paper --quick`: its grid bracket must contain the
    # independently located Q_d, and its verdict follows
    from hgchan.analysis.paper.claims import Settings
    from hgchan.analysis.paper.runners import t1_t2_plot

    lo, hi, _ = death
    claim = next(c for c in t1_t2_plot(Settings(quick=True)).claims
                 if c.label == "supp. fig. t1_t2_plot caption")
    assert "0.12" in claim.claim and claim.verdict == "reproduced"
    import re

    alive, dead = (float(x) for x in re.match(
        r"oscillating up to Q = (\S+), resting from Q = (\S+)", claim.measured).groups())
    # the runner bisects with continuation to 1 %: its bracket holds the reference's
    assert alive < lo and hi < dead and dead / alive - 1 < 0.011
