"""The full model of N gels in a row (hgchan.channel.full_row) against independent results.

- A row of two is the two-gel full model (FullChannel): the same discretisation and the
  same floating-point operations, so every event time agrees to round-off (measured: bit
  for bit), with strain steps too.
- Mirror symmetry: the row read right to left gives the same periods.
- Conservation: every gel keeps its polymer exactly (a linear invariant), the species
  change only by the reaction (the fluxes telescope; with the reaction off the totals stay
  put through a run with moving interfaces).
- The Jacobian (block tridiagonal + border) against differences of the right-hand side,
  and the Woodbury solve against a dense solve of the same matrix.
- At strong coupling and short gaps a row of three approaches the reduced network model.
- Bad input: every refusal is one InputError naming the field (exit 2 on the command line).
"""

import numpy as np
import pytest

from _blocks import dense_block_tridiagonal
from hgchan.channel import channel_for
from hgchan.channel.full import FullChannel
from hgchan.channel.full_row import FullRowChannel
from hgchan.errors import InputError
from hgchan.network.scene import network_from_dict
from hgchan.scenes import load_scene
from hgchan.transmitter import StrainSchedule, transmit

FULL = dict(gel_interior="resolved", swelling="poroelastic", water="diffusive")


def row_of(scene, gels, **network):
    """A network scene with the physics of the two-gel ``scene`` and ``gels`` given as
    ``(name, role, position)``."""
    data = scene.model_dump()
    data.update(name="row", topology="row", **network,
                gels=[{"name": n, "role": r, "position": x} for n, r, x in gels])
    return network_from_dict(data)


def deswells(trace, gel):
    return trace.events.select("deswell", gel=gel)


def switch_times(trace):
    """Every threshold event (no strain steps) as (t, gel, kind), in order."""
    keep = trace.events.kind != "strain"
    return (trace.events.t[keep], trace.events.gel[keep].astype(int),
            trace.events.kind[keep].astype(str))


# ------------------------------------------------------------------ a row of two

@pytest.fixture(scope="module")
def two_gel_schedule():
    # three slots of 100 tau at two strain levels: two undrained steps of the held gel
    return transmit(np.array([1, 0, 1]), np.array([0.0, 0.2]), 100.0)


def assert_same_events(ref, row, gel_of, atol):
    """Every gel's times of every kind of switch agree within ``atol`` (``gel_of``: the
    row's index of each of ``ref``'s gels)."""
    for kind in ("deswell", "reswell", "slide-in", "slide-out"):
        for g_ref, g_row in enumerate(gel_of):
            a, b = ref.events.select(kind, gel=g_ref), row.events.select(kind, gel=g_row)
            assert a.size == b.size, (kind, g_ref)
            np.testing.assert_allclose(b, a, rtol=0, atol=atol)


def test_row_of_two_is_the_two_gel_full_model(two_gel_schedule):
    """FullChannel on short-gap-full (free gel 1 at the left wall, held gel 2 at the right)
    and the row of the same two gels, 8 cells per subdomain, the same tolerances.
    Expected: the same discretisation and the same floating-point operations in the same
    order, so the same steps and every event (gel, kind, time) the same to the last bit
    (asserted to 1e-12 tau; measured 0.0), with two undrained strain steps and sliding."""
    scene = load_scene("short-gap-full")
    ref = FullChannel(scene, cells=8).transmit(two_gel_schedule)
    net = row_of(scene, [("rx", "receiver", 0.0), ("tx", "sender", scene.ell - 1.0)])
    row = FullRowChannel(net, cells=8).transmit({1: two_gel_schedule})
    t_ref, g_ref, k_ref = switch_times(ref)
    t_row, g_row, k_row = switch_times(row)
    assert len(t_ref) >= 6 and "slide-in" in k_ref  # both gels switch, one slides
    assert list(k_row) == list(k_ref) and list(g_row) == list(g_ref)
    np.testing.assert_allclose(t_row, t_ref, rtol=0, atol=1e-12)
    assert row.stats["steps"] == ref.stats["steps"]
    np.testing.assert_allclose(row.width[-1], ref.width[-1], rtol=1e-12)
    assert list(row.events.select("strain", gel=1)) == [100.0, 200.0]


