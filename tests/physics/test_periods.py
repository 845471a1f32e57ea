"""The period formulas (hgchan.physics.periods): the paper's closed form, the limits, the
inversion T -> E; and the strong-coupling period with unequal rate constants and A != 1,
against values worked out by hand from the formula written out here.

With kappa1 = kappa2 = 1 and A = 1 (every built-in scene) a formula that drops kappa2 or
confuses A with A^2 gives the same numbers; here they differ.

Slow-branch argument (supplement; hgchan.physics.periods' docstring): under strong
coupling Y rises at r A from ~0 to Y_max = (1+B)^2/(4A), at the rate r- below Y* and r+
above it, so

    T = Y_max / (A r+) + (Y*/A) (1/r- - 1/r+).

Stiff sender (m = inf) at E = 0.2: Phi2+- = 1.2^3 = 1.728; gel 1: Phi = 1 or Phi_inf = 1.5.
A = 2, B = 15, Y* = 5: Y_max = 256/8 = 32.
"""

import math

import pytest

from hgchan.errors import InputError
from hgchan.physics.periods import (
    invert_period,
    single_oscillator_period,
    strong_coupling_period,
    strong_coupling_rates,
)

KW = dict(A=2.0, B=15.0, Y_star=5.0, Phi_inf=1.5, m=math.inf, kappa1=1.0, kappa2=3.0)


def by_formula(r_minus, r_plus, A=2.0, B=15.0, Y_star=5.0):
    y_max = (1 + B) ** 2 / (4 * A)
    return y_max / (A * r_plus) + (Y_star / A) * (1 / r_minus - 1 / r_plus)


def test_paper_weighting_is_the_plain_mean_of_kappa_times_phi():
    # the paper's r = (kappa1 Phi1 + kappa2 Phi2)/2 (linear rate law):
    # r- = (1 + 3 * 1.728)/2 = 3.092, r+ = (1.5 + 3 * 1.728)/2 = 3.342;
    # T = 32/6.684 + 2.5 (1/3.092 - 1/3.342) = 4.787552 + 0.060483 = 4.848035
    rates = strong_coupling_rates(0.2, Phi_inf=1.5, m=math.inf, weighting="paper",
                                  kappa1=1.0, kappa2=3.0)
    assert rates == pytest.approx((3.092, 3.342), rel=1e-12)
    T = strong_coupling_period(0.2, weighting="paper", **KW)
    assert T == pytest.approx(by_formula(3.092, 3.342), rel=1e-12)
    assert T == pytest.approx(4.848035, rel=1e-6)


def test_volume_weighting_weights_kappa_by_polymer_content():
    # r = (a1 kappa1 Phi1 + a2 kappa2 Phi2)/(a1 + a2), a1 Phi1 = 1, a2 Phi2 = 1/(1-E):
    # numerator 1 + 3/0.8 = 4.75 in both states; a2 = 1/(0.8 * 1.728) = 0.7233796;
    # r- = 4.75/1.7233796 = 2.756212, r+ = 4.75/(1/1.5 + 0.7233796) = 3.417152
    a2 = 1 / (0.8 * 1.728)
    r_minus, r_plus = 4.75 / (1 + a2), 4.75 / (1 / 1.5 + a2)
    assert (r_minus, r_plus) == pytest.approx((2.756212, 3.417152), rel=1e-6)
    rates = strong_coupling_rates(0.2, Phi_inf=1.5, m=math.inf, weighting="volume",
                                  kappa1=1.0, kappa2=3.0)
    assert rates == pytest.approx((r_minus, r_plus), rel=1e-12)
    T = strong_coupling_period(0.2, weighting="volume", **KW)
    assert T == pytest.approx(by_formula(r_minus, r_plus), rel=1e-12)
    assert T == pytest.approx(4.857700, rel=1e-6)


def test_constant_rate_law_is_the_mean_rate_constant_without_a_threshold_term():
    # rho = 1: r- = r+ = (1 + 3)/2 = 2, so T = Y_max/(A r) = 32/4 = 8 whatever Y*, E
    for E in (0.0, 0.2, 0.5):
        T = strong_coupling_period(E, weighting="paper", rate_law="constant", **KW)
        assert T == pytest.approx(8.0, rel=1e-12)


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
