"""Hard cases of the N-gel kernel: stiff couplings, no coupling, gels that switch together,
the largest networks, a nearly empty pool, a stiff Brusselator, a nearly crushed sender.

Each must stay finite and non-negative (the kernel checks both at every step and raises
NumericalError otherwise), switch each gel at most once per crossing (no chattering: no two
switches of one gel closer than ``MIN_INTERVAL``), take a bounded number of steps, and give
what is known without hgchan:

- uncoupled gels oscillate at the single Brusselator relaxation cycle's period
  ``T0 / kappa``: T0 = 45.8242150177 tau for A = 1, B = 15, Y* = 5, Phi_inf = 1.5 (the
  unswitched cycle with the arc above Y* time-rescaled by 1/Phi_inf, integrated at rtol 1e-12
  in tests/helpers/_network_reference.py's docstring);
- identical free gels started alike stay alike (exchanging them is a symmetry), so they
  switch at the same instants;
- the stiff cases against the independent scipy Radau integration of
  tests/helpers/_network_reference.py (same equations, nothing shared with hgchan but the
  compression law; the coupling matrices are written out here), every switch time within
  1e-3 tau.
"""

from __future__ import annotations

import numpy as np
import pytest

from _network_reference import simulate
from hgchan.channel import channel_for
from hgchan.network import network_from_dict
from hgchan.transmitter import transmit

PHYS = {"A": 1.0, "B": 15.0, "Y_star": 5.0, "Phi_inf": 1.5, "ell": 25.0}
T0 = 45.8242150177
# tau: chattering repeats a switch within a few steps (1e-6..1e-3 tau). Physical double
# crossings are longer: the shortest seen here are 0.038 tau (a gel of a row of 64 started
# near Y*, pulled across and back by its neighbours) and 0.31 tau (an arbitrary start at
# Q = 1e3); the deswollen phase of a strongly coupled cycle lasts ~2.5 tau
MIN_INTERVAL = 0.01


def _row(n, Q, **extra):
    roles = ["sender"] + ["passive"] * (n - 2) + ["receiver"]
    gels = [{"name": f"g{i}", "role": r, "position": 26.0 * i} for i, r in enumerate(roles)]
    return network_from_dict({**PHYS, "Q": Q, "topology": "row", "gels": gels, **extra})


def _run(net, t_end, levels=(0.0, 0.2), symbols=(1, 0, 1, 0), max_steps=None, **options):
    sched = transmit(list(symbols), list(levels), t_end / len(symbols))
    ch = channel_for(net, kernel="network", **options)
    trace = ch.transmit({net.senders[0]: sched})
    _check_sane(trace, net, t_end, max_steps)
    return trace


def _row_matrix(n, Q):
    """The row's couplings written out: neighbours 26 a0 apart, gap 25 = the reference gap
    ell, so Q_ij = Q ell / gap = Q between neighbours and 0 otherwise."""
    Qm = np.zeros((n, n))
    for i in range(n - 1):
        Qm[i, i + 1] = Qm[i + 1, i] = Q
    return Qm


def _check_sane(trace, net, t_end, max_steps=None):
    assert np.all(np.isfinite(trace.X)) and np.all(np.isfinite(trace.Y))
    assert trace.X.min() >= 0.0 and trace.Y.min() >= 0.0
    for g in range(net.n):
        t = np.sort(trace.events.t[(trace.events.gel == g)
                                   & np.isin(trace.events.kind, ("deswell", "reswell"))])
        if t.size > 1:
            assert np.min(np.diff(t)) > MIN_INTERVAL, (net.names[g], np.min(np.diff(t)))
    # bounded: a few hundred steps per tau at most, and where the count was measured
    # (deterministic, the same on every machine) within 3x of it
    assert trace.stats["steps"] < (2000 * t_end if max_steps is None else max_steps)


def _reference_switches(n, Qm, y0, t_end, strain, B=15.0, Y_star=5.0, m=float("inf"),
                        **pool):
    """The reference's deswelling times (the sender is gel 0, held at ``strain``; unit
    kappas; a pool's conductances are passed as such)."""
    ref = simulate(n, Qm, A=1.0, B=B, Y_star=Y_star, Phi_inf=1.5, m=m,
                   strain=[strain] + [None] * (n - 1), y0=y0, t_end=t_end, rtol=1e-9,
                   atol=1e-11, **pool)
    return ref["deswell_times"]


def _agree(trace, ref, t_end, atol=1e-3, min_switches=3):
    for g, b in enumerate(ref):
        a = trace.events.select("deswell", g)
        a, b = a[a < t_end - 1.0], np.asarray(b)[np.asarray(b) < t_end - 1.0]
        assert a.size == b.size >= min_switches, (g, a.size, b.size)
        np.testing.assert_allclose(a, b, rtol=0, atol=atol, err_msg=f"gel {g}")


