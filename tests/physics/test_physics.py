"""Physics library against closed forms: kinetics, compression law, period formulas."""

import math

import numpy as np
import pytest

from hgchan.errors import InputError
from hgchan.physics import (
    brusselator_jacobian,
    brusselator_rates,
    compressed_polymer_fraction,
    fixed_point,
    invert_period,
    single_oscillator_period,
    strong_coupling_period,
    strong_coupling_rates,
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


@pytest.mark.parametrize("E", [0.0, 0.1, 0.4, 0.9])
@pytest.mark.parametrize("Phi0", [1.0, 1.5, 3.0])
@pytest.mark.parametrize("m", [1.0, 100.0, 1e4])
def test_compression_root_solves_the_law(E, Phi0, m):
    phi = compressed_polymer_fraction(E, Phi0, m)
    assert phi > 0
    assert math.isclose((phi - Phi0) / Phi0, m * (1 + E - phi ** (1 / 3)), rel_tol=1e-10,
                        abs_tol=1e-10)


@pytest.mark.parametrize("E", [0.0, 0.2, 0.6])
@pytest.mark.parametrize("Phi0", [1.0, 2.0])
def test_compression_root_tends_to_stiff_limit(E, Phi0):
    stiff = compressed_polymer_fraction(E, Phi0, math.inf)
    assert stiff == pytest.approx((1 + E) ** 3)
    errors = [abs(compressed_polymer_fraction(E, Phi0, m) - stiff) for m in (1e2, 1e4, 1e6)]
    # |Phi - (1+E)^3| ~ 1/m: each factor 100 in m cuts the error by ~100
    if Phi0 != (1 + E) ** 3:
        assert errors[0] > 50 * errors[1] > 2500 * errors[2]
        assert errors[2] < 1e-4


@pytest.mark.parametrize("E,Phi0,m", [(1.0, 1.0, 10.0), (-0.1, 1.0, 10.0), (0.2, 0.0, 1.0),
                                      (0.2, 1.0, -1.0), (0.2, 1.0, math.nan)])
def test_compression_rejects_bad_arguments(E, Phi0, m):
    with pytest.raises(InputError):
        compressed_polymer_fraction(E, Phi0, m)


@pytest.mark.parametrize("E", [0.0, 0.3, 0.9])
@pytest.mark.parametrize("Phi0", [1.0, 2.0, 3.0])
def test_free_gel_is_the_small_m_limit(E, Phi0):
    # m = 0: no constraint, the interface sits at Phi0 exactly (the paper's free gel 1)
    assert compressed_polymer_fraction(E, Phi0, 0.0) == Phi0
    # first order in m, derived by hand from (Phi - Phi0)/Phi0 = m (1 + E - Phi^(1/3)):
    # Phi = Phi0 [1 + m (1 + E - Phi0^(1/3))] + O(m^2)
    slope = Phi0 * (1 + E - Phi0 ** (1 / 3))
    for m in (1e-3, 1e-5, 1e-7):
        phi = compressed_polymer_fraction(E, Phi0, m)
        assert abs(phi - (Phi0 + m * slope)) < 10 * m * m * max(1.0, abs(slope)) ** 2


def test_paper_formula_written_out():
    # the paper's closed form (docs/design.md §4) against the general r-/r+ form
    A, B, Ys, Pinf, E = 1.0, 15.0, 5.0, 1.5, 0.2
    p2 = (1 + E) ** 3
    paper = (1 + B) ** 2 / (2 * A * A * (Pinf + p2)) + (2 * Ys / A) * (
        (Pinf - 1) + 0.0) / ((1 + p2) * (Pinf + p2))
    got = strong_coupling_period(E, A=A, B=B, Y_star=Ys, Phi_inf=Pinf, m=math.inf)
    assert got == pytest.approx(paper, rel=1e-12)


def test_formulas_reduce_to_single_oscillator_without_response():
    # Phi_inf = 1 and E = 0: both gels at rate 1, both weightings give (1+B)^2/(4A^2)
    for w in ("paper", "volume"):
        T = strong_coupling_period(0.0, A=2.0, B=30.0, Y_star=5.0, Phi_inf=1.0, m=math.inf,
                                   weighting=w)
        assert T == pytest.approx(single_oscillator_period(2.0, 30.0))


def test_volume_weighting_is_the_mean_rate_per_volume():
    E, Pinf = 0.5, 1.5
    r_minus, r_plus = strong_coupling_rates(E, Phi_inf=Pinf, m=math.inf, weighting="volume")
    p2 = (1 + E) ** 3
    a1, a2 = 1.0, 1 / ((1 - E) * p2)
    assert r_minus == pytest.approx((a1 * 1 + a2 * p2) / (a1 + a2))
    a1 = 1 / Pinf
    assert r_plus == pytest.approx((a1 * Pinf + a2 * p2) / (a1 + a2))


def test_formula_validity_is_checked():
    with pytest.raises(InputError, match="Y_star"):
        strong_coupling_period(0.0, A=1.0, B=3.0, Y_star=5.0, Phi_inf=1.5, m=math.inf)


@pytest.mark.parametrize("weighting", ["paper", "volume"])
def test_invert_period_round_trips(weighting):
    def T(e):
        return strong_coupling_period(e, A=1.0, B=15.0, Y_star=5.0, Phi_inf=1.5, m=math.inf,
                                      weighting=weighting)

    for E in (0.0, 0.13, 0.42, 0.8):
        assert invert_period(T(E), T) == pytest.approx(E, abs=1e-9)
    assert invert_period(T(0.0) * 1.2, T) == 0.0  # longer than any: clipped to E = 0
    assert math.isnan(invert_period(math.nan, T))


@pytest.mark.parametrize("Phi0,expected", [(1.0, 3.227), (2.0, 3.330)])
def test_paper_vary_q_compression_values(Phi0, expected):
    # paper-vary-q (E = 0.5, m = 100): the law in s = Phi^(1/3) is the cubic
    # s^3 + m Phi0 s - Phi0 (1 + m (1 + E)) = 0, solved here by numpy's companion matrix
    E, m = 0.5, 100.0
    roots = np.roots([1.0, 0.0, m * Phi0, -Phi0 * (1 + m * (1 + E))])
    s = max(r.real for r in roots if abs(r.imag) < 1e-9)
    assert compressed_polymer_fraction(E, Phi0, m) == pytest.approx(s ** 3, rel=1e-12)
    assert s ** 3 == pytest.approx(expected, abs=5e-4)  # the numbers in the scene's comment
