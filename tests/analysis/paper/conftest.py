"""A reference shared by the paper tests, written out here with scipy (not hgchan's code).

The synchronised pair of the reduced model (X1 = X2, Y1 = Y2): summing a_i dc_i/dtau over
the gels cancels the coupling term Q a0 (c_j - c_i), so the pair is one Brusselator at the
volume-weighted rate r = (a1 rho1 + a2 rho2)/(a1 + a2), switching between r- and r+ at
Y = Y*. A rate only rescales time along the orbit, so the cycle is the unit-rate
Brusselator's and the period is S_lo/r- + S_hi/r+, with S_lo, S_hi the unit-rate times
spent below and above Y* (scipy LSODA, rtol 1e-10).
"""

import pytest


def brusselator_pair_period(A, B, Y_star, r_lo, r_hi):
    """Period of the Brusselator (A, B) run at rate r_lo below Y* and r_hi above."""
    from scipy.integrate import solve_ivp

    def rhs(t, y):
        X, Y = y
        return [A + X * X * Y - (1 + B) * X, B * X - X * X * Y]

    def cross(t, y):
        return y[1] - Y_star
    span = 40.0 * (1 + B) ** 2 / (4 * A * A)  # ~40 unit-rate periods (docs/design.md §4.1)
    sol = solve_ivp(rhs, (0.0, span), [A, B / A + 0.1], method="LSODA", rtol=1e-10,
                    atol=1e-12, events=cross)
    te, ye = sol.t_events[0], sol.y_events[0]
    up = [t for t, y in zip(te, ye) if rhs(0.0, y)[1] > 0]
    down = [t for t, y in zip(te, ye) if rhs(0.0, y)[1] <= 0]
    t_up = up[-2]
    t_down = min(t for t in down if t > t_up)
    t_next = min(t for t in up if t > t_down)
    return (t_next - t_down) / r_lo + (t_down - t_up) / r_hi


def volume_rate(phi1, phi2, E):
    """(a1 rho1 + a2 rho2)/(a1 + a2), linear rate law, a1 = 1/Phi1, a2 = 1/((1-E) Phi2)."""
    a1, a2 = 1 / phi1, 1 / ((1 - E) * phi2)
    return (a1 * phi1 + a2 * phi2) / (a1 + a2)


@pytest.fixture
def pair_period():
    return brusselator_pair_period


@pytest.fixture
def pair_rate():
    return volume_rate
