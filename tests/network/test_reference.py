"""The compiled N-gel kernel against an independent reference integrator.

Where the expected values come from: ``tests/helpers/_network_reference.py``, written from
the N-gel equations with numpy and scipy only (``solve_ivp`` with scipy's Radau IIA, an
analytic Jacobian and one terminal event per gel); it shares nothing with hgchan but the
compression law. Its own accuracy (module docstring there): switch times to ~2e-7 tau over
1000 tau at its default rtol 1e-7, mean periods to ~1e-8.

The cases mix what a network adds to two gels: unequal gaps (so unequal couplings), gels
with their own rate constant kappa, a held gel at a strain other than zero with a finite
stiffness (m = 3), three and four gels, an explicit edge list with a cycle, and a pool that
stores species. Each compares every gel's switching times; a wrong coupling, width,
kappa or pool term shifts them by far more than the tolerance (measured while writing the
test: a 1 % change of one gel's kappa in the reference moves a switch by 1.2 tau, a 1 %
change of the pool's volume by 1.6 tau; the tolerance is 1e-4 tau).
"""

from __future__ import annotations

import numpy as np
import pytest

from hgchan.channel import channel_for
from hgchan.network import network_from_dict
from hgchan.transmitter import transmit
from _network_reference import simulate

PHYS = {"A": 1.0, "B": 15.0, "Y_star": 5.0, "Phi_inf": 1.5, "ell": 25.0, "m": 3.0}
STRAIN = 0.2
T_END = 400.0


def _hgchan_switches(net, y0, sender):
    levels = [0.0, STRAIN]
    schedule = transmit([1] * 4, levels, T_END / 4)
    ch = channel_for(net, rtol=1e-9, atol=1e-12, initial_state=y0)
    trace = ch.transmit({sender: schedule})
    return trace, [trace.events.select("deswell", i) for i in range(net.n)]


def _matrix(n, pairs):
    Qm = np.zeros((n, n))
    for i, j, q in pairs:
        Qm[i, j] = Qm[j, i] = q
    return Qm


def _compare(ours, ref, t_end):
    for i, (a, b) in enumerate(zip(ours, ref)):
        b = np.asarray(b)
        b = b[b < t_end - 1.0]
        a = a[a < t_end - 1.0]
        assert a.size == b.size >= 5, (i, a.size, b.size)
        # switch times agree to 1e-4 tau: both integrators are good to ~1e-6 here, so this
        # leaves room for round-off growth over a few dozen cycles and nothing more
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-4, err_msg=f"gel {i}")


def test_three_gels_in_a_row_with_unequal_gaps_and_rates():
    gels = [{"name": "tx", "role": "sender", "position": 0.0},
            {"name": "mid", "role": "passive", "position": 20.0, "kappa": 1.15},
            {"name": "rx", "role": "receiver", "position": 48.0, "kappa": 0.9}]
    net = network_from_dict({**PHYS, "Q": 2.0, "topology": "row", "gels": gels})
    assert net.physics.coupling == 2.0
    # Q_ij = Q ell / gap with the gap between the gels' faces (centres less one width a0):
    # 19 and 27 here
    Qm = _matrix(3, [(0, 1, 2.0 * 25 / 19), (1, 2, 2.0 * 25 / 27)])
    np.testing.assert_allclose(net.coupling_matrix(), Qm, rtol=1e-15)
    y0 = np.array([1.0, 2.0, 3.0, 6.0, 0.5, 4.0])
    trace, ours = _hgchan_switches(net, y0, sender=0)
    ref = simulate(3, Qm, A=1.0, B=15.0, Y_star=5.0, Phi_inf=1.5, m=3.0,
                   kappa=[1.0, 1.15, 0.9], strain=[STRAIN, None, None], y0=y0,
                   t_end=T_END, rtol=1e-9, atol=1e-11)
    _compare(ours, ref["deswell_times"], T_END)


def test_four_gels_on_an_edge_list_with_a_cycle():
    gels = [{"name": "tx", "role": "sender"},
            {"name": "a", "role": "receiver", "kappa": 1.1},
            {"name": "b", "role": "passive", "kappa": 0.95},
            {"name": "c", "role": "receiver"}]
    edges = [{"a": "tx", "b": "a", "Q": 0.8}, {"a": "a", "b": "b", "gap": 50.0},
             {"a": "b", "b": "c", "Q": 3.0}, {"a": "c", "b": "tx", "gap": 12.5}]
    net = network_from_dict({**PHYS, "Q": 1.0, "topology": "edges", "gels": gels,
                             "edges": edges})
    # a gap becomes a coupling Q ell / gap (ell = 25): 0.5 and 2.0, written out here
    Qm = _matrix(4, [(0, 1, 0.8), (1, 2, 0.5), (2, 3, 3.0), (3, 0, 2.0)])
    np.testing.assert_allclose(net.coupling_matrix(), Qm, rtol=1e-15)
    y0 = np.array([0.0, 0.0, 2.0, 5.5, 1.0, 1.0, 3.0, 7.0])
    trace, ours = _hgchan_switches(net, y0, sender=0)
    ref = simulate(4, Qm, A=1.0, B=15.0, Y_star=5.0, Phi_inf=1.5, m=3.0,
                   kappa=[1.0, 1.1, 0.95, 1.0], strain=[STRAIN, None, None, None], y0=y0,
                   t_end=T_END, rtol=1e-9, atol=1e-11)
    _compare(ours, ref["deswell_times"], T_END)


@pytest.mark.slow  # ~6 s; the row and the edge list run by default
def test_three_gels_sharing_a_pool_that_stores_species():
    gels = [{"name": "tx", "role": "sender", "G": 5.0},
            {"name": "a", "role": "receiver", "G": 2.0, "kappa": 1.2},
            {"name": "b", "role": "receiver", "G": 8.0}]
    net = network_from_dict({**PHYS, "Q": 1.0, "topology": "pool", "gels": gels,
                             "pool": {"G": 1.0, "volume": 2.0}})
    y0 = np.array([0.5, 1.0, 2.0, 6.0, 1.0, 3.0, 0.0, 0.0])  # last pair: the pool
    trace, ours = _hgchan_switches(net, y0, sender=0)
    ref = simulate(3, np.zeros((3, 3)), A=1.0, B=15.0, Y_star=5.0, Phi_inf=1.5, m=3.0,
                   kappa=[1.0, 1.2, 1.0], strain=[STRAIN, None, None], y0=y0[:6],
                   pool_G=[5.0, 2.0, 8.0], pool_volume=2.0, pool0=(0.0, 0.0),
                   t_end=T_END, rtol=1e-9, atol=1e-11)
    _compare(ours, ref["deswell_times"], T_END)
