"""The strong-coupling period of N gels (hgchan.network.formula), against the volume-
weighted rates worked out by hand:

    r = sum_i a_i kappa_i rho(Phi_i) / (sum_i a_i + V_w),   a_i = 1 / ((1 - E_i) Phi_i),
    T = Y_max / (A r+) + (Y*/A) (1/r- - 1/r+),              Y_max = (1 + B)^2 / (4 A).

Three gels, two free (Phi = 1 swollen, Phi_inf = 1.5 deswollen) and one stiff sender at
E = 0.2 (Phi = 1.2^3 = 1.728 both ways): a free gel gives a rho = 1 to the numerator and
a = 1 or 1/1.5 to the denominator; the sender a rho = 1/(1 - E) = 1.25 and a = 1/(0.8 *
1.728) = 0.72338. So r- = 3.25/2.72338 = 1.19337, r+ = 3.25/2.05671 = 1.58020, and with
A = 1, B = 15, Y* = 5 (Y_max = 64): T = 40.501 + 5 (0.83797 - 0.63283) = 41.527.
"""

import math

import pytest

from hgchan.errors import InputError
from hgchan.network.formula import network_period, network_rates
from hgchan.network.scene import network_from_dict

PHYSICS = {"A": 1.0, "B": 15.0, "Y_star": 5.0, "Phi_inf": 1.5, "m": math.inf, "Q": 1e4}


def three(order=(0, 1, 2), **extra):
    gels = [{"name": "rx", "role": "receiver"}, {"name": "mid", "role": "passive"},
            {"name": "tx", "role": "sender"}]
    gels = [gels[k] for k in order]
    for k, g in enumerate(gels):
        g["position"] = 26.0 * k
    return network_from_dict({**PHYSICS, "gels": gels, **extra})


def test_rates_and_period_by_hand():
    net = three()
    E, p = 0.2, 1.2 ** 3
    a_tx = 1 / ((1 - E) * p)
    r_minus = (1 + 1 + a_tx * p) / (1 + 1 + a_tx)
    r_plus = (1 + 1 + a_tx * p) / (2 / 1.5 + a_tx)
    assert network_rates(net, {2: E}) == pytest.approx((r_minus, r_plus), rel=1e-12)
    assert (r_minus, r_plus) == pytest.approx((1.19337, 1.58020), abs=1e-5)
    T = 64 / r_plus + 5 * (1 / r_minus - 1 / r_plus)
    assert network_period(net, {2: E}) == pytest.approx(T, rel=1e-12)
    assert T == pytest.approx(41.527, abs=1e-3)


def test_the_gels_order_does_not_matter():
    """The sums run over the gels: any listing gives the same rates (the sender's index
    moves with it)."""
    base = network_rates(three(), {2: 0.3})
    for order in ((2, 0, 1), (1, 2, 0)):
        net = three(order)
        assert network_rates(net, {net.index("tx"): 0.3}) == pytest.approx(base, rel=1e-12)


def test_a_held_gel_left_out_of_the_strains_is_at_rest():
    """E = 0 and m = inf: the sender is at Phi = 1 both ways, like a free gel swollen; and
    a strain given for a free gel is ignored."""
    net = three()
    assert network_rates(net, {}) == pytest.approx(network_rates(net, {2: 0.0}))
    assert network_rates(net, {0: 0.5, 2: 0.2}) == pytest.approx(network_rates(net, {2: 0.2}))
    # at rest: r- = 3/3 = 1; r+ = (1 + 1 + 1) / (2/1.5 + 1) = 9/7
    assert network_rates(net, {}) == pytest.approx((1.0, 9 / 7))


def test_a_storing_pool_adds_its_volume_to_the_denominator():
    gels = [{"name": "rx", "role": "receiver"}, {"name": "tx", "role": "sender"}]
    net = network_from_dict({**PHYSICS, "topology": "pool", "gels": gels,
                             "pool": {"G": 40.0, "volume": 2.0}})
    # at rest: r- = (1 + 1)/(1 + 1 + 2) = 0.5; r+ = (1 + 1)/(1/1.5 + 1 + 2) = 6/11
    assert network_rates(net, {}) == pytest.approx((0.5, 6 / 11))


def test_a_slower_shared_rate_is_a_longer_period():
    net = three()
    assert network_period(net, {2: 0.0}) > network_period(net, {2: 0.2}) > \
        network_period(net, {2: 0.4})


def test_the_formula_needs_y_max_above_the_threshold():
    # Y_max = (1 + 15)^2 / 4 = 64 <= Y* = 70
    with pytest.raises(InputError) as info:
        network_period(three(Y_star=70.0), {2: 0.2})
    assert info.value.field == "Y_star" and info.value.value == 70.0
