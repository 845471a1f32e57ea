"""Full channel (poroelastic gels, diffusive water, moving interfaces) against exact results.

Conservation laws (polymer exactly, species up to reaction), the analytic decay of a
diffusion mode and the uniform steady state, the small-amplitude deswelling of one gel
against linear diffusion, the interface velocity against the Stefan condition (exact for a
linear profile on a coarse grid, and its convergence order), grid convergence of the
period, and the limit in which the
reduced model with the gap's storage lumped onto the gels must agree.
"""

import math

import numpy as np
import pytest

from _blocks import dense_block_tridiagonal
from hgchan.channel import _full_kernel as fk
from hgchan.channel import channel_for
from hgchan.channel.full import FullChannel
from hgchan.errors import InputError
from hgchan.link import send
from hgchan.protocols import load_protocol
from hgchan.receiver import find_upward_crossings
from hgchan.scenes import Scene, load_scene
from hgchan.transmitter import StrainSchedule, transmit

FULL = dict(gel_interior="resolved", swelling="poroelastic", water="diffusive")


def run_kernel(ch, y0, p, duration, modes0=(0, 0), rtol=1e-7, atol=1e-10):
    """The final state after ``duration`` at constant strain, through the integrator core."""
    from hgchan.channel.integrator import ChunkedRun

    E = p[fk.F_E]
    segments = (np.array([0.0, duration]), np.array([E]), np.array([p[fk.F_PHI2LO]]),
                np.array([p[fk.F_PHI2HI]]))
    run = ChunkedRun(fk.advance, y0, p, np.array(modes0), fk.workspace(y0.size, ch.cells),
                     segments, rec_width=fk.N_SUMMARY, h0=1e-5, rtol=rtol, atol=atol,
                     hmin=1e-13, jumps=False)
    assert run.run(), (run.status, run.fail_time, run.fail_variable)
    return run.y


def cell_edges(n, a1, a2, ell):
    return np.concatenate([np.linspace(0, a1, n + 1), np.linspace(a1, ell - a2, n + 1)[1:],
                           np.linspace(ell - a2, ell, n + 1)[1:]])


# --- the discrete operator ---------------------------------------------------------------

def random_state(scene, rng, n=10, a1=0.8, a2=0.9):
    """``(channel, p, y, conc, phi, dx)``: gels of widths a1, a2 holding random
    concentrations and polymer fractions, at strain 0.2."""
    ch = FullChannel(scene, cells=n)
    p = ch.parameters(0.2)
    y = ch.initial_state(0.2)
    dx = np.diff(cell_edges(n, a1, a2, scene.ell))
    conc = rng.uniform(0.1, 6.0, (3 * n, 2))
    phi = np.concatenate([rng.uniform(1.0, 1.5, n), np.zeros(n), rng.uniform(1.7, 2.6, n)])
    y[0:9 * n:3], y[1:9 * n:3], y[2:9 * n:3] = conc[:, 0] * dx, conc[:, 1] * dx, phi * dx
    y[9 * n], y[9 * n + 1] = a1, a2
    return ch, p, y, conc, phi, dx


@pytest.mark.parametrize("v1,v2", [(0.3, -0.2), (-0.3, 0.25), (0.05, 0.1)])
def test_velocity_columns_of_the_jacobian_are_the_derivatives_of_the_rhs(v1, v2, rng):
    """The border columns d f / d v1, d f / d v2 are computed in closed form; against
    central differences of ``rhs_v`` (affine in v away from a face velocity's sign change,
    so the differences are exact to round-off)."""
    scene = Scene(B=15.0, Phi_inf=1.5, kappa2=3.0, advection=True, **FULL)
    _, p, y, _, _, _ = random_state(scene, rng)
    modes = np.zeros(2, dtype=np.int64)
    U = np.zeros((y.size, 4))
    fk.velocity_columns(y, p, v1, v2, U)
    d = 1e-6
    fp, fm = np.empty_like(y), np.empty_like(y)
    for col, (e1, e2) in ((2, (d, 0.0)), (3, (0.0, d))):
        fk.rhs_v(y, p, modes, v1 + e1, v2 + e2, fp)
        fk.rhs_v(y, p, modes, v1 - e1, v2 - e2, fm)
        fd = (fp - fm) / (2 * d)
        assert np.abs(U[:, col]).max() > 0.1
        np.testing.assert_allclose(U[:, col], fd, rtol=1e-6, atol=1e-6 * np.abs(fd).max())


@pytest.mark.parametrize("v1,v2", [(0.21, -0.17), (-0.21, 0.17), (0.21, 0.17)])
@pytest.mark.parametrize("modes", [(0, 0), (1, 0), (2, 2)])
@pytest.mark.parametrize("variant", [dict(advection=True), dict(advection=False),
                                     dict(advection=True, rate_law="constant"),
                                     dict(advection=True, catalyst_in_water=True)])
def test_cell_blocks_of_the_jacobian_are_the_derivatives_of_the_rhs(v1, v2, modes, variant,
                                                                     rng):
    """The block-tridiagonal part is in closed form (reaction, interstitial advection with
    its upwinding and, for a sliding gel, phi_eq's dependence on Y at the interface;
    diffusive and advective face fluxes); against central differences of ``rhs_v`` at
    fixed velocities over every cell-amount column (the bands outside the blocks must be
    zero). The velocities move every face forward, every face backward, or (the third
    pair) gel 1's forward, gel 2's backward and the water's both ways: both upwind sides."""
    scene = Scene(B=15.0, Phi_inf=1.5, kappa2=3.0, **FULL, **variant)
    ch, p, y, _, _, dx = random_state(scene, rng)
    n = ch.cells
    nc = 3 * n
    if 2 in modes:  # Y at both interfaces inside the sliding ramp, so phi_eq moves with it
        for k in (n - 1, n, 2 * n - 1, 2 * n):
            y[3 * k + 1] = p[fk.F_YS] * (1.0 + 0.3 * p[fk.F_SLIDEW]) * dx[k]
    m = np.array(modes, dtype=np.int64)
    D, L, U = (np.full((nc, 3, 3), np.nan) for _ in range(3))
    fk.cell_blocks(y, p, m, v1, v2, D, L, U)
    J = dense_block_tridiagonal(D, L, U, y.size)
    fp, fm = np.empty_like(y), np.empty_like(y)
    fd = np.zeros_like(J)
    for i in range(9 * n):
        h = 1e-6 * max(abs(y[i]), 1e-3)
        yp, ym = y.copy(), y.copy()
        yp[i] += h
        ym[i] -= h
        fk.rhs_v(yp, p, m, v1, v2, fp)
        fk.rhs_v(ym, p, m, v1, v2, fm)
        fd[:, i] = (fp - fm) / (2 * h)
    assert np.abs(fd).max() > 1.0
    np.testing.assert_allclose(J[:, :9 * n], fd[:, :9 * n], rtol=1e-5,
                               atol=1e-6 * np.abs(fd).max())


