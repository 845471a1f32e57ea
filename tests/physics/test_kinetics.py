"""hgchan.physics.kinetics against closed forms: the Brusselator's fixed point, its
Jacobian (trace, determinant, the Hopf point, finite differences), the four-reaction split
of the Langevin form, and the Langevin kick's mean and covariance."""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from hgchan.physics.kinetics import (
    STOICHIOMETRY,
    brusselator_jacobian,
    brusselator_jacobian_entries,
    brusselator_rates,
    fixed_point,
    langevin_kick,
    propensities,
)


@pytest.mark.parametrize("A,B", [(1.0, 3.0), (2.0, 5.0), (1.0, 15.0)])
def test_fixed_point_is_a_zero_of_the_rates(A, B):
    X, Y = fixed_point(A, B)
    assert np.allclose(brusselator_rates(X, Y, A, B), 0.0, atol=1e-12)


@pytest.mark.parametrize("A,B", [(1.0, 3.0), (2.0, 5.0), (1.5, 1.0 + 1.5**2)])
def test_jacobian_trace_and_determinant(A, B):
    J = brusselator_jacobian(*fixed_point(A, B), A, B)
    assert np.isclose(np.trace(J), B - 1 - A * A)
    assert np.isclose(np.linalg.det(J), A * A)


@pytest.mark.parametrize("A", [1.0, 2.0])
def test_hopf_point_has_imaginary_eigenvalues(A):
    B = 1 + A * A
    ev = np.linalg.eigvals(brusselator_jacobian(*fixed_point(A, B), A, B))
    assert np.allclose(ev.real, 0.0, atol=1e-12)
    assert np.allclose(sorted(ev.imag), [-A, A])


def test_jacobian_matches_finite_differences():
    A, B, X, Y = 1.0, 15.0, 0.7, 3.1
    J = brusselator_jacobian(X, Y, A, B)
    h = 1e-6
    fd = np.column_stack([
        (np.array(brusselator_rates(X + h, Y, A, B)) - brusselator_rates(X - h, Y, A, B)) / (2 * h),
        (np.array(brusselator_rates(X, Y + h, A, B)) - brusselator_rates(X, Y - h, A, B)) / (2 * h),
    ])
    assert np.allclose(J, fd, rtol=1e-7, atol=1e-7)



positive = st.floats(0.01, 50.0, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(X=positive, Y=positive, A=positive, B=positive)
def test_the_four_reactions_sum_to_the_rates(X, Y, A, B):
    """sum_j nu_j a_j = (R_X, R_Y): the split into reactions loses nothing."""
    a = propensities(X, Y, A, B)
    net = [sum(s[k] * r for s, r in zip(STOICHIOMETRY, a)) for k in (0, 1)]
    assert np.allclose(net, brusselator_rates(X, Y, A, B), rtol=1e-12, atol=1e-12)


def test_rates_and_jacobian_take_arrays_elementwise():
    X, Y = np.array([0.5, 1.0, 2.0]), np.array([3.0, 15.0, 0.1])
    rx, ry = brusselator_rates(X, Y, 1.0, 15.0)
    # by hand at (X, Y) = (0.5, 3): R_X = 1 + 0.75 - 16 * 0.5 = -6.25, R_Y = 7.5 - 0.75 = 6.75
    assert (rx[0], ry[0]) == pytest.approx((-6.25, 6.75))
    for k in range(3):
        assert (rx[k], ry[k]) == pytest.approx(brusselator_rates(X[k], Y[k], 1.0, 15.0))
        assert brusselator_jacobian(X[k], Y[k], 1.0, 15.0).ravel() == pytest.approx(
            [e[k] for e in brusselator_jacobian_entries(X, Y, 1.0, 15.0)])


def test_langevin_kick_uses_four_normals_in_reaction_order():
    """One kick, by hand from the docstring: xi_1..xi_4 drawn in order, X gains
    sig (s1 + s2 - s3 - s4) and Y gains sig (s3 - s2), s_j = sqrt(r a_j) xi_j."""
    X, Y, A, B, r, sig = 0.8, 2.5, 1.0, 3.0, 1.7, 0.01
    a = propensities(X, Y, A, B)
    np.random.seed(7)
    xi = np.random.normal(size=4)
    s = [np.sqrt(r * aj) * x for aj, x in zip(a, xi)]
    np.random.seed(7)
    got = langevin_kick(X, Y, *a, r, sig)
    assert got == pytest.approx((X + sig * (s[0] + s[1] - s[2] - s[3]), Y + sig * (s[2] - s[1])),
                                rel=1e-14)


def test_langevin_kick_has_the_chemical_langevin_covariance():
    """Mean zero and covariance sig^2 sum_j nu_j nu_j^T r a_j (away from the reflection
    at zero). Here a = (1, 0.64 * 2.5 = 1.6, 2.4, 0.8), r = 1: by hand
    var X = 1 + 1.6 + 2.4 + 0.8 = 5.8, var Y = 1.6 + 2.4 = 4.0,
    cov XY = (1)(-1) 1.6 + (-1)(1) 2.4 = -4.0 (times sig^2)."""
    X, Y, sig, n = 0.8, 2.5, 1e-3, 20000
    a = propensities(X, Y, 1.0, 3.0)
    np.random.seed(3)
    d = np.array([langevin_kick(X, Y, *a, 1.0, sig) for _ in range(n)]) - (X, Y)
    cov = np.cov(d.T) / sig**2
    expected = np.array([[5.8, -4.0], [-4.0, 4.0]])
    # sampling error of a covariance entry ~ sqrt(2/n) * scale ~ 0.01 * 6: 0.3 is > 4 sigma
    assert np.allclose(cov, expected, atol=0.3)
    assert np.all(np.abs(d.mean(axis=0)) / sig < 4 * np.sqrt(np.diag(expected) / n))


def test_langevin_kick_reflects_at_zero_and_is_still_with_no_noise():
    a = propensities(1e-6, 1e-6, 1.0, 3.0)
    np.random.seed(0)
    for _ in range(200):
        x, y = langevin_kick(1e-6, 1e-6, *a, 1.0, 0.5)
        assert x >= 0 and y >= 0
    assert langevin_kick(0.3, 0.4, *propensities(0.3, 0.4, 1.0, 3.0), 1.0, 0.0) == (0.3, 0.4)
