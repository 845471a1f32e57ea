"""The N-gel reduced model against the two-gel model, conservation, symmetry, limits, and
its linear algebra against LAPACK.

Where each expected value comes from:
- two gels: today's two-gel reduced kernel (an independent implementation of the same
  equations, with its own 4x4 block inverse and fast path);
- the single-oscillator period: one gel alone, from the two-gel kernel at Q = 0;
- the strong-coupling limit: the volume-weighted formula (hgchan.network.formula), whose two-
  gel case is checked against the two-gel kernel in the same test (same margin);
- the banded LU and the chain's block Thomas solve: numpy.linalg.solve (LAPACK) on the same
  matrices (for the latter, the kernel's own J on states of a run).
"""

from __future__ import annotations

import numpy as np
import pytest
from numba import njit

from hgchan.channel import _network_kernel as nk
from hgchan.channel import channel_for
from hgchan.network import network_from_dict
from hgchan.transmitter import StrainSchedule, transmit

BASE = {"A": 1.0, "B": 15.0, "Y_star": 5.0, "Phi_inf": 1.5, "ell": 25.0}


def row(n, Q=40.0, roles=None, m=float("inf"), spacing=26.0, **extra):
    roles = roles or ["sender"] + ["passive"] * (n - 2) + ["receiver"]
    gels = [{"name": f"g{i}", "role": r, "position": spacing * i} for i, r in enumerate(roles)]
    return network_from_dict({**BASE, "Q": Q, "m": m, "topology": "row", "gels": gels,
                              **extra})


def deswells(trace, gel):
    return trace.events.select("deswell", gel)


SCHEDULE = transmit([0, 2, 1, 2, 0, 1], [0.0, 0.2, 0.4], 250.0)


def test_two_gels_through_the_network_kernel_equal_the_two_gel_kernel():
    net = row(2)
    a = channel_for(net, kernel="two-gel", rtol=1e-7, atol=1e-10).transmit({0: SCHEDULE})
    b = channel_for(net, kernel="network", rtol=1e-7, atol=1e-10).transmit({0: SCHEDULE})
    assert a.stats["kernel"] == "two-gel" and b.stats["kernel"] == "network"
    for gel in (0, 1):
        ta, tb = deswells(a, gel), deswells(b, gel)
        assert ta.size == tb.size > 20
        # every period to 1e-10 relative (measured: 3.5e-13; the two kernels differ in
        # their linear algebra only, round-off)
        np.testing.assert_allclose(np.diff(tb), np.diff(ta), rtol=1e-10)
    assert a.stats["steps"] == b.stats["steps"]
    # the default route of a two-gel link is the two-gel kernel itself
    assert channel_for(net).transmit({0: SCHEDULE}).stats["kernel"] == "two-gel"


@pytest.mark.parametrize("perm", [(2, 0, 1), (1, 2, 0)])
def test_relabelling_the_gels_changes_nothing(perm):
    roles = ["sender", "passive", "receiver"]
    positions = [0.0, 26.0, 40.0]  # unequal gaps: Q 40 and 40*25/13
    gels = [{"name": f"g{i}", "role": roles[i], "position": positions[i]} for i in range(3)]
    base = network_from_dict({**BASE, "Q": 40.0, "topology": "row", "gels": gels})
    shuffled = network_from_dict({**BASE, "Q": 40.0, "topology": "row",
                                  "gels": [gels[i] for i in perm]})
    a = channel_for(base, rtol=1e-8, atol=1e-11).transmit({0: SCHEDULE})
    b = channel_for(shuffled, rtol=1e-8, atol=1e-11).transmit(
        {list(perm).index(0): SCHEDULE})
    for i in range(3):
        j = list(perm).index(i)
        np.testing.assert_allclose(deswells(b, j), deswells(a, i), rtol=1e-9)