@pytest.mark.parametrize("modes", [(0, 0), (1, 0), (1, 1)])
@pytest.mark.parametrize("rate_law,catalyst", [("linear", False), ("constant", False),
                                               ("linear", True)])
def test_fluxes_telescope_species_change_only_by_reaction(modes, rate_law, catalyst, rng):
    scene = Scene(B=15.0, Phi_inf=1.5, kappa2=3.0, rate_law=rate_law,
                  catalyst_in_water=catalyst, **FULL)
    ch, p, y, conc, phi, dx = random_state(scene, rng)
    n = ch.cells
    f = np.empty_like(y)
    fk.rate(y, p, np.array(modes, dtype=np.int64), f)
    X, Y = conc[:, 0], conc[:, 1]
    kappa = np.concatenate([np.full(n, 1.0), np.full(n, 1.0 if catalyst else 0.0),
                            np.full(n, 3.0)])
    rho = phi if rate_law == "linear" else (phi > 0).astype(float)
    if catalyst:  # the water reacts at the base rate
        rho = np.where(phi > 0, rho, 1.0)
    rx = 1.0 + X * X * Y - 16.0 * X
    ry = 15.0 * X - X * X * Y
    assert f[0:9 * n:3].sum() == pytest.approx(np.sum(dx * kappa * rho * rx), rel=1e-11)
    assert f[1:9 * n:3].sum() == pytest.approx(np.sum(dx * kappa * rho * ry), rel=1e-11)
    # polymer: no flux through walls or interfaces
    assert abs(f[2:3 * n:3].sum()) < 1e-10 * np.abs(f[2:3 * n:3]).max()
    assert abs(f[6 * n + 2:9 * n:3].sum()) < 1e-10 * np.abs(f[6 * n + 2:9 * n:3]).max()
    assert np.all(f[3 * n + 2:6 * n:3] == 0.0)


# --- conservation over runs -----------------------------------------------------------------

def test_polymer_is_conserved_over_a_run_with_many_switches():
    scene = load_scene("short-gap-full")
    sched = transmit([0, 2, 1, 0], [0.0, 0.1, 0.3], 150.0)
    trace = FullChannel(scene, cells=12, snapshot_dt=7.0).transmit(sched)
    kinds = list(trace.events.kind)
    assert kinds.count("deswell") + kinds.count("reswell") >= 8
    n = 12
    snaps, t_snap = trace.extra["snapshots"], trace.extra["snapshot_t"]
    assert len(t_snap) > 50
    gel1 = snaps[:, 2:3 * n:3].sum(axis=1)
    gel2 = snaps[:, 6 * n + 2:9 * n:3].sum(axis=1)
    E = sched.strain_at(t_snap)
    assert np.allclose(gel1, 1.0, rtol=1e-11, atol=0)
    assert np.allclose(gel2 * (1 - E), 1.0, rtol=1e-11, atol=0)


def test_strain_step_is_undrained_then_drains_to_the_compressed_equilibrium():
    # no switching (Y* out of reach): a step 0 -> 0.3 at tau = 20 scales a2 by 1/0.7 at
    # once, then a2 relaxes to a0/((1-E) Phi2) with Phi2 = (1.3)^3 (m = inf)
    scene = Scene(Y_star=1e4, Da=0.5, **FULL)
    sched = transmit([0, 1], [0.0, 0.3], 20.0)
    trace = FullChannel(scene, cells=12).transmit(sched)
    t, a2 = trace.t, trace.width[:, 1]
    at = np.flatnonzero(t == 20.0)  # a jump is two rows at one time: before, after
    assert at.size == 2
    before, after = a2[at[0]], a2[at[-1]]
    assert before == pytest.approx(1.0, rel=1e-9)
    assert after == pytest.approx(before / 0.7, rel=1e-9)
    assert a2[-1] == pytest.approx(1.0 / (0.7 * 1.3**3), rel=1e-4)
    # the undrained step keeps the polymer fraction: mean Phi2 continuous at the step
    phi2 = trace.Phi[:, 1]
    assert phi2[at[-1]] == pytest.approx(phi2[at[0]], rel=1e-9)


def test_species_total_constant_without_reaction_and_uniform_steady_state():
    # kappa = 0 (no reaction), Y only in gel 1: the 1 : 5000 diffusivity jump at both
    # interfaces, then the uniform state Y = total / ell
    scene = Scene(Y_star=1e4, **FULL)
    ch = FullChannel(scene, cells=16)
    p = ch.parameters(0.0)
    p[fk.F_K1] = p[fk.F_K2] = 0.0
    y0 = ch.initial_state(0.0)
    n = ch.cells
    y0[1:3 * n:3] = 2.0 / n  # Y = 2 in gel 1 (cell width 1/n)
    out = run_kernel(ch, y0, p, 40.0)
    y = out
    total0, total = y0[1:9 * n:3].sum(), y[1:9 * n:3].sum()
    assert total == pytest.approx(total0, rel=1e-10)  # linear invariant, round-off only
    dx = np.diff(cell_edges(n, y[9 * n], y[9 * n + 1], scene.ell))
    assert np.allclose(y[1:9 * n:3] / dx, total0 / scene.ell, rtol=1e-5)


def test_diffusion_mode_decays_at_the_analytic_rate():
    # uniform diffusivity D = 1 over [0, ell] with no-flux walls: the cos(pi x/ell) mode
    # decays as exp(-D pi^2 t / ell^2) (gels do not move: Phi = Phi_eq, no switching)
    scene = Scene(Y_star=1e4, **FULL)
    ch = FullChannel(scene, cells=24)
    p = ch.parameters(0.0)
    p[fk.F_K1] = p[fk.F_K2] = 0.0
    p[fk.F_DW] = p[fk.F_DG]
    n, ell = ch.cells, scene.ell
    edges = cell_edges(n, 1.0, 1.0, ell)
    y0 = ch.initial_state(0.0)
    k = math.pi / ell
    y0[1:9 * n:3] = np.diff(edges) + 0.5 * np.diff(np.sin(k * edges)) / k
    t_end = 100.0
    y = run_kernel(ch, y0, p, t_end)
    dx = np.diff(edges)
    centre = 0.5 * (edges[1:] + edges[:-1])
    amp = lambda v: np.sum((v / dx - 1.0) * np.cos(k * centre) * dx) / np.sum(
        np.cos(k * centre) ** 2 * dx)
    ratio = amp(y[1:9 * n:3]) / amp(y0[1:9 * n:3])
    assert ratio == pytest.approx(math.exp(-(k**2) * t_end), rel=1e-2)