def test_uncoupled_gels_keep_their_own_periods():
    # Q = 1e-9: the gels do not feel each other within the run; each free gel oscillates
    # at T0/kappa (the held sender, whose polymer fraction does not switch at m = inf, has
    # a cycle of its own)
    gels = [{"name": "tx", "role": "sender", "position": 0.0},
            {"name": "a", "role": "passive", "position": 26.0, "kappa": 2.0},
            {"name": "rx", "role": "receiver", "position": 52.0, "kappa": 0.5}]
    net = network_from_dict({**PHYS, "Q": 1e-9, "topology": "row", "gels": gels})
    trace = _run(net, 600.0, levels=(0.0, 0.0), rtol=1e-9, atol=1e-12)
    for g, kappa in ((1, 2.0), (2, 0.5)):
        periods = np.diff(trace.events.select("deswell", g))[1:]
        assert periods.size >= 3
        np.testing.assert_allclose(periods, T0 / kappa, rtol=2e-6)


def test_identical_gels_started_alike_switch_together():
    # 7 identical free gels around a quasi-static pool with one sender (a complete graph:
    # the dense stage matrix): exchanging the free gels is a symmetry, so from one state
    # they switch at the same instants, each switch a merged one, and nothing chatters
    gels = [{"name": "tx", "role": "sender"}] + [
        {"name": f"r{i}", "role": "receiver"} for i in range(7)]
    net = network_from_dict({**PHYS, "Q": 1.0, "topology": "pool", "gels": gels,
                             "pool": {"G": 3.0, "volume": 0.0}})
    y0 = np.concatenate([[0.5, 6.0], np.tile([1.0, 2.0], 7)])
    trace = _run(net, 300.0, initial_state=y0, rtol=1e-8, atol=1e-11)
    first = trace.events.select("deswell", 1)
    assert first.size >= 4
    for g in range(2, 8):
        np.testing.assert_allclose(trace.events.select("deswell", g), first, rtol=0,
                                   atol=1e-9)
    assert trace.events.merged.sum() >= 6 * first.size  # the other six join each switch


# the reference's Radau costs ~4 s a case on a quiet machine: 1e3 by default, 1e5 slow
@pytest.mark.parametrize("Q", [1e3, pytest.param(1e5, marks=pytest.mark.slow)])
def test_very_strong_coupling_against_the_reference(Q):
    # the exchange is 1e3-1e5 times faster than the reaction: a stiff system whose gels
    # move as one; the kernel must not chatter or crawl, and matches Radau
    net = _row(4, Q)
    y0 = np.array([1.0, 2.0, 3.0, 6.0, 0.5, 4.0, 2.0, 1.0])
    trace = _run(net, 200.0, levels=(0.2, 0.2), initial_state=y0, rtol=1e-9, atol=1e-12,
                 max_steps=65_000)  # measured 21 701 and 21 230 steps
    ref = _reference_switches(4, _row_matrix(4, Q), y0, 200.0, 0.2)  # one strain held
    _agree(trace, ref, 200.0)


@pytest.mark.slow  # ~5 s, the reference's
def test_a_nearly_empty_pool_against_the_reference():
    # a storing pool of volume 1e-4: its concentration relaxes 1e4 times faster than the
    # gels react (stiff), towards the quasi-static pool's G-weighted mean
    gels = [{"name": "tx", "role": "sender", "G": 5.0},
            {"name": "a", "role": "receiver", "G": 2.0},
            {"name": "b", "role": "receiver", "G": 8.0}]
    net = network_from_dict({**PHYS, "Q": 1.0, "topology": "pool", "gels": gels,
                             "pool": {"G": 1.0, "volume": 1e-4}})
    y0 = np.array([0.5, 1.0, 2.0, 6.0, 1.0, 3.0, 1.0, 3.0])
    trace = _run(net, 200.0, levels=(0.2, 0.2), initial_state=y0, rtol=1e-9, atol=1e-12)
    ref = _reference_switches(3, np.zeros((3, 3)), y0[:6], 200.0, 0.2,
                              pool_G=[5.0, 2.0, 8.0], pool_volume=1e-4, pool0=(1.0, 3.0))
    _agree(trace, ref, 200.0)


@pytest.mark.slow  # ~8 s: the reference crawls through the spikes
def test_a_stiff_brusselator_and_a_nearly_crushed_sender_against_the_reference():
    # B = 30 (X spikes to ~900 within ~1e-3 tau, a period of ~200 tau) with the sender
    # held at E = 0.8, m = 3
    net = _row(3, 5.0, B=30.0, Y_star=10.0, m=3.0)
    y0 = np.array([1.0, 12.0, 2.0, 25.0, 0.5, 5.0])  # no gel starts on Y* (ambiguous)
    trace = _run(net, 700.0, levels=(0.8, 0.8), initial_state=y0, rtol=1e-9, atol=1e-12)
    ref = _reference_switches(3, _row_matrix(3, 5.0), y0, 700.0, 0.8, B=30.0, Y_star=10.0,
                              m=3.0)
    _agree(trace, ref, 700.0, min_switches=2)