def test_row_of_two_mirrored_is_the_two_gel_full_model(two_gel_schedule):
    """The same two gels with the held one at the left wall: the mirror image of
    FullChannel's problem. The stencils are mirror images, but sums run the other way, so
    the first events differ by round-off (measured 8e-14 tau); that changes the step
    sequence later, after which the two runs differ by the integration's own error
    (measured at most 1.1e-7 tau at rtol 1e-5 with the upwinded polymer flux, 3.5e-6 with
    its face average). Tolerance 2e-5 tau (twice rtol per tau of the run's time scale, far
    below one step of about 0.3 tau; a stencil that is not the mirror image shifts events
    by O(dx) = 0.1 tau)."""
    scene = load_scene("short-gap-full")
    ref = FullChannel(scene, cells=8).transmit(two_gel_schedule)
    net = row_of(scene, [("tx", "sender", 0.0), ("rx", "receiver", scene.ell - 1.0)])
    row = FullRowChannel(net, cells=8).transmit({0: two_gel_schedule})
    assert abs(row.events.t[0] - ref.events.t[0]) < 1e-12
    assert_same_events(ref, row, (1, 0), atol=2e-5)


def test_row_of_three_is_mirror_symmetric():
    """tx | g2 | rx against rx | g2 | tx at the same gaps: the same problem seen from the
    other wall, so the same event times up to round-off and the step-sequence changes it
    causes (as in the mirrored row of two: tolerance 2e-5 tau). At atol 1e-10 the largest
    difference is 1.9e-6 tau at rtol 1e-5, 1.3e-8 at 1e-6 and 2.6e-9 at 1e-7: it is the
    integration's error, which a broken mirror image would not follow (at the default atol
    1e-8 it reached 5.5e-5 tau by 417 tau)."""
    scene = load_scene("short-gap-full")
    sched = StrainSchedule.constant(0.2, 500.0)
    opts = dict(cells=8, atol=1e-10)
    a = FullRowChannel(row_of(scene, [("tx", "sender", 0.0), ("g2", "passive", 2.5),
                                      ("rx", "receiver", 5.5)]), **opts).transmit({0: sched})
    b = FullRowChannel(row_of(scene, [("rx", "receiver", 0.0), ("g2", "passive", 3.0),
                                      ("tx", "sender", 5.5)]), **opts).transmit({2: sched})
    assert deswells(a, 2).size >= 3
    assert_same_events(a, b, (2, 1, 0), atol=2e-5)


# ------------------------------------------------------------------ the discrete operator

def row3(variant=None, positions=(0.0, 2.5, 5.5)):
    scene = load_scene("short-gap-full").replace(**(variant or {}))
    return FullRowChannel(row_of(scene, [("tx", "sender", positions[0]),
                                         ("g2", "passive", positions[1]),
                                         ("rx", "receiver", positions[2])]), cells=8)


def random_state(ch, rng, strains=(0.2, 0.0, 0.0)):
    """``(p, y)`` of a row with random concentrations and polymer fractions in every cell
    (the gels at their starting widths, the geometry perturbed)."""
    from hgchan.channel import _full_row_kernel as rk

    N, n = ch.scene.n, ch.cells
    p = ch.parameters(np.array(strains))
    for u in range(N):
        base = rk.N_SCALARS + rk.N_PER_GEL * u
        p[base + rk.G_LO] = 1.0 if u else 1.728
        p[base + rk.G_HI] = 1.5 if u else 2.3
    y = ch.initial_state(np.array(strains))
    g0 = 3 * n * (2 * N - 1)
    y[g0:g0 + N] *= rng.uniform(0.85, 1.15, N)
    y[g0 + N:] += rng.uniform(-0.2, 0.2, N - 2)
    for d in range(2 * N - 1):
        dx = rk.sub_width(y, p, d) / n
        cells = slice(3 * d * n, 3 * (d + 1) * n)
        block = np.empty((n, 3))
        block[:, :2] = rng.uniform(0.1, 6.0, (n, 2)) * dx
        block[:, 2] = rng.uniform(1.0, 2.5, n) * dx if d % 2 == 0 else 0.0
        y[cells] = block.ravel()
    return p, y


def dense_jacobian(rk, y, p, modes, ws):
    """J = B + Ucol W from the kernel's storage, as a dense matrix."""
    rk.jacobian_blocks(y, p, modes, ws[0], ws[1], ws[2], ws[6], ws[7], ws[8], ws[9], ws[16],
                       ws[17], ws[18], ws[19])
    D, L, U, Ucol, widx, wval, wcnt = ws[0], ws[1], ws[2], ws[6], ws[7], ws[8], ws[9]
    J = dense_block_tridiagonal(D, L, U, y.size)
    W = np.zeros((Ucol.shape[1], y.size))
    for r in range(W.shape[0]):
        W[r, widx[r, :wcnt[r]]] = wval[r, :wcnt[r]]
    return J + Ucol @ W