def test_single_gel_deswelling_follows_linear_diffusion():
    # a step of Phi_eq from 1 to 1 + eps at the interface of gel 1 (no reaction): to first
    # order in eps, Phi - 1 = eps u with u the heat-equation solution, so the width is
    # 1 - eps * mean(u) with mean(u) = 1 - sum 8/((2j+1)^2 pi^2) exp(-(2j+1)^2 pi^2 D t/4)
    eps = 0.01
    scene = Scene(Y_star=1e4, Phi_inf=1.0 + eps, Da=1.0, **FULL)
    ch = FullChannel(scene, cells=32)
    p = ch.parameters(0.0)
    p[fk.F_K1] = p[fk.F_K2] = 0.0
    n = ch.cells
    y0 = ch.initial_state(0.0)
    for t_end in (0.05, 0.2, 0.6, 1.5):
        y = run_kernel(ch, y0, p, t_end, modes0=(1, 0))
        j = np.arange(200)
        mean_u = 1 - np.sum(8 / ((2 * j + 1) ** 2 * math.pi**2)
                            * np.exp(-((2 * j + 1) ** 2) * math.pi**2 * t_end / 4))
        assert (1 - y[9 * n]) / eps == pytest.approx(mean_u, abs=0.02 * mean_u + 2e-3)


# --- oscillation: grid convergence and the reduced limit ------------------------------

def steady_width_period(trace, t0):
    c = find_upward_crossings(trace.t, trace.width[:, 0])
    return float(np.median(np.diff(c[c > t0])))


def test_period_converges_under_grid_refinement():
    scene = load_scene("short-gap-full").replace(advection=False)
    periods = [steady_width_period(FullChannel(scene, cells=c).transmit(
        StrainSchedule.constant(0.2, 600.0)), 200.0) for c in (8, 16, 32)]
    d1, d2 = abs(periods[1] - periods[0]), abs(periods[2] - periods[1])
    # observed order log2(d1/d2) ~ 1.5 (measured 1.56 from 8-16-32, 2.3 from 16-32-64)
    assert d2 < d1 / 2
    assert d2 < 1e-5 * periods[2]


def test_full_model_approaches_reduced_with_lumped_storage():
    # the reduction holds for small Da (instant, well-mixed gels) and fast water; the gap
    # still stores species, which the reduced model captures with water =
    # "quasi-static-storage" (measured: 1e-4 apart) and misses without it (11 % apart)
    scene = Scene(B=15.0, Phi_inf=1.5, Da=0.01, delta=5.5, ell=2.2, **FULL)
    full = steady_width_period(FullChannel(scene, cells=12).transmit(
        StrainSchedule.constant(0.2, 600.0)), 200.0)
    reduced = dict(gel_interior="well-mixed", swelling="instant", gap="exact")
    stored = steady_width_period(channel_for(scene.replace(
        water="quasi-static-storage", **reduced)).transmit(StrainSchedule.constant(0.2, 600.0)),
        200.0)
    plain = steady_width_period(channel_for(scene.replace(water="quasi-static", **reduced))
                                .transmit(StrainSchedule.constant(0.2, 600.0)), 200.0)
    assert full == pytest.approx(stored, rel=1e-3)
    assert abs(plain / full - 1) > 0.05


def test_paper_parameters_store_species_in_the_gap():
    # docs/design.md §5.7: at ell = 25 the gap is a reservoir, period ~ 800 instead of ~ 57.
    # Source of the band: the strong-coupling formula with the container-wide rate of a
    # storing gap (weighting "storage") gives 800 at E = 0; the band 700..1000 is -12.5 %
    # .. +25 % around it (the formula runs a few % off the reduced model at Q = 40, and
    # the full model's interfaces add their own delay)
    from hgchan.physics.periods import strong_coupling_period

    scene = load_scene("paper-send-signal-full")
    trace = channel_for(scene).transmit(StrainSchedule.constant(0.0, 2500.0))
    deswell = trace.events.select("deswell", gel=0)
    formula = strong_coupling_period(0.0, A=scene.A, B=scene.B, Y_star=scene.Y_star,
                                     Phi_inf=scene.Phi_inf, m=scene.m, weighting="storage",
                                     kappa1=scene.kappa1, kappa2=scene.kappa2,
                                     rate_law=scene.rate_law, ell=scene.ell)
    assert formula == pytest.approx(800.0)
    # each ~800-tau cycle of the storing gap ends in a burst: gel 1 deswells twice, 44 tau
    # apart (converged: 815.5 and 43.8 tau on 48, 96 and 192 cells with either face value;
    # the upwinded species flux missed the burst on the default 24 cells). The period is
    # the recurrence of the long cycle: the deswells that end a quiescent phase
    starts = deswell[1:][np.diff(deswell) > 0.5 * formula]
    periods = np.diff(starts)
    assert periods.size >= 1
    assert np.all((0.875 < periods / formula) & (periods / formula < 1.25)), periods


def test_prr_decodes_through_the_full_model_with_a_short_gap():
    tx = send("PRR", load_scene("short-gap-full"),
              load_protocol("paper-ternary", {"dtau": 500.0}), decoder="calibrated")
    assert tx.decoded_text == "PRR"
    assert tx.trace.model == "full"


def test_py_pde_evolution_rate_is_the_kernels_rate(rng):
    # TwoGelPDE (py-pde's PDEBase, what benchmarks/full_channel.py's scipy baseline
    # integrates) must give the kernel's rate on py-pde's (4, 3n) data layout: the same
    # numbers, moved between layouts (it once called a kernel signature that had changed)
    from hgchan.channel import _pde_model as pm

    n = 10
    scene = load_scene("short-gap-full").replace(advection=True)
    ch = FullChannel(scene, cells=n)
    p = ch.parameters(0.2)
    y = ch.initial_state(0.2)
    y[:9 * n] *= rng.uniform(0.8, 1.2, 9 * n)
    for modes in ((0, 0), (1, 0), (2, 1)):
        state = pm.make_state(pm.make_grid(n), y, np.array(modes), p)
        rate = pm.TwoGelPDE(()).evolution_rate(state).data
        want = np.empty_like(y)
        fk.rate(y, p, np.array(modes, dtype=np.int64), want)
        got = np.concatenate([rate[:3].T.ravel(), rate[3, [pm.AUX_A1, pm.AUX_A2]]])
        assert np.array_equal(got, want)
        assert not np.any(rate[3, 2:])  # modes and parameters do not evolve