@pytest.mark.slow  # ~10 s: 64 gels
@pytest.mark.parametrize("topology", ["row", "pool"])
def test_the_largest_networks_stay_sane(topology):
    # the largest network a scene may hold (MAX_GELS = 64): a row (banded, half-bandwidth 2)
    # and a quasi-static pool (a complete graph: the dense 128 x 128 stage matrix)
    from hgchan.network.scene import MAX_GELS

    roles = ["sender"] + ["passive"] * (MAX_GELS - 2) + ["receiver"]
    if topology == "row":
        gels = [{"name": f"g{i}", "role": r, "position": 26.0 * i}
                for i, r in enumerate(roles)]
        net = network_from_dict({**PHYS, "Q": 40.0, "topology": "row", "gels": gels})
    else:
        gels = [{"name": f"g{i}", "role": r} for i, r in enumerate(roles)]
        net = network_from_dict({**PHYS, "Q": 1.0, "topology": "pool", "gels": gels,
                                 "pool": {"G": 2.0, "volume": 0.0}})
    rng = np.random.default_rng(1)
    y0 = np.column_stack([rng.uniform(0.5, 2.0, MAX_GELS),
                          rng.uniform(1.0, 8.0, MAX_GELS)]).ravel()
    trace = _run(net, 150.0, initial_state=y0, rtol=1e-6, atol=1e-9,
                 max_steps=21_000 if topology == "row" else 6_100)  # measured 6 867, 2 021
    assert all(trace.events.select("deswell", g).size >= 1 for g in range(MAX_GELS))


BURSTS = """
import dataclasses, numpy as np
import hgchan.channel.integrator as integ

@dataclasses.dataclass
class Small(integ.ChunkedRun):  # the smallest buffers ChunkedRun allows
    rec_cap: int = 1
    ev_cap: int = 1

integ.ChunkedRun = Small  # the network channel imports it from there at each run
from hgchan.channel import channel_for
from hgchan.network import network_from_dict
from hgchan.transmitter import transmit
PHYS = {"A": 1.0, "B": 15.0, "Y_star": 5.0, "Phi_inf": 1.5, "ell": 25.0}


def burst(net, sigma, t_end):
    net = net.replace(chemical_noise=sigma, seed=1)
    tr = channel_for(net, kernel="network", initial_state=np.tile([1.0, 2.0], net.n),
                     rtol=1e-5, atol=1e-8).transmit({0: transmit([0, 0], [0.0, 0.2],
                                                                  t_end / 2)})
    t = tr.events.t[np.isin(tr.events.kind, ("deswell", "reswell"))]
    return int(np.unique(t, return_counts=True)[1].max())


row = network_from_dict({**PHYS, "Q": 1000.0, "topology": "row", "gels": [
    {"name": f"g{i}", "role": "sender" if i == 0 else "receiver" if i == 63 else "passive",
     "position": 26.0 * i} for i in range(64)]})
pool = network_from_dict({**PHYS, "Q": 1.0, "topology": "pool", "pool": {"G": 3.0},
                          "gels": [{"name": f"g{i}", "role": "sender" if i == 0 else
                                    "receiver"} for i in range(24)]})
print(burst(row, 0.1, 60.0), burst(pool, 0.0, 100.0))
"""


@pytest.mark.slow  # compiles the network kernel with bounds checks (~1-2 min)
def test_bursts_of_switches_fit_the_smallest_buffers(tmp_path):
    """One step can add more events and rows than the core's fixed margin of 8: a kick can
    cross many gels' thresholds at once (64 gels at Q = 1e3 with chemical noise: 10 in one
    step, found by review, where the kick's switches had no room reserved), and a located
    switch merges every gel on its threshold (24 gels started alike around a pool). With the
    smallest buffers ChunkedRun allows and numba's bounds checks on, neither run may write
    past them."""
    import os
    import subprocess
    import sys

    env = dict(os.environ, NUMBA_BOUNDSCHECK="1", NUMBA_CACHE_DIR=str(tmp_path),
               HGCHAN_COMPILE_AHEAD="0")
    out = subprocess.run([sys.executable, "-c", BURSTS], capture_output=True, text=True,
                         env=env, timeout=900)
    assert out.returncode == 0, out.stderr[-2000:]
    kicked, merged = (int(v) for v in out.stdout.split()[-2:])
    # bursts larger than the fixed margin happened (measured 10 and 24: the held sender,
    # started alike, crosses with the free gels the first time)
    assert kicked > 8 and merged > 8