@pytest.mark.parametrize("modes,variant", [
    ((0, 1, 0), dict(advection=True)),
    ((1, 0, 2), dict(advection=True)),
    ((2, 2, 1), dict(advection=False)),
    ((0, 1, 1), dict(advection=True, rate_law="constant", catalyst_in_water=True)),
])
def test_jacobian_is_the_derivative_of_the_rhs_and_the_solve_inverts_it(modes, variant,
                                                                        rng):
    """Every column of the assembled Jacobian against central differences of the full
    right-hand side (interface velocities included), at a random state of a row of three
    (an interior gel with two interfaces). Sliding gels sit inside their ramp. Then
    ``factor`` + ``solve`` (block Thomas + Woodbury) against numpy's dense solve of
    fac I - J. The one documented approximation (a sliding interior gel with advection)
    is not among these cases."""
    from hgchan.channel import _full_row_kernel as rk

    ch = row3(variant)
    p, y = random_state(ch, rng)
    m = np.array(modes, dtype=np.int64)
    N, n = 3, ch.cells
    for g in range(N):  # Y on a sliding gel's interfaces inside the ramp
        if m[g] == 2:
            for j in ([2 * g - 1] if g else []) + ([2 * g] if g < N - 1 else []):
                for k in ((j + 1) * n - 1, (j + 1) * n):
                    dx = rk.sub_width(y, p, k // n) / n
                    y[3 * k + 1] = p[rk.P_YS] * (1.0 + 0.3 * p[rk.P_SLIDEW]) * dx
    seg = np.zeros((1, N))
    ws = rk.workspace(n, N, (seg, seg + 1.0, seg + 1.5))
    J = dense_jacobian(rk, y, p, m, ws)
    v = np.empty(2 * N - 2)
    fp, fm = np.empty_like(y), np.empty_like(y)
    fd = np.zeros_like(J)
    for i in range(y.size):
        h = 1e-6 * max(abs(y[i]), 1e-3)
        yp, ym = y.copy(), y.copy()
        yp[i] += h
        ym[i] -= h
        rk.rate(yp, p, m, v, fp)
        rk.rate(ym, p, m, v, fm)
        fd[:, i] = (fp - fm) / (2 * h)
    assert np.abs(fd).max() > 1.0
    np.testing.assert_allclose(J, fd, rtol=1e-4, atol=1e-5 * np.abs(fd).max())
    fac = 37.0
    b = rng.normal(size=y.size)
    x = b.copy()
    rk.factor_blocks(fac, ws[0], ws[1], ws[2], ws[6], ws[7], ws[8], ws[9], ws[3], ws[4],
                     ws[5], ws[10], ws[11], ws[12], ws[13], ws[14])
    rk.solve_blocks(ws[3], ws[4], ws[2], ws[5], ws[10], ws[11], ws[12], ws[7], ws[8], ws[9],
                    x, fac, ws[13], ws[15])
    J_kernel = dense_jacobian(rk, y, p, m, ws)
    np.testing.assert_allclose(x, np.linalg.solve(fac * np.eye(y.size) - J_kernel, b),
                               rtol=1e-9, atol=1e-12 * np.abs(x).max())


@pytest.mark.parametrize("modes", [(0, 0, 0), (1, 2, 0), (1, 1, 1)])
def test_fluxes_telescope_and_polymer_stays_in_each_gel(modes, rng):
    """With advection off, the sum of every cell's rate of X (and Y) is the reaction alone,
    summed independently here from the cell concentrations (diffusion and grid motion
    move amounts between cells only); each gel's polymer rate sums to zero."""
    from hgchan.channel import _full_row_kernel as rk
    from hgchan.physics.kinetics import brusselator_rates

    ch = row3(dict(advection=False))
    p, y = random_state(ch, rng)
    m = np.array(modes, dtype=np.int64)
    N, n = 3, ch.cells
    f = np.empty_like(y)
    rk.rate(y, p, m, np.empty(2 * N - 2), f)
    react_x = react_y = 0.0
    for g in range(N):
        dx = rk.sub_width(y, p, 2 * g) / n
        cells = np.arange(2 * g * n, (2 * g + 1) * n)
        X, Y, phi = y[3 * cells] / dx, y[3 * cells + 1] / dx, y[3 * cells + 2] / dx
        rx, ry = brusselator_rates(X, Y, p[rk.P_A], p[rk.P_B])
        kappa = ch.scene.gels[g].kappa
        react_x += np.sum(dx * kappa * phi * rx)
        react_y += np.sum(dx * kappa * phi * ry)
        u = f[3 * cells + 2]
        assert abs(u.sum()) < 1e-11 * np.abs(u).max()
    nc = 3 * n * (2 * N - 1)
    assert f[0:nc:3].sum() == pytest.approx(react_x, rel=1e-11)
    assert f[1:nc:3].sum() == pytest.approx(react_y, rel=1e-11)


def test_py_pde_state_and_rate_are_the_kernels(rng):
    """The run's final state comes back as py-pde fields (MX, MY, U on the reference grid
    of 5 x 8 cells, the geometry in its own field) holding the kernel's state, and the
    PDE's evolution rate on them is the kernel's rate, field by field."""
    from hgchan.channel import _full_row_kernel as rk
    from hgchan.channel import _row_pde as rp

    ch = row3()
    tr = ch.transmit({0: StrainSchedule.constant(0.2, 20.0)})
    state, eq = tr.extra["state"], tr.extra["pde"]
    assert [f.label for f in state] == ["MX", "MY", "U", "geometry"]
    assert state.grid.shape == (5 * 8,)
    y = rp.pack(state.data, 3)
    assert y[-4:-1] == pytest.approx(tr.width[-1][tr.extra["order"]], rel=1e-14)
    p, y = random_state(ch, rng)
    state = rp.make_state(state.grid, y, 3)
    eq = rp.RowPDE(p, np.array([1, 2, 0]), 3)
    f = np.empty_like(y)
    rk.rate(y, p, eq.modes, np.empty(4), f)
    rate = eq.evolution_rate(state)
    np.testing.assert_array_equal(rp.pack(rate.data, 3), f)
    assert np.all(rate.data[3, 4:] == 0.0)


def test_without_reaction_species_totals_and_polymer_stay_through_a_run():
    """The reaction switched off in the kernel (every gel's kappa 0) and every gel started
    deswollen, so all four interfaces move: the total X and Y amounts and each gel's
    polymer are linear invariants of the discrete system, kept to round-off (1e-11)
    however far the interfaces go (they move by a few percent of a width here)."""
    from hgchan.channel import _full_row_kernel as rk
    from hgchan.channel.integrator import ChunkedRun

    ch = row3(dict(advection=False))
    N, n = 3, ch.cells
    strains = np.array([0.2, 0.0, 0.0])
    seg_E = strains[None, :]
    lo, hi = ch.tables(seg_E)[1:]
    p = ch.parameters(strains)
    for u in range(N):
        p[rk.N_SCALARS + rk.N_PER_GEL * u + rk.G_KAPPA] = 0.0
    y0 = ch.initial_state(strains)
    nc = 3 * n * (2 * N - 1)
    y0[0:nc:3] *= np.linspace(0.5, 2.0, nc // 3)  # non-uniform X: diffusion works
    run = ChunkedRun(rk.advance, y0, p, np.ones(N, dtype=np.int64),
                     rk.workspace(n, N, (seg_E, lo, hi)),
                     (np.array([0.0, 20.0]), np.zeros(1), np.zeros(1), np.zeros(1)),
                     rec_width=1 + rk.N_ROW * N, h0=1e-4, rtol=1e-7, atol=1e-10,
                     hmin=1e-13, jumps=False)
    assert run.run()
    y = run.y
    g0 = nc
    assert np.max(np.abs(y[g0:g0 + N] / y0[g0:g0 + N] - 1)) > 0.02  # the gels moved
    assert y[0:nc:3].sum() == pytest.approx(y0[0:nc:3].sum(), rel=1e-11)
    assert y[1:nc:3].sum() == pytest.approx(y0[1:nc:3].sum(), rel=1e-11)
    for g in range(N):
        u = slice(3 * 2 * g * n + 2, 3 * (2 * g + 1) * n, 3)
        assert y[u].sum() == pytest.approx(y0[u].sum(), rel=1e-11)


def test_polymer_per_gel_is_kept_through_strain_steps_and_switches():
    """Each gel's polymer per unit length (mean Phi times width) is 1 for a free gel and
    1/(1 - E) for the held one (the undrained step's law), at every recorded step."""
    ch = row3()
    sched = transmit(np.array([1, 0, 1]), np.array([0.0, 0.2]), 120.0)
    tr = ch.transmit({0: sched})
    polymer = tr.Phi * tr.width
    assert len(tr.events.select("deswell")) >= 6
    np.testing.assert_allclose(polymer[:, 1:], 1.0, rtol=1e-11, atol=0)
    np.testing.assert_allclose(polymer[:, 0] * (1 - tr.strain[:, 0]), 1.0, rtol=1e-11,
                               atol=0)


# ------------------------------------------------------------------ against the reduced model

@pytest.mark.slow
def test_row_of_three_at_short_gaps_approaches_the_reduced_network_model():
    """Small Da (the gels well mixed), fast water, gaps of 0.003 a0 (strong coupling,
    Q_ij ~ 3e4 in the network model) and three different rates (kappa 1, 2, 0.5), so the
    shared period is the volume-weighted rate's, not any one gel's. Phi_inf = 1 and E = 0
    keep the widths fixed: a closed 1-D container can only swell a gel with water from
    the gaps, so gaps this short would otherwise pin the gels (measured: 45 % longer
    periods at gaps of 0.01 with Phi_inf = 1.5). Expected: the reduced network model's
    period, longer by the gaps' storage (gap volume / gel volume = 0.002; the network
    model has none), within the 1e-3 that the two-gel comparison with lumped storage
    accepts (test_full: test_full_model_approaches_reduced_with_lumped_storage). The
    two-gel analogue (one gap of 0.003, kappa 1 and 2) measured 1.4e-3 above the reduced
    model, its storage fraction being 1.5e-3; this row 1.85e-3."""
    from hgchan.channel.network import NetworkChannel

    scene = load_scene("short-gap-full").replace(Da=0.01, delta=5.5, ell=2.2,
                                                 advection=False, Phi_inf=1.0)
    gap = 0.003
    data = scene.model_dump()
    data.update(name="row", topology="row", gels=[
        {"name": "tx", "role": "sender", "position": 0.0, "kappa": 1.0},
        {"name": "g2", "role": "passive", "position": 1.0 + gap, "kappa": 2.0},
        {"name": "rx", "role": "receiver", "position": 2.0 + 2 * gap, "kappa": 0.5}])
    net = network_from_dict(data)
    sched = StrainSchedule.constant(0.0, 300.0)
    full = FullRowChannel(net, cells=8).transmit({0: sched})
    reduced_net = net.replace(gel_interior="well-mixed", swelling="instant",
                              water="quasi-static")
    red = NetworkChannel(reduced_net).transmit({0: sched})
    storage = 2 * gap / 3.0
    for g in range(3):
        t_full, t_red = deswells(full, g), deswells(red, g)
        p_full = np.median(np.diff(t_full[t_full > 100]))
        p_red = np.median(np.diff(t_red[t_red > 100]))
        assert abs(p_full / p_red - 1 - storage) < 1e-3
    # one shared oscillator: the rates' volume-weighted mean sets it, not kappa = 1 alone
    single = StrainSchedule.constant(0.0, 300.0)
    alone = NetworkChannel(reduced_net.replace(gels=[
        {**gl, "kappa": 1.0} for gl in data["gels"]])).transmit({0: single})
    t_one = deswells(alone, 0)
    assert abs(np.median(np.diff(t_one[t_one > 100])) / p_red - 1) > 0.1


# ------------------------------------------------------------------ selection and bad input

def test_channel_for_picks_the_full_row_model_for_a_full_row_scene():
    from hgchan.network import load_network

    net = load_network("chain-3-full")
    assert channel_for(net).name == "full-row"
    assert channel_for(load_network("chain-3")).name == "network"
    assert FullRowChannel.supports(load_network("chain-3")) is not None


@pytest.mark.parametrize("change,field", [
    (dict(topology="pool"), "topology"),
])
def test_bad_full_network_scenes_are_refused_naming_the_field(change, field):
    scene = load_scene("short-gap-full")
    data = scene.model_dump()
    data.update(name="bad", topology="row", gels=[
        {"name": "tx", "role": "sender", "position": 0.0},
        {"name": "rx", "role": "receiver", "position": 3.0}])
    data.update(change)
    with pytest.raises(InputError) as err:
        network_from_dict(data)
    assert err.value.field == field


def test_gels_that_start_touching_are_refused():
    """A soft held gel (m = 0: Phi^-(E) = 1) at E = 0.5 starts 1/(1 - E) = 2 a0 wide at the
    left wall: it reaches past the next gel's left edge at 1.5, so no water is left."""
    scene = load_scene("short-gap-full").replace(m=0.0)
    net = row_of(scene, [("tx", "sender", 0.0), ("rx", "receiver", 1.5)])
    with pytest.raises(InputError) as err:
        FullRowChannel(net, cells=8).transmit({0: StrainSchedule.constant(0.5, 10.0)})
    assert err.value.field == "gels[1].position"


def test_cli_refuses_a_pool_of_full_gels_with_exit_2(tmp_path):
    from typer.testing import CliRunner

    from hgchan.cli import app

    path = tmp_path / "pool-full.toml"
    path.write_text('name = "pool-full"\ngel_interior = "resolved"\nswelling = "poroelastic"\n'
                    'water = "diffusive"\ntopology = "pool"\n'
                    '[[gels]]\nname = "tx"\nrole = "sender"\n'
                    '[[gels]]\nname = "rx"\nrole = "receiver"\n')
    result = CliRunner().invoke(app, ["network", "send", "PRR", "--scene", str(path)])
    assert result.exit_code == 2, result.output
    assert "topology" in result.output and "pool" in result.output
    assert "Traceback" not in result.output


def test_a_numerical_failure_is_a_numerical_error_naming_scene_and_time():
    """A step budget the run cannot meet (max_steps = 20) stops it with NumericalError
    (exit 3), naming the scene and the time it got to, not a traceback or a hang."""
    from hgchan.errors import NumericalError

    ch = FullRowChannel(row3().scene, cells=8, max_steps=20)
    with pytest.raises(NumericalError) as err:
        ch.transmit({0: StrainSchedule.constant(0.2, 100.0)})
    assert err.value.exit_code == 3
    assert "row" in str(err.value) and "step limit" in str(err.value)


def test_variable_names_follow_the_scene():
    from hgchan.channel import _rodas as core

    ch = row3()  # tx, g2, rx left to right, 8 cells per subdomain
    n = ch.cells
    assert ch.variable_name(3 * (2 * n + 1) + 1) == "Y in gel 'g2' cell 1"
    assert ch.variable_name(3 * n) == "X in the water between 'tx' and 'g2' cell 0"
    assert ch.variable_name(3 * 5 * n + 3) == "left edge of gel 'g2'"
    assert ch.variable_name(2, core.FAIL_CHATTER) == "Y at gel 'rx''s interface"


@pytest.mark.slow
def test_network_send_decodes_prr_through_the_full_row_model():
    """The built-in chain-3-full through the command line: PRR arrives (0 of 9 wrong)."""
    import json

    from typer.testing import CliRunner

    from hgchan.cli import app

    result = CliRunner().invoke(app, ["network", "send", "PRR", "--scene", "chain-3-full",
                                      "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["kernel"] == "full-row"
    assert [(link["gel"], link["decoded_text"]) for link in data["links"]] == [("rx", "PRR")]
    assert data["links"][0]["symbol_errors"] == 0


def test_an_interior_held_gel_steps_undrained_about_its_centre():
    """Two senders, the second one interior: at its strain step its width scales by
    (1 - E_old)/(1 - E_new) at once (undrained) and its centre stays put, so the two
    waters beside it give up the same width; its polymer per length is 1/(1 - E) at every
    step of the run (as for the end gel)."""
    from hgchan.channel import _full_row_kernel as rk

    scene = load_scene("short-gap-full")
    net = row_of(scene, [("tx", "sender", 0.0), ("mid", "sender", 3.0),
                         ("rx", "receiver", 6.0)])
    ch = FullRowChannel(net, cells=8)
    hold = StrainSchedule.constant(0.2, 60.0)
    step = transmit(np.array([0, 1]), np.array([0.0, 0.3]), 30.0)
    from hgchan.channel.network import NetworkChannel

    strain = NetworkChannel.segments(ch, {0: hold, 1: step})[1]
    seg_E, lo, hi = ch.tables(strain)
    y = ch.initial_state(seg_E[0])
    p = ch.parameters(seg_E[0])
    g0 = 3 * ch.cells * 5
    before = [rk.sub_width(y, p, d) for d in range(5)]
    centre = y[g0 + 3] + 0.5 * y[g0 + 1]
    status, _ = rk.begin_strain(y, p, 1, seg_E, lo, hi)
    after = [rk.sub_width(y, p, d) for d in range(5)]
    assert status == rk.OK
    assert after[2] == pytest.approx(before[2] * (1 - 0.0) / (1 - 0.3), rel=1e-14)
    assert y[g0 + 3] + 0.5 * y[g0 + 1] == pytest.approx(centre, rel=1e-14)
    assert before[1] - after[1] == pytest.approx(before[3] - after[3], rel=1e-12)
    assert after[1] < before[1] and after[0] == before[0] and after[4] == before[4]
    tr = ch.transmit({0: hold, 1: step})
    polymer = tr.Phi * tr.width
    np.testing.assert_allclose(polymer[:, 1] * (1 - tr.strain[:, 1]), 1.0, rtol=1e-11,
                               atol=0)
    np.testing.assert_allclose(polymer[:, 0] * (1 - tr.strain[:, 0]), 1.0, rtol=1e-11,
                               atol=0)
    assert list(tr.events.select("strain", gel=1)) == [30.0]


@pytest.mark.slow
def test_row_of_three_period_converges_under_grid_refinement():
    """The steady period of every gel of a row of three (the passive gel interior) at 8,
    16 and 32 cells per subdomain: the differences shrink at better than first order
    (the two-gel model's test_period_converges_under_grid_refinement measured order 1.5;
    here asserted d2 < d1 / 2; measured 144.6704, 144.6723, 144.6728 tau, order 1.9), and
    the finest is settled to 1e-4 of the period."""
    scene = load_scene("short-gap-full").replace(advection=False)
    net = row_of(scene, [("tx", "sender", 0.0), ("g2", "passive", 3.0),
                         ("rx", "receiver", 6.0)])
    sched = StrainSchedule.constant(0.2, 500.0)
    periods = []
    for cells in (8, 16, 32):
        tr = FullRowChannel(net, cells=cells, rtol=1e-7, atol=1e-10).transmit({0: sched})
        t = deswells(tr, 0)
        periods.append(np.median(np.diff(t[t > 200])))
    d1, d2 = abs(periods[1] - periods[0]), abs(periods[2] - periods[1])
    assert d2 < d1 / 2
    assert d2 < 1e-4 * periods[2]


# ------------------------------------------------------------------ chemical noise

@pytest.fixture(scope="module")
def short_schedule():
    # three slots of 30 tau at two strain levels: the free gel deswells near 9.6 tau
    return transmit(np.array([1, 0, 1]), np.array([0.0, 0.2]), 30.0)


@pytest.mark.slow
@pytest.mark.parametrize("water", [False, True])
def test_row_of_two_with_chemical_noise_is_the_two_gel_full_model(short_schedule, water):
    """Chemical noise 0.01, seed 3, on short-gap-full and on the row of the same two gels
    (with and without the catalyst in the water, whose cells are kicked then). Expected:
    the kicks draw the normal numbers cell by cell left to right, as the two-gel kernel,
    from the same seed, so the same steps and events to the last bit (measured: identical;
    at 100 tau slots too, 1.4 million steps). Slow: about 40 s warm (the two runs), with
    the two noisy kernels' first compile about 100 s."""
    scene = load_scene("short-gap-full").replace(chemical_noise=0.01, seed=3,
                                                 catalyst_in_water=water)
    ref = FullChannel(scene, cells=8).transmit(short_schedule)
    net = row_of(scene, [("rx", "receiver", 0.0), ("tx", "sender", scene.ell - 1.0)])
    row = FullRowChannel(net, cells=8).transmit({1: short_schedule})
    t_ref, g_ref, k_ref = switch_times(ref)
    t_row, g_row, k_row = switch_times(row)
    assert len(t_ref) >= 1
    assert list(k_row) == list(k_ref) and list(g_row) == list(g_ref)
    assert np.array_equal(t_row, t_ref)
    assert row.stats["steps"] == ref.stats["steps"]
    assert np.array_equal(row.width[-1], ref.width[-1])


def test_the_kick_with_zero_noise_leaves_the_state_unchanged(rng):
    from hgchan.channel import _full_row_kernel as rk

    net = row_of(load_scene("short-gap-full").replace(catalyst_in_water=True),
                 [("tx", "sender", 0.0), ("g1", "receiver", 2.0), ("g2", "receiver", 4.0)])
    ch = FullRowChannel(net, cells=8)
    E = np.zeros(3)
    p = ch.parameters(E)
    y = ch.initial_state(E)
    amounts = np.arange(3 * 8 * 5) % 3 != 2
    y[:3 * 8 * 5][amounts] += 0.1 * (0.5 + rng.random(amounts.sum())) / 8
    y0 = y.copy()
    rk.langevin_kick_cells(y, p, 0.01)  # p[P_NOISE] = 0
    assert np.array_equal(y, y0)
    p[rk.P_NOISE] = 0.01
    rk.langevin_kick_cells(y, p, 0.01)
    changed = np.nonzero(y != y0)[0]
    # X and Y of every cell, gels and water (catalyst in the water), never Phi or geometry
    assert set(changed) == {i for i in range(3 * 8 * 5) if i % 3 != 2}


def test_noisy_kernel_without_noise_is_the_quiet_kernel(short_schedule, monkeypatch):
    """sigma = 0 through advance_noisy (the noise code compiled in, not switched on):
    the quiet run's steps and events to the last bit."""
    from hgchan.channel import _full_row_kernel as rk

    net = row_of(load_scene("short-gap-full"),
                 [("tx", "sender", 0.0), ("g1", "receiver", 2.0), ("g2", "receiver", 4.0)])
    quiet = FullRowChannel(net, cells=8).transmit({0: short_schedule})
    monkeypatch.setattr(rk, "advance", rk.advance_noisy)
    noisy = FullRowChannel(net, cells=8).transmit({0: short_schedule})
    assert np.array_equal(quiet.t, noisy.t) and np.array_equal(quiet.Y, noisy.Y)
    assert np.array_equal(quiet.events.t, noisy.events.t)
    assert quiet.stats["steps"] == noisy.stats["steps"]


def test_chemical_noise_changes_a_row_of_three_and_the_seed_repeats_it():
    """A row of three (an interior gel with two interfaces), 15 tau (past the first
    deswelling): noise 0.01 moves the free gels' widths; the same seed gives the same run
    to the last bit, another seed another run."""
    short_schedule = StrainSchedule.constant(0.0, 15.0)
    scene = load_scene("short-gap-full")
    gels = [("tx", "sender", 0.0), ("g1", "receiver", 2.0), ("g2", "receiver", 4.0)]
    quiet = FullRowChannel(row_of(scene, gels), cells=8).transmit({0: short_schedule})
    runs = [FullRowChannel(row_of(scene.replace(chemical_noise=0.01, seed=seed), gels),
                           cells=8).transmit({0: short_schedule}) for seed in (5, 5, 6)]
    a, b, c = runs
    assert np.array_equal(a.t, b.t) and np.array_equal(a.width, b.width)
    assert np.array_equal(a.events.t, b.events.t)
    assert a.stats["steps"] == b.stats["steps"]
    assert not np.array_equal(a.width[-1], c.width[-1])
    assert not np.array_equal(a.width[-1], quiet.width[-1])
    assert a.stats["steps"] > quiet.stats["steps"]  # the step capped at noise_dt
    assert np.all(np.isfinite(a.Y)) and np.all(a.Y >= 0)
    # the noisy record: a row per NOISY_SPACING (first in each bin) and every event's,
    # within hgchan.budget's estimate for 3 gels; the quiet one keeps every step
    from hgchan import budget
    from hgchan.channel.full import NOISY_SPACING

    bins = np.floor(a.t / NOISY_SPACING)
    ordinary = np.r_[True, bins[1:] != bins[:-1]]
    assert np.all(ordinary | np.isin(a.t, a.events.t) | (a.t == a.t[-1]))
    assert a.t.size <= 15.0 / NOISY_SPACING + 1 + len(a.events) + 1
    assert a.t.size <= 15.0 * budget.full_rows_per_tau(1e-5, 3, NOISY_SPACING) + 2
    assert a.stats["rows_computed"] > 10 * a.t.size
    assert quiet.stats["rows"] == quiet.stats["rows_computed"] == quiet.stats["steps"] + 1


@pytest.mark.parametrize("value", ["nan", "-1"])
def test_cli_refuses_bad_chemical_noise_on_the_full_row_with_exit_2(value):
    from typer.testing import CliRunner

    from hgchan.cli import app

    result = CliRunner().invoke(app, ["network", "send", "PRR", "--scene", "chain-3-full",
                                      "--set", f"chemical_noise={value}"])
    assert result.exit_code == 2, result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and "chemical_noise" in lines[0], result.output


def test_the_core_refuses_a_workspace_whose_scratch_is_too_short():
    """Without reference counting (``CORE_NO_NRT``) the core's scratch is the workspace's
    last array, 11 n floats; one float short, ``advance`` raises instead of writing past
    its end (the views K, ys, ... would)."""
    from hgchan.channel import _full_row_kernel as rk
    from hgchan.channel import _rodas as core

    cells, gels = 4, 3
    seg = np.zeros((1, gels))
    ws = rk.workspace(cells, gels, (seg, seg, seg))
    n = ws[-1].shape[0] // 11
    short = ws[:-1] + (np.empty(11 * n - 1),)
    ctl = np.zeros(core.N_CTL)
    ictl = np.zeros(core.N_ICTL, dtype=np.int64)
    opts = np.zeros(core.N_OPTS)
    with pytest.raises(ValueError, match="shorter than 11 n"):
        rk.advance(np.ones(n), np.zeros(rk.N_SCALARS + rk.N_PER_GEL * gels),
                   np.zeros(gels, dtype=np.int64), short, ctl, ictl, opts,
                   np.zeros((gels, core.CHATTER_SWITCHES)), np.zeros(gels, dtype=np.int64),
                   np.array([0.0, 1.0]), np.zeros(1), np.zeros(1), np.zeros(1), 1.0,
                   np.int64(1), np.zeros((16, 1 + rk.N_ROW * gels)), np.zeros(16),
                   np.zeros((16, 3), dtype=np.int64), np.int64(0), np.int64(0))