# --- the interface velocity (Stefan condition) ---------------------------------------------
#
# Polymer never crosses a gel-water interface. For gel 1 on [0, a1] with polymer flux
# J = -(1/Da) dPhi/dx and Phi(a1) = Phi_eq:
#     0 = d/dt int_0^a1 Phi dx = int_0^a1 dPhi/dt dx + Phi_eq da1/dt
#       = (1/Da) dPhi/dx|a1 + Phi_eq da1/dt,   so   da1/dt = -(1/Da) dPhi/dx|a1 / Phi_eq,
# and for gel 2 on [ell - a2, ell] (its interface moves the other way):
#     da2/dt = +(1/Da) dPhi/dx|(ell - a2) / Phi_eq.
# The divisor is the interface value Phi_eq. The tests below set a polymer profile,
# compute fk.velocities and compare with these closed forms: exactly for a linear profile
# on a coarse grid (the cell average of a linear function is its centre value, so any
# consistent one-sided difference is exact), and under refinement for smooth profiles.

def stefan_state(n, phi1, phi2, *, modes, averages=False, a1=0.9, a2=0.8, E=0.2):
    """``(p, y, Phi_eq1, Phi_eq2, x2)`` with gel 1 holding ``phi1(x)`` and gel 2
    ``phi2(x)``: each cell's polymer is the profile's integral over it (``averages``:
    ``phi1``/``phi2`` are then antiderivatives) or its value at the centre times the width."""
    scene = load_scene("short-gap-full")
    p = FullChannel(scene, cells=8).parameters(E)
    p[fk.F_N] = n
    eq1 = (1.0, p[fk.F_PHIINF])[modes[0]]
    eq2 = (p[fk.F_PHI2LO], p[fk.F_PHI2HI])[modes[1]]
    x2 = scene.ell - a2
    y = np.full(9 * n + 2, 0.1)  # species: irrelevant to the velocities in modes 0/1
    y[9 * n], y[9 * n + 1] = a1, a2
    for cells, edges, f in ((range(n), np.linspace(0.0, a1, n + 1), phi1),
                            (range(2 * n, 3 * n), np.linspace(x2, scene.ell, n + 1), phi2)):
        lo, hi = edges[:-1], edges[1:]
        amount = f(hi) - f(lo) if averages else f(0.5 * (lo + hi)) * (hi - lo)
        y[[3 * k + 2 for k in cells]] = amount
    return p, y, eq1, eq2, x2


@pytest.mark.parametrize("modes", [(0, 0), (1, 1), (1, 0), (0, 1)])
@pytest.mark.parametrize("n", [2, 8])
def test_interface_velocity_of_a_linear_profile_is_the_stefan_condition(modes, n):
    # Phi = Phi_eq + g (x - interface), so dPhi/dx = g at the interface: gel 1 deswelling
    # (mode 1, Phi_eq = 1.5, interior down to 1.05) or swelling (mode 0, Phi_eq = 1,
    # interior up to 1.45), gel 2 likewise
    a1, a2 = 0.9, 0.8
    g1, g2 = (-0.5, 0.5)[modes[0]], (0.4, -0.3)[modes[1]]
    p, _, eq1, eq2, x2 = stefan_state(n, lambda x: 0 * x, lambda x: 0 * x, modes=modes)
    p, y, eq1, eq2, x2 = stefan_state(
        n, lambda x: eq1 + g1 * (x - a1), lambda x: eq2 + g2 * (x - x2), modes=modes)
    v1, v2 = fk.velocities(y, p, np.array(modes, dtype=np.int64))
    D = p[fk.F_DG]
    assert D == pytest.approx(10.0)  # 1/Da, Da = 0.1 on short-gap-full
    assert v1 == pytest.approx(-D * g1 / eq1, rel=1e-12)
    assert v2 == pytest.approx(D * g2 / eq2, rel=1e-12)
    # the same profile divided by the nearest cell's Phi (the escaped bug) is far off on
    # this grid: that cell holds Phi_eq - g h/2, 2-11 % away from Phi_eq
    near = eq1 - g1 * a1 / (2 * n)
    assert abs(near / eq1 - 1) > 0.01


def _smooth(eq1, eq2, a1, x2):
    """Smooth profiles (value, antiderivative, slope at the interface), curved at it."""
    c = math.sin(0.3)
    phi1 = (lambda x: eq1 + 0.4 * (np.sin(2 * (x - a1) + 0.3) - c),
            lambda x: eq1 * x - 0.2 * np.cos(2 * (x - a1) + 0.3) - 0.4 * c * x,
            0.8 * math.cos(0.3))
    phi2 = (lambda x: eq2 + 0.3 * (np.exp(x - x2) - 1.0),
            lambda x: eq2 * x + 0.3 * (np.exp(x - x2) - x), 0.3)
    return phi1, phi2


def _velocity_errors(modes, averages, grids=(8, 16, 32, 64)):
    a1, a2 = 0.9, 0.8
    out = []
    for n in grids:
        p, _, eq1, eq2, x2 = stefan_state(n, lambda x: 0 * x, lambda x: 0 * x, modes=modes)
        phi1, phi2 = _smooth(eq1, eq2, a1, x2)
        k = 1 if averages else 0
        p, y, eq1, eq2, x2 = stefan_state(n, phi1[k], phi2[k], modes=modes,
                                          averages=averages, a1=a1, a2=a2)
        v1, v2 = fk.velocities(y, p, np.array(modes, dtype=np.int64))
        D = p[fk.F_DG]
        out.append((abs(v1 + D * phi1[2] / eq1), abs(v2 - D * phi2[2] / eq2)))
    return np.array(out)


@pytest.mark.parametrize("modes", [(0, 0), (1, 1)])
def test_interface_velocity_converges_at_second_order_from_cell_averages(modes):
    # the closed form -D Phi'(a)/Phi_eq with the profile's exact cell averages in the cells
    # (what U_k/dx_k is): the stencil (6 f0 - 7 f1 + f2)/(2h) is exact for quadratics
    # through cell averages (worked out by integrating a + b x + c x^2 over [0, h] and
    # [h, 2h]), so the error is O(h^2). The centre-value stencil it replaced,
    # (8 f0 - 9 f1 + f2)/(3h), was first order here (measured 1.1-1.0 over 8..64 cells),
    # and dividing by the nearest cell's Phi instead of Phi_eq is first order too
    err = _velocity_errors(modes, averages=True)
    order = np.log2(err[:-1] / err[1:])
    assert np.all(order > 1.8) and np.all(order < 2.4), order
    # on 64 cells within 3e-4 of the velocity scale D = 1/Da = 10 (measured 1.0e-3, 4.6e-5)
    assert np.all(err[-1] < 3e-4 * 10.0), err[-1]