def test_exchange_terms_conserve_the_amount_in_gels_and_pool():
    """sum_u V_u (dc_u/dt - reaction_u) = 0 on random states of a random graph with a pool
    that stores species; the reaction is computed here from the Brusselator directly."""
    from hgchan.channel import _network_kernel as k
    from hgchan.physics.kinetics import brusselator_rates

    rng = np.random.default_rng(3)
    gels = [{"name": f"g{i}", "role": r} for i, r in
            enumerate(["sender", "receiver", "passive", "relay", "passive"])]
    gels[3]["upstream"] = "g0"
    for pool_volume in (0.0, 3.0):
        net = network_from_dict({**BASE, "m": 2.0, "topology": "pool", "gels": [
            {**g, "G": float(rng.uniform(0.5, 50))} for g in gels],
            "pool": {"G": 1.0, "volume": pool_volume}})
        ch = channel_for(net)
        pos = ch.node_order()
        strain = np.array([[0.3, 0, 0, 0.15, 0]])
        tables = ch.tables(strain, pos)
        eu, ev, eq = ch.edges(pos)
        ws = k.workspace(net.n, ch.n_nodes, ch._kl(pos), (eu, ev, eq), tables)
        k.begin_segment(np.zeros(2 * ch.n_nodes), np.zeros(3), np.zeros(net.n, np.int64),
                        0.0, 0.0, 0.0, True, ws)
        for _ in range(20):
            y = rng.uniform(0, 20, 2 * ch.n_nodes)
            modes = rng.integers(0, 2, net.n).astype(np.int64)
            f = np.empty_like(y)
            k.rhs(y, np.array([1.0, 15.0, 5.0]), modes, f, ws)
            V = np.empty(ch.n_nodes)
            total = np.zeros(2)
            for u in range(ch.n_nodes):
                if u < net.n:
                    phi = tables[2][0, u, modes[u]]
                    E = tables[3][0, u]
                    V[u] = 1.0 / ((1 - E) * phi)
                    react = np.array(brusselator_rates(y[2 * u], y[2 * u + 1], 1.0, 15.0))
                    react *= tables[0][0, u, modes[u]]
                else:
                    V[u] = pool_volume
                    react = np.zeros(2)
                total += V[u] * (f[2 * u:2 * u + 2] - react)
            scale = np.sum(V) * np.max(np.abs(f))
            assert np.all(np.abs(total) <= 1e-12 * scale)


def test_identical_free_gels_lock_to_the_single_oscillator_period():
    """m = 0: a held gel at E = 0 is a free gel, so all N gels are identical; started apart,
    they lock in phase and oscillate at the period of one gel alone (the two-gel kernel at
    Q = 0 gives it)."""
    from hgchan.channel.reduced import ReducedChannel
    from hgchan.scenes import Scene

    alone = ReducedChannel(Scene(**BASE, Q=0.0), rtol=1e-9, atol=1e-12).transmit(
        StrainSchedule.constant(0.0, 1500.0))
    T1 = np.diff(deswells(alone, 0))[-5:].mean()
    net = row(5, Q=5.0, m=0.0)
    y0 = np.array([[0.5 * i, 2.0 * i] for i in range(5)]).ravel()
    tr = channel_for(net, rtol=1e-9, atol=1e-12, initial_state=y0).transmit(
        {0: StrainSchedule.constant(0.0, 1500.0)})
    for gel in range(5):
        d = deswells(tr, gel)
        np.testing.assert_allclose(np.diff(d)[-5:], T1, rtol=1e-6)
        np.testing.assert_allclose(d[-1], deswells(tr, 0)[-1], atol=1e-6)


def test_strong_coupling_limit_agrees_with_the_formula_as_for_two_gels():
    from hgchan.network.formula import network_period

    errors = {}
    for n in (2, 4):
        net = row(n, Q=2000.0)
        tr = channel_for(net, kernel="network", rtol=1e-7, atol=1e-10).transmit(
            {0: StrainSchedule.constant(0.2, 800.0)})
        T = np.diff(deswells(tr, n - 1))[-4:].mean()
        errors[n] = T / network_period(net, {0: 0.2}) - 1.0
    assert abs(errors[2]) < 0.1  # the two-gel formula's own margin here (4.3 % measured;
    # the 4-gel chain: 3.8 %)
    assert abs(errors[4]) <= abs(errors[2]) + 0.01


def test_banded_lu_solves_like_lapack():
    from hgchan.channel import _network_kernel as k

    rng = np.random.default_rng(1)
    for n, kl in ((8, 2), (20, 4), (13, 12), (6, 1)):
        M = np.zeros((n, n))
        for i in range(n):
            for j in range(max(0, i - kl), min(n, i + kl + 1)):
                M[i, j] = rng.normal()
        M[np.arange(n), np.arange(n)] *= 1e-3  # small pivots: the LU must interchange rows
        b = rng.normal(size=n)
        F = np.zeros((n, n))
        F[:, :] = M
        piv = np.zeros(n, dtype=np.int64)
        dinv = np.zeros(n)
        assert k.band_factor(F, piv, dinv, n, kl)
        np.testing.assert_array_equal(dinv, 1.0 / np.diag(F))
        x = np.r_[0.0, b].copy()
        k.band_solve(F, piv, dinv, x, 1, n, kl)
        np.testing.assert_allclose(x[1:], np.linalg.solve(M, b), rtol=1e-9, atol=1e-12)
        assert np.any(piv != np.arange(n))


