"""hgchan.physics.compression: the interface polymer fraction of the compressed gel, the
root of (Phi - Phi0)/Phi0 = m (1 + E - Phi^(1/3)), against the law itself, its limits
(m -> 0 free gel, m -> inf stiff (1+E)^3), an independent cubic solve, and bad input."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from hgchan.errors import InputError
from hgchan.physics.compression import compressed_polymer_fraction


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


@pytest.mark.parametrize("E,Phi0,m,field", [
    (1.0, 1.0, 10.0, "E"), (-0.1, 1.0, 10.0, "E"), (0.2, 0.0, 1.0, "Phi0"),
    (0.2, 1.0, -1.0, "m"), (0.2, 1.0, math.nan, "m")])
def test_compression_rejects_bad_arguments(E, Phi0, m, field):
    with pytest.raises(InputError) as info:
        compressed_polymer_fraction(E, Phi0, m)
    assert info.value.field == field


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


@pytest.mark.parametrize("Phi0,expected", [(1.0, 3.227), (2.0, 3.330)])
def test_paper_vary_q_compression_values(Phi0, expected):
    # paper-vary-q (E = 0.5, m = 100): the law in s = Phi^(1/3) is the cubic
    # s^3 + m Phi0 s - Phi0 (1 + m (1 + E)) = 0, solved here by numpy's companion matrix
    E, m = 0.5, 100.0
    roots = np.roots([1.0, 0.0, m * Phi0, -Phi0 * (1 + m * (1 + E))])
    s = max(r.real for r in roots if abs(r.imag) < 1e-9)
    assert compressed_polymer_fraction(E, Phi0, m) == pytest.approx(s ** 3, rel=1e-12)
    assert s ** 3 == pytest.approx(expected, abs=5e-4)  # the numbers in the scene's comment


@settings(max_examples=60, deadline=None)
@given(E1=st.floats(0.0, 0.95), E2=st.floats(0.0, 0.95), Phi0=st.floats(0.5, 4.0),
       m=st.floats(0.01, 1e4))
def test_a_harder_squeeze_gives_a_denser_interface(E1, E2, Phi0, m):
    """In (Phi - Phi0)/Phi0 = m (1 + E - Phi^(1/3)) the left side rises with Phi and the
    right side falls with Phi and rises with E, so the root rises with E (m > 0)."""
    lo, hi = sorted((E1, E2))
    assert (compressed_polymer_fraction(lo, Phi0, m)
            <= compressed_polymer_fraction(hi, Phi0, m) * (1 + 1e-12))