def deswelling_states(grids=(16, 32, 64, 128), t_end=0.3, species=False):
    """The state at t_end on each grid: no reaction, gel 1 deswelling (mode 1, Phi_eq =
    Phi_inf = 2) from the smooth profile Phi = 1 + (x/a)^2 on a = 0.75 (Phi(a) = 2 at the
    interface, polymer a (1 + 1/3) = 1), each cell holding its exact average; with
    ``species`` also X = 1 + 2 (x/a)^2 in gel 1."""
    scene = Scene(Y_star=1e4, Phi_inf=2.0, Da=1.0, **FULL)
    out = []
    for n in grids:
        ch = FullChannel(scene, cells=n)
        p = ch.parameters(0.0)
        p[fk.F_K1] = p[fk.F_K2] = 0.0
        y0 = ch.initial_state(0.0)
        a = 0.75
        e = np.linspace(0.0, a, n + 1)
        y0[2:3 * n:3] = np.diff(e) + np.diff(e ** 3) / (3 * a * a)
        if species:
            y0[0:3 * n:3] = np.diff(e) + 2 * np.diff(e ** 3) / (3 * a * a)
        y0[9 * n] = a
        y = run_kernel(ch, y0, p, t_end, modes0=(1, 0), rtol=1e-10, atol=1e-13)
        assert np.sum(y[2:3 * n:3]) == pytest.approx(1.0, rel=1e-12)  # polymer kept
        out.append((n, y))
    return out


def deswelling_positions(grids=(16, 32, 64, 128), t_end=0.3):
    """Gel 1's interface a(t_end) on each grid (:func:`deswelling_states`)."""
    return np.array([float(y[9 * n]) for n, y in deswelling_states(grids, t_end)])


def test_interface_position_converges_under_refinement():
    # no closed form for this nonlinear moving-boundary problem: the positions must
    # converge (each halving of the cells shrinks the change by at least 1.5, order
    # > 0.58) and settle to 2e-4 (the order itself: the next test)
    a = deswelling_positions()
    d = np.abs(np.diff(a))
    assert np.all(d[1:] < d[:-1] / 1.5), (a, d)
    assert d[-1] < 2e-4
    assert 0.5 < a[-1] < 0.75  # deswelling: the gel shrinks from 0.75 towards 1/2


def test_interface_position_converges_at_second_order():
    # the polymer's grid-motion flux with the face average (it was upwinded: first order,
    # 0.79 and 0.90 over 16..128 cells, Dec 2026); a first-order face value anywhere in the
    # polymer's fluxes brings the order back under 1.7
    a = deswelling_positions()
    d = np.abs(np.diff(a))
    order = np.log2(d[:-1] / d[1:])
    assert np.all(order > 1.7), order


def test_species_in_a_moving_gel_converge_at_second_order():
    # the deswelling set-up above with X = 1 + 2 (x/a)^2 in gel 1 (exact cell averages), no
    # reaction: the amount of X left in gel 1 at tau 0.3 must converge at second order.
    # With the species' grid-motion flux upwinded it converged at 0.61, 0.83 (found by an
    # independent review, Dec 2026); with the face average at 1.98, 1.99
    amounts = [float(np.sum(y[0:3 * n:3])) for n, y in deswelling_states(species=True)]
    d = np.abs(np.diff(amounts))
    order = np.log2(d[:-1] / d[1:])
    assert np.all(order > 1.7), (amounts, order)


# --- hard cases ------------------------------------------------------------------------------

@pytest.mark.parametrize("changes,E,cells", [
    (dict(Phi_inf=3.0), 0.0, 12), (dict(), 0.9, 12), (dict(B=50.0), 0.2, 12),
    (dict(delta=0.01), 0.2, 12), (dict(), 0.2, 8), (dict(), 0.2, 48),
])
def test_hard_cases_stay_finite_and_conserve_polymer(changes, E, cells):
    scene = load_scene("short-gap-full").replace(**changes)
    trace = FullChannel(scene, cells=cells, snapshot_dt=10.0).transmit(
        StrainSchedule.constant(E, 150.0))
    assert np.all(np.isfinite(trace.Y)) and trace.Y.min() > -1e-6
    snaps = trace.extra["snapshots"]
    assert np.allclose(snaps[:, 2:3 * cells:3].sum(axis=1), 1.0, rtol=1e-10)
    assert np.allclose(snaps[:, 6 * cells + 2:9 * cells:3].sum(axis=1) * (1 - E), 1.0,
                       rtol=1e-10)
    assert trace.stats["steps"] < 100_000


def test_advection_term_is_the_papers_q_dc_dx():
    # paper eq. (solute): dc/dt + q dc/dx = ..., q = (D/Phi) dPhi/dx with D = 1/Da in the
    # gels. On linear profiles of Phi and c in gel 1 the kernel's centred q and upwinded
    # gradient are exact, so advection on minus off is -dx q dc/dx in each inner cell,
    # with q and dc/dx computed here from the profiles (velocities held at 0).
    n = 12
    scene = load_scene("short-gap-full").replace(Da=0.5)
    ch = FullChannel(scene.replace(advection=True), cells=n)
    y = ch.initial_state(0.2)
    a1 = y[9 * n]
    dx = a1 / n
    x = (np.arange(n) + 0.5) * dx
    phi = 1.0 + 0.3 * x / a1             # dPhi/dx = 0.3 / a1
    X, Y = 2.0 - 0.7 * x, 1.0 + 1.1 * x  # dX/dx = -0.7, dY/dx = 1.1
    y[0:3 * n:3], y[1:3 * n:3], y[2:3 * n:3] = X * dx, Y * dx, phi * dx
    modes = np.zeros(2, np.int64)
    out = {}
    for adv in (0.0, 1.0):
        p = ch.parameters(0.2)
        p[fk.F_ADVECT] = adv
        out[adv] = np.zeros_like(y)
        fk.rhs_v(y, p, modes, 0.0, 0.0, out[adv])
    q = (1.0 / scene.Da) * (0.3 / a1) / phi
    inner = slice(1, n - 1)  # the wall and the interface cells use mirrored / Phi_eq values
    dX = (out[1.0] - out[0.0])[0:3 * n:3][inner]
    dY = (out[1.0] - out[0.0])[1:3 * n:3][inner]
    assert np.allclose(dX, -dx * q[inner] * -0.7, rtol=1e-10, atol=0)
    assert np.allclose(dY, -dx * q[inner] * 1.1, rtol=1e-10, atol=0)
    # advection moves species, never polymer, and nothing outside the gels
    assert np.array_equal(out[1.0][2::3], out[0.0][2::3])
    assert np.array_equal(out[1.0][3 * n:6 * n], out[0.0][3 * n:6 * n])