@njit(cache=True)
def _kernel_solve(y, p, modes, ws, seg, fac, x):
    """The network kernel's own segment, Jacobian, factors and solve of ``x[1:-1]``, from
    compiled code (as the core calls them); returns which factors it used."""
    nk.begin_segment(y, p, modes, seg, 0.0, 0.0, False, ws)
    nk.jacobian(y, p, modes, ws)
    nk.factor(ws, fac)
    nk.solve(ws, x, 1, fac)
    return ws[4][nk.INT_LU]


def test_a_chains_stage_matrix_is_solved_by_block_thomas_like_lapack():
    """The kernel's own J of a row of 8 (held sender, free gels in both modes) at states of
    a run, factored for the step sizes of that run and beyond: the chain's factors are
    the block Thomas ones, and the solve agrees with LAPACK on the dense fac I - J."""
    from hgchan.channel import _network_kernel as k
    from hgchan.channel._rodas4 import GAMMA

    net = row(8)
    ch = channel_for(net, rtol=1e-6, atol=1e-9)
    tr = ch.transmit({0: SCHEDULE})
    pos = ch.node_order()
    eu, ev, eq = ch.edges(pos)
    times, strain = ch.segments({0: SCHEDULE})
    ws = k.workspace(net.n, ch.n_nodes, ch._kl(pos), (eu, ev, eq), ch.tables(strain, pos))
    n = 2 * ch.n_nodes
    p = np.array([1.0, 15.0, 5.0, 0.0])
    rng = np.random.default_rng(2)
    rows = rng.choice(tr.t.size, size=25, replace=False)
    steps = np.diff(tr.t)
    steps = steps[steps > 0]
    for seg in (1, 2):
        for r in rows:
            y = np.empty(n)
            y[0::2] = tr.X[r, np.argsort(pos)]
            y[1::2] = tr.Y[r, np.argsort(pos)]
            modes = rng.integers(0, 2, net.n).astype(np.int64)
            x = np.zeros(n + 2)
            _kernel_solve(y, p, modes, ws, float(seg), 1.0, x)  # the Jacobian into ws[0]
            J = ws[0].copy()
            # the pattern block Thomas relies on: neighbours coupled by multiples of I
            assert np.all(J[0::2, 0::2].diagonal(1) == J[1::2, 1::2].diagonal(1))
            assert np.all(J[0::2, 1::2].diagonal(1) == 0.0)
            assert np.all(np.triu(J, 4) == 0.0) and np.all(np.tril(J, -4) == 0.0)
            for h in (steps.min(), np.median(steps), steps.max(), 10.0):
                fac = 1.0 / (h * GAMMA)
                b = rng.normal(size=n)
                x = np.r_[0.0, b, 0.0]
                assert _kernel_solve(y, p, modes, ws, float(seg), fac, x) == k.LU_BLOCKTRI
                M = fac * np.eye(n) - J
                ref = np.linalg.solve(M, b)
                assert x[0] == 0.0 and x[-1] == 0.0
                tol = 1e-14 * np.linalg.cond(M)
                assert np.max(np.abs(x[1:-1] - ref)) <= tol * np.abs(ref).max()


def test_chunking_does_not_change_a_network_run():
    net = row(4)
    ref = channel_for(net).transmit({0: SCHEDULE})
    again = channel_for(net, chunk_steps=7).transmit({0: SCHEDULE})
    assert ref.stats["steps"] > 1000
    assert np.array_equal(ref.t, again.t) and np.array_equal(ref.Y, again.Y)


def test_a_row_is_banded_whatever_the_listing_order():
    """Reverse Cuthill-McKee: a row of 8 listed out of order still has half-bandwidth 2."""
    order = [3, 0, 7, 1, 5, 2, 6, 4]
    roles = {0: "sender", 7: "receiver"}
    gels = [{"name": f"g{i}", "role": roles.get(i, "passive"), "position": 26.0 * i}
            for i in order]
    net = network_from_dict({**BASE, "Q": 40.0, "topology": "row", "gels": gels})
    ch = channel_for(net)
    assert ch._kl(ch.node_order()) == 2