def test_advection_changes_the_period_by_a_resolved_amount_and_keeps_polymer():
    # the interstitial flux changes the period by only ~3e-6 (the paper calls the term
    # "less important than others"): resolve it. The effect at rtol 1e-6 agrees with the
    # one at rtol 1e-8 to 10 % (tolerance noise well below the effect; at rtol 1e-5 the
    # period's own error, 7e-7 of it, is a fifth of the effect) and keeps its sign
    # and size (within 35 %) on the 24-cell grid, so a sign error in the term
    # (test_advection_term_is_the_papers_q_dc_dx) is not lost in noise here either.
    scene = load_scene("short-gap-full")

    def effect(cells, rtol):
        T = {}
        for adv in (False, True):
            tr = FullChannel(scene.replace(advection=adv), cells=cells, rtol=rtol,
                             atol=rtol * 1e-3, snapshot_dt=10.0).transmit(
                StrainSchedule.constant(0.2, 400.0))
            snaps = tr.extra["snapshots"]
            assert np.allclose(snaps[:, 2:3 * cells:3].sum(axis=1), 1.0, rtol=1e-10)
            c = find_upward_crossings(tr.t, tr.receiver_width)
            T[adv] = float(np.mean(np.diff(c[c > 150.0])))
        return T[True] / T[False] - 1

    loose, tight, fine = effect(12, 1e-6), effect(12, 1e-8), effect(24, 1e-8)
    assert 1e-7 < abs(tight) < 1e-3
    assert abs(loose - tight) < 0.1 * abs(tight)
    assert np.sign(fine) == np.sign(tight) and abs(fine / tight - 1) < 0.35


def test_engine_picks_the_cheapest_model():
    assert channel_for(Scene()).name == "reduced"
    assert channel_for(Scene(water="quasi-static-storage")).name == "reduced"
    assert channel_for(Scene(**FULL)).name == "full"
    assert channel_for(Scene(swelling="lumped")).name == "reduced"
    with pytest.raises(InputError, match="no channel model"):
        channel_for(Scene(catalyst_in_water=True))
    with pytest.raises(InputError, match="model"):
        channel_for(Scene(), model="full")


def test_reduced_scenes_do_not_import_py_pde():
    import subprocess
    import sys

    code = ("import sys\nfrom hgchan.link import send\nfrom hgchan.scenes import load_scene\n"
            "from hgchan.protocols import load_protocol\n"
            "send('P', load_scene(), load_protocol('paper-ternary'))\n"
            "print('pde' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "False"


def test_ctrl_c_stops_a_long_run_and_says_how_far_it_got():
    from hgchan.channel.full import Interrupted

    def stop_after_100(t, t_end):
        if t >= 100.0:
            raise KeyboardInterrupt

    ch = FullChannel(load_scene("short-gap-full"), cells=8, chunk=50.0,
                     progress=stop_after_100)
    with pytest.raises(Interrupted, match=r"interrupted \(SIGINT\) at tau = 100 of 1000"):
        ch.transmit(StrainSchedule.constant(0.0, 1000.0))


_NOISY_FIXED_POINT = dict(B=1.5, Y_star=1e4, Phi_inf=1.0, X0=1.0, Y0=1.5, ell=4.0, Da=0.1,
                          delta=2.5, **FULL)


def _noise_variance_ratio(duration):
    """Variance of the gel-averaged Y at sigma = 0.04 over that at 0.02 (seed 1), after
    the first quarter of the run. A stable fixed point (B = 1.5 < 1 + A^2), no switching:
    linear noise predicts the ratio (0.04/0.02)^2 = 4."""
    base = Scene(**_NOISY_FIXED_POINT)
    variances = []
    for sigma in (0.02, 0.04):
        tr = FullChannel(base.replace(chemical_noise=sigma, seed=1), cells=8).transmit(
            StrainSchedule.constant(0.0, duration))
        grid = np.arange(duration / 4, duration, 0.5)
        variances.append(np.var(np.interp(grid, tr.t, tr.Y[:, 0])))
    return variances[1] / variances[0]


@pytest.mark.slow
def test_chemical_noise_on_the_full_model_scales_with_sigma_squared():
    # 300 tau of samples: ~75 correlation times (the fixed point's decay rate is
    # (1 + A^2 - B)/2 = 0.25, so ~4 tau): each variance to ~16 %, the ratio to ~25 %
    assert 2.8 < _noise_variance_ratio(400.0) < 5.5


@pytest.mark.slow  # ~11 s
def test_chemical_noise_on_the_full_model_grows_with_sigma():
    # the default-run variant (~20 s instead of ~90 s): 75 tau of samples, ~19
    # correlation times, so each variance is known to sqrt(2/19) ~ 32 % and the log of
    # the ratio to ~0.45; the band is 4 e^(+-0.98), about 2.2 standard deviations (the
    # run is seeded: the outcome is fixed, the band says the check is not vacuous)
    assert 1.5 < _noise_variance_ratio(100.0) < 10.7


def test_chemical_noise_on_the_full_model_is_seeded():
    base = Scene(**_NOISY_FIXED_POINT)
    run = lambda seed: FullChannel(base.replace(chemical_noise=0.02, seed=seed),
                                   cells=8).transmit(StrainSchedule.constant(0.0, 30.0))
    a, b, c = run(3), run(3), run(4)
    assert np.array_equal(a.Y, b.Y) and not np.array_equal(a.Y, c.Y)


def test_catalyst_in_the_water_restores_the_papers_period_scale(reference_period):
    # with the whole container reacting the gap no longer dilutes the gels' production:
    # periods ~ 63-66 tau at the paper's groups (against ~830 without), but the sender
    # modulates them by only ~2 % per level, so only the calibrated decoder reads PRR
    scene = load_scene("paper-send-signal-full").replace(catalyst_in_water=True)
    tx = send("PRR", scene, load_protocol("paper-ternary"), decoder="calibrated", cells=12)
    assert tx.decoded_text == "PRR"
    periods = tx.window_periods.periods
    # source of the band: the whole container reacting at (about) unit rate is a plain
    # Brusselator; its period at rate 1 (reference integration, Q = 0, Phi_inf = 1: no
    # response) is 67.34; the band 60..70 is -11 % .. +4 % around it
    T_plain = reference_period(0.0, Q=0.0, Phi_inf=1.0)
    assert T_plain == pytest.approx(67.34, abs=0.01)
    assert np.all((periods > 0.891 * T_plain) & (periods < 1.0395 * T_plain))
    learned = tx.decoded.reference_periods
    assert 0.01 < learned[0] / learned[1] - 1 < 0.05


def test_species_balance_over_a_reacting_run_with_switches_and_strain_steps():
    # d/dtau (sum of the cell amounts of X, Y) = sum_k dx_k kappa_i Phi_k R_c(c_k): transport
    # (diffusion, grid motion, interfaces) only moves species between cells and the walls
    # pass none. The reaction source is rebuilt here from each snapshot's cells and
    # integrated over time (Simpson, 0.05 tau); B = 3 (a smooth oscillation, no spikes
    # narrower than the snapshots) with Y* = 4 inside its Y range, so both gels switch,
    # and two strain steps. Advection is off: the paper's term q dc/dx is in advective,
    # not conservative, form and changes the totals by ~1e-3 of the turnover.
    from scipy.integrate import simpson

    n = 12
    scene = load_scene("short-gap-full").replace(B=3.0, Y_star=4.0, advection=False)
    schedule = StrainSchedule(np.array([0.0, 50.0, 100.0, 150.0]), np.array([0.0, 0.4, 0.2]),
                              np.array([0, 2, 1]))
    tr = FullChannel(scene, cells=n, snapshot_dt=0.05).transmit(schedule)
    ev = tr.events
    assert np.sum(ev.kind == "strain") == 2
    for gel in (0, 1):
        assert np.sum((ev.gel == gel) & (ev.kind == "deswell")) >= 5
    S, ts = tr.extra["snapshots"], tr.extra["snapshot_t"]
    a1, a2 = S[:, 9 * n], S[:, 9 * n + 1]
    dx = np.repeat(np.column_stack([a1, scene.ell - a1 - a2, a2]) / n, n, axis=1)
    MX, MY, U = S[:, 0:9 * n:3], S[:, 1:9 * n:3], S[:, 2:9 * n:3]
    X, Y, phi = MX / dx, MY / dx, U / dx
    kappa = np.repeat([scene.kappa1, 0.0, scene.kappa2], n)  # no reaction in the water
    rate = kappa * phi  # the linear rate law
    RX = scene.A + X * X * Y - (1 + scene.B) * X
    RY = scene.B * X - X * X * Y
    for M, R in ((MX, RX), (MY, RY)):
        source = (dx * rate * R).sum(axis=1)
        turnover = simpson(np.abs(source), x=ts)
        change = M[-1].sum() - M[0].sum()
        assert abs(simpson(source, x=ts) - change) < 1e-4 * turnover
    # polymer exact: 1 in gel 1, 1/(1-E) in gel 2, at every snapshot
    E = schedule.strain_at(ts)
    assert np.max(np.abs(U[:, :n].sum(axis=1) - 1)) < 1e-12
    assert np.max(np.abs(U[:, 2 * n:].sum(axis=1) * (1 - E) - 1)) < 1e-12


# ---------------------------------------------------------------- the noisy record's spacing
#: a noisy run that switches at once: gel 1 starts near its threshold (X0 = 1, Y0 = 4 on
#: short-gap-full: the deswell at 0.44 tau), 1 tau at 8 cells, ~4e3 steps
_SWITCHING = dict(X0=1.0, Y0=4.0, chemical_noise=0.01, seed=1)


def _level_crossing(t, w, level):
    """The first downward crossing of ``level`` by the linear interpolant of ``(t, w)``."""
    k = int(np.flatnonzero((w[:-1] > level) & (w[1:] <= level))[0])
    return t[k] + (w[k] - level) / (w[k] - w[k + 1]) * (t[k + 1] - t[k])


@pytest.fixture(scope="module")
def noisy_records():
    """One noisy run recorded twice: as the model keeps it (a row per NOISY_SPACING) and
    at every step (the spacing set to 0). The recording does not feed back into the
    integration, so the two runs take the same steps."""
    scene = load_scene("short-gap-full").replace(**_SWITCHING)
    kept = FullChannel(scene, cells=8).transmit(StrainSchedule.constant(0.0, 1.0))
    every = FullChannel(scene, cells=8, record_spacing=0.0)
    return kept, every.transmit(StrainSchedule.constant(0.0, 1.0))


def test_a_noisy_run_keeps_one_row_per_spacing_and_every_event_row(noisy_records):
    """The kept record against an independent selection from the full one: the first row
    in each bin of width NOISY_SPACING, every row at an event time, and the last row; the
    kept rows are the full record's rows themselves (the same values), and the events are
    the same."""
    from hgchan.channel.full import NOISY_SPACING

    kept, every = noisy_records
    assert every.stats["steps"] == kept.stats["steps"] > 2000  # the same run
    assert np.array_equal(kept.events.t, every.events.t) and len(kept.events) >= 2
    t = every.t
    bins = np.floor(t / NOISY_SPACING)
    select = np.r_[True, bins[1:] != bins[:-1]] | np.isin(t, every.events.t)
    select[-1] = True
    assert np.array_equal(kept.t, t[select])
    assert np.array_equal(kept.width, every.width[select])
    assert np.array_equal(kept.Y, every.Y[select])
    # the spacing: at most one ordinary row per bin, none further apart than a bin and a step
    assert kept.t.size <= 1.0 / NOISY_SPACING + 1 + len(kept.events) + 1
    assert np.diff(kept.t).max() <= NOISY_SPACING + np.diff(t).max()
    assert kept.stats["rows"] == kept.t.size and kept.stats["rows_computed"] == t.size


def test_the_kept_record_moves_a_width_crossing_by_its_interpolation_error(noisy_records):
    """Gel 1's width crossing the midpoint between its swollen and deswollen widths, ~0.015
    tau after its deswell, on both records. On the kept record the crossing lies between
    two kept rows [t_a, t_b] (the same bracket as the full record's: the width falls
    monotonically there), so it moves by at most t_b - t_a <= NOISY_SPACING + h, and by
    at most the chord's error over the bracket divided by the slowest slope there, both
    taken from the full record (module docstring of hgchan.channel.full). Measured while
    writing: 5.2e-4 tau, in the drain's sqrt(tau - tau_s) layer, where the chord errs
    most; the periods of noisy runs spread by tau, not 1e-3 tau (the module docstring)."""
    from hgchan.channel.full import NOISY_SPACING

    kept, every = noisy_records
    level = 0.5 * (1.0 + 1.0 / 1.5)  # Phi_inf = 1.5: the deswollen width is 1/1.5
    t_kept = _level_crossing(kept.t, kept.width[:, 0], level)
    t_full = _level_crossing(every.t, every.width[:, 0], level)
    b = int(np.searchsorted(kept.t, t_kept))
    t_a, t_b = kept.t[b - 1], kept.t[b]
    assert t_a <= t_full <= t_b and t_b - t_a <= NOISY_SPACING + np.diff(every.t).max()
    inside = (every.t >= t_a) & (every.t <= t_b)
    tf, wf = every.t[inside], every.width[inside, 0]
    chord = np.interp(tf, kept.t, kept.width[:, 0])
    slope = np.abs(np.diff(wf) / np.diff(tf)).min()
    bound = np.abs(wf - chord).max() / slope
    assert 0 < abs(t_kept - t_full) <= bound, (t_kept - t_full, bound)
    assert abs(t_kept - t_full) < 2e-3


def test_the_estimate_bounds_the_rows_of_a_noisy_run(noisy_records):
    """hgchan.budget's rows per tau of a noisy full-model run (1 / NOISY_SPACING and the
    events' allowance) against the rows kept: above them, and not far (within 10 %: the
    bins are all filled at ~3e3 steps per tau). The full record would have been ~30x."""
    from hgchan import budget
    from hgchan.channel.full import NOISY_SPACING

    kept, every = noisy_records
    per_tau = budget.full_rows_per_tau(kept.stats["rtol"], 2, NOISY_SPACING)
    estimate = budget.record_bytes(1.0, kept.stats["rtol"], fk.N_SUMMARY, per_tau=per_tau)[0]
    rows = estimate / (budget.COPIES * 8 * (fk.N_SUMMARY + 6))
    assert kept.t.size <= rows <= 1.1 * kept.t.size, (kept.t.size, rows)
    assert every.t.size > 20 * rows


def test_a_long_noisy_run_says_its_cost_before_it_starts_and_a_short_one_does_not(
        capsys, monkeypatch):
    """check_full_run's status line: PRR's 2250 tau on paper-send-signal-full at 24 cells
    with noise 0.01 are ~8e6 steps (20 sigma^(1/4) cells^2 / Da = 3.6e3 per tau; measured
    2.7e3 per tau in its first 5 tau), above ANNOUNCE_AFTER: one line with the steps and a
    time; 1 tau of the same is silent, and so is a quiet run of any length."""
    from hgchan.channel import full
    from hgchan.channel.full import check_full_run

    monkeypatch.setattr(full, "_announced", set())
    noisy = FullChannel(load_scene("paper-send-signal-full").replace(chemical_noise=0.01))
    check_full_run(noisy, 2250.0, fk.N_SUMMARY, gels=2)
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "8.2e+06 steps" in err and "3.6e+03 per tau" in err, err
    assert "of CPU" in err and "a row every 0.01 tau" in err, err
    check_full_run(noisy, 1.0, fk.N_SUMMARY, gels=2)
    check_full_run(noisy, 2250.0, fk.N_SUMMARY, gels=2)  # said once per process
    quiet = FullChannel(load_scene("paper-send-signal-full"))
    check_full_run(quiet, 2250.0, fk.N_SUMMARY, gels=2)
    assert capsys.readouterr().err == ""


def test_the_kept_rows_do_not_depend_on_the_chunking(rng):
    """ChunkedRun's spaced record (min_spacing) from rows handed over in chunks of 1, 7
    and all at once: the same rows, and those of the selection written out here (the
    first row in each bin, the rows at an event or a strain step, the last row)."""
    from hgchan.channel.integrator import ChunkedRun

    t = np.cumsum(rng.exponential(0.003, 2000))
    rows = np.column_stack([t, rng.random(t.size)])
    events = t[[50, 51, 700, 1999 - 3]]
    steps = np.array([0.0, t[900], t[-1]])  # a strain step at row 900
    bins = np.floor(t / 0.01)
    expected = (np.r_[True, bins[1:] != bins[:-1]] | np.isin(t, events)
                | np.isin(t, steps))
    expected[-1] = True
    kept = []
    for size in (1, 7, t.size):
        run = ChunkedRun(None, np.zeros(2), np.zeros(1), np.zeros(2, dtype=np.int64), (),
                         (steps, np.zeros(2), np.zeros(2), np.zeros(2)), rec_width=2,
                         h0=1e-3, rtol=1e-5, atol=1e-8, min_spacing=0.01)
        for k in range(0, t.size, size):
            chunk = slice(k, k + size)
            run._store(rows[chunk], events[np.isin(events, t[chunk])])
        kept.append(run.trace_rows())
    for rec in kept:
        assert np.array_equal(rec, rows[expected])
    assert 0.9 * t[-1] / 0.01 < expected.sum() < t[-1] / 0.01 + 8


def _mid_crossings(t, w, level, upward):
    """Every crossing of ``level`` by the linear interpolant of ``(t, w)`` (up or down)."""
    s = (w - level) if upward else (level - w)
    k = np.flatnonzero((s[:-1] < 0) & (s[1:] >= 0))
    return t[k] + (level - w[k]) / (w[k + 1] - w[k]) * (t[k + 1] - t[k])


@pytest.mark.slow  # ~1 min of CPU: 1.4e6 steps, every one recorded
def test_the_kept_record_moves_a_noisy_period_far_less_than_the_noise_does():
    """Two cycles of short-gap-full (X0 = 1, Y0 = 4, 8 cells) with noise 0.01, seed 1, 300
    tau: the period between the width's two upward midpoint crossings (reswells) on every
    step and on the rows the spacing keeps (picked from it, as the fast test shows the
    run keeps them), against the same period of the quiet run. Measured while writing:
    records 7.6e-5 tau apart, the noise moves the period by 1.0 tau (135.46 against
    134.46; seed 2: 133.82). Bound: the shift is below 1 % of the noise's."""
    from hgchan.channel.full import NOISY_SPACING

    scene = load_scene("short-gap-full").replace(X0=1.0, Y0=4.0)
    level = 0.5 * (1.0 + 1.0 / 1.5)

    def period(t, w):
        up = _mid_crossings(t, w, level, upward=True)
        assert up.size == 2, up
        return up[1] - up[0]

    quiet = FullChannel(scene, cells=8).transmit(StrainSchedule.constant(0.0, 300.0))
    every = FullChannel(scene.replace(chemical_noise=0.01, seed=1), cells=8,
                        record_spacing=0.0).transmit(StrainSchedule.constant(0.0, 300.0))
    bins = np.floor(every.t / NOISY_SPACING)
    kept = np.r_[True, bins[1:] != bins[:-1]] | np.isin(every.t, every.events.t)
    kept[-1] = True
    T_quiet = period(quiet.t, quiet.width[:, 0])
    T_every = period(every.t, every.width[:, 0])
    T_kept = period(every.t[kept], every.width[kept, 0])
    assert kept.sum() < every.t.size / 20
    assert abs(T_kept - T_every) < 0.01 * abs(T_every - T_quiet), (T_kept, T_every, T_quiet)
    assert abs(T_kept - T_every) <= 2 * (NOISY_SPACING + np.diff(every.t).max())