def test_chemical_noise_through_the_network_kernel_equals_the_two_gel_kernels():
    """The Langevin kick of the network kernel against the two-gel kernel's: both call the
    one kinetics.langevin_kick (checked against the linear-noise approximation in
    test_reduced), so this checks what the network adds, each gel's sigma/sqrt(a_i) from its
    own width and the order of the draws. Listed free gel first, the two kernels draw the
    same normals in the same order from the same seed, so a noisy run agrees to round-off
    until a step decision could flip; it does not (measured 1e-8 tau over this run's 180 tau,
    4e-9 over 600 tau: round-off amplified by the oscillation)."""
    gels = [{"name": "rx", "role": "receiver", "position": 0.0},
            {"name": "tx", "role": "sender", "position": 26.0}]
    net = network_from_dict({**BASE, "Q": 40.0, "m": float("inf"), "topology": "row",
                             "gels": gels, "chemical_noise": 0.02, "seed": 7})
    sched = transmit([0, 2, 1], [0.0, 0.2, 0.4], 60.0)
    a = channel_for(net, kernel="two-gel", rtol=1e-7, atol=1e-10).transmit({1: sched})
    b = channel_for(net, kernel="network", rtol=1e-7, atol=1e-10).transmit({1: sched})
    assert b.stats["kernel"] == "network"
    for gel in (0, 1):
        ta, tb = deswells(a, gel), deswells(b, gel)
        assert ta.size == tb.size > 3
        np.testing.assert_allclose(tb, ta, rtol=0, atol=1e-7)
    # the noise acts: the same run without it switches elsewhere, by more than 1e-3 tau
    quiet = channel_for(net.replace(chemical_noise=0.0), kernel="network",
                        rtol=1e-7, atol=1e-10).transmit({1: sched})
    tq = deswells(quiet, 0)
    n = min(tq.size, deswells(b, 0).size)
    assert np.max(np.abs(tq[:n] - deswells(b, 0)[:n])) > 1e-3
    # and another seed gives another run
    other = channel_for(net.replace(seed=8), kernel="network", rtol=1e-7,
                        atol=1e-10).transmit({1: sched})
    n = min(deswells(other, 0).size, deswells(b, 0).size)
    assert np.max(np.abs(deswells(other, 0)[:n] - deswells(b, 0)[:n])) > 1e-3


def test_each_gels_kick_has_the_chemical_langevin_covariance_over_its_width():
    """The network kernel's kick on one gel of width a = 2.5 (cur_w = 1/a), drawn 20 000
    times: the increments' covariance must be sigma^2 h / a * sum_j r a_j nu_j nu_j^T, with
    the Brusselator's propensities a_j = (A, X^2 Y, B X, X) and stoichiometry nu_j = (1, 0),
    (1, -1), (-1, 1), (-1, 0) written out here (the chemical Langevin equation). The
    sampling error of a variance is sqrt(2 / 20 000) = 1 %: tolerance 5 %."""
    from numba import njit

    from hgchan.channel import _network_kernel as k

    a, r, sigma, h = 2.5, 1.3, 0.05, 0.01
    X, Y, A, B = 1.2, 3.0, 1.0, 15.0
    tables = (np.full((1, 1, 2), r), np.full((1, 1, 2), 1.0 / a), np.ones((1, 1, 2)),
              np.zeros((1, 1)))
    edges = (np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64), np.zeros(0))
    ws = k.workspace(1, 1, 1, edges, tables)
    p = np.array([A, B, 5.0, sigma])

    @njit
    def draws(y0, p, modes, h, ws, out):
        np.random.seed(3)
        y = y0.copy()
        for i in range(out.shape[0]):
            y[:] = y0
            k.kick(y, p, modes, h, ws)
            out[i] = y - y0

    out = np.empty((20_000, 2))
    draws(np.array([X, Y]), p, np.zeros(1, dtype=np.int64), h, ws, out)
    prop = np.array([A, X * X * Y, B * X, X])
    nu = np.array([[1.0, 0.0], [1.0, -1.0], [-1.0, 1.0], [-1.0, 0.0]])
    expected = sigma ** 2 * h / a * (nu.T * (r * prop)) @ nu
    np.testing.assert_allclose(np.cov(out.T), expected, rtol=0.05,
                               atol=0.05 * abs(expected[0, 1]))
    assert abs(out.mean(axis=0)).max() < 4 * np.sqrt(expected.diagonal().max() / 20_000)
