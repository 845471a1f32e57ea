"""Reduced channel: Jacobian, events, periods, decoding and hard cases.

The reference values come from closed forms (fixed point, Hopf point, single-oscillator
period), from the supplement's printed Jacobian, from convergence under tolerance
refinement and from the physics of the switch (Y at each event equals Y*).
"""

import math

import numpy as np
import pytest

from hgchan.channel import _reduced_kernel as k
from hgchan.channel import channel_for
from hgchan.channel.reduced import ReducedChannel
from hgchan.errors import InputError, NumericalError
from hgchan.link import send
from hgchan.physics import single_oscillator_period, strong_coupling_period
from hgchan.protocols import load_protocol
from hgchan.receiver import find_upward_crossings
from hgchan.scenes import Scene, load_scene
from hgchan.transmitter import StrainSchedule


def steady_period(scene, E=0.0, periods=12, gel=0, **opts):
    T0 = single_oscillator_period(scene.A, scene.B)
    dur = periods * T0
    trace = channel_for(scene, **opts).transmit(StrainSchedule.constant(E, dur))
    c = find_upward_crossings(trace.t, trace.Y[:, gel])
    c = c[c > dur / 3]
    return float(np.median(np.diff(c))), trace


# --- right-hand side and Jacobian -------------------------------------------------------

def _jac(scene, y, m1=0, m2=0, E=0.0):
    p = ReducedChannel(scene).parameters(E)
    J = np.empty((4, 4))
    k.jac_pure(np.asarray(y, float), p, m1, m2, J)
    return J, p


def _rhs(p, y, m1=0, m2=0):
    out = np.empty(4)
    k.rhs_pure(np.asarray(y, float), p, m1, m2, out)
    return out


def test_jacobian_at_fixed_point_is_the_supplements():
    # constant rate law, kappa2 = k, unresponsive gels: the supplement's coupled_system
    A, B, Q, kk = 1.0, 3.0, 0.3, 5.0
    scene = Scene(A=A, B=B, Q=Q, kappa2=kk, Phi_inf=1.0, rate_law="constant", Y_star=50)
    J, p = _jac(scene, [A, B / A, A, B / A])
    printed = np.array([[B - (1 + Q), A**2, Q, 0], [-B, -(A**2 + Q), 0, Q],
                        [Q, 0, kk * (B - 1) - Q, kk * A**2], [0, Q, -kk * B, -kk * A**2 - Q]])
    assert np.allclose(J, printed, atol=1e-14)
    assert np.allclose(_rhs(p, [A, B / A, A, B / A]), 0.0, atol=1e-12)


@pytest.mark.parametrize("modes", [(0, 0), (1, 0), (0, 1), (1, 1)])
@pytest.mark.parametrize("variant", [dict(), dict(rate_law="constant", kappa2=3.0),
                                     dict(gap="exact", m=20.0)])
def test_jacobian_matches_finite_differences(modes, variant, rng):
    scene = Scene(Q=40.0, Phi_inf=1.5, **variant)
    for _ in range(3):
        y = rng.uniform(0.05, 8.0, 4)
        J, p = _jac(scene, y, *modes, E=0.3)
        fd = np.empty((4, 4))
        for j in range(4):
            h = 1e-6 * max(1.0, y[j])
            e = np.zeros(4)
            e[j] = h
            fd[:, j] = (_rhs(p, y + e, *modes) - _rhs(p, y - e, *modes)) / (2 * h)
        assert np.allclose(J, fd, rtol=1e-6, atol=1e-6)


@pytest.mark.parametrize("fac", [1e-2, 4.0, 4e3])
def test_factor_and_solve_give_the_stage_matrix_inverse(fac, rng):
    """The kernel's linear algebra solves (fac I - J) x = b, against numpy.linalg.solve: on
    the hot path's Jacobians (explicit block inverse) and on a matrix whose leading 2x2 block
    is singular, where it must fall back to the pivoting LU."""
    scene = Scene(Q=40.0, Phi_inf=1.5)
    cases = [_jac(scene, rng.uniform(0.05, 65.0, 4), 1, 0, E=0.3)[0] for _ in range(3)]
    A = np.array([[1.0, 1.0, 1.0, 0.0], [1.0, 1.0, 0.0, 1.0],
                  [1.0, 0.0, 1.0, 0.0], [0.0, 1.0, 0.0, 1.0]])
    cases.append(fac * np.eye(4) - A)  # fac I - J = A
    for i, J in enumerate(cases):
        ws = k.workspace(4)
        ws[0][:] = J
        k.factor(ws, fac)
        assert (ws[2][0] >= 0) == (i == 3)  # the LU fallback, and only there
        b = np.zeros(6)
        b[1:5] = rng.normal(size=4)
        x = b.copy()
        k.solve(ws, x, 1, fac)
        ref = np.linalg.solve(fac * np.eye(4) - J, b[1:5])
        assert np.allclose(x[1:5], ref, rtol=1e-11, atol=1e-13 * np.abs(ref).max())
        assert x[0] == 0.0 and x[5] == 0.0


@pytest.mark.parametrize("A", [1.0, 2.0])
def test_uncoupled_eigenvalues_are_two_brusselator_blocks(A):
    B = 1 + A * A  # Hopf point: each block has eigenvalues +-iA
    J, _ = _jac(Scene(A=A, B=B, Q=0.0, Phi_inf=1.0, Y_star=50), [A, B / A, A, B / A])
    ev = np.linalg.eigvals(J)
    assert np.allclose(ev.real, 0.0, atol=1e-12)
    assert np.allclose(np.sort(ev.imag), [-A, -A, A, A])


# --- single-oscillator and strong-coupling periods --------------------------------------

@pytest.mark.parametrize("A", [1.0, 2.0])
def test_single_oscillator_period_approaches_leading_order(A):
    # (1+B)^2/(4A^2) is leading order in 1/B; measured here the relative excess is
    # c/B with c ~ 0.7-0.9, so bound B * excess in (0, 1.2) and ask that it shrink with B
    excess = []
    for B in (30.0, 50.0, 100.0):
        scene = Scene(A=A, B=B, Q=0.0, Phi_inf=1.0, Y_star=5.0)
        T, _ = steady_period(scene, rtol=1e-7, atol=1e-10)
        rel = T / single_oscillator_period(A, B) - 1
        assert 0 < rel * B < 1.2, (B, rel)
        excess.append(rel)
    assert excess[0] > excess[1] > excess[2]


def test_strong_coupling_formulas_against_simulation():
    # docs/design.md §5.5: the paper's formula is 4-8 % below the simulated period at Q = 40;
    # the volume-weighted one stays within 5 % up to E = 0.9, where the paper's fails
    scene = load_scene("paper-send-signal")
    kw = dict(A=1.0, B=15.0, Y_star=5.0, Phi_inf=1.5, m=math.inf)
    for E in (0.0, 0.5, 0.9):
        T, _ = steady_period(scene, E=E)
        paper = strong_coupling_period(E, weighting="paper", **kw) / T - 1
        volume = strong_coupling_period(E, weighting="volume", **kw) / T - 1
        assert -0.05 < volume < -0.02, (E, volume)
        if E < 0.8:
            assert -0.085 < paper < -0.04, (E, paper)
        else:
            assert paper > 0.1, (E, paper)


def test_period_converges_under_tolerance_refinement():
    scene = load_scene("paper-send-signal")
    periods = [steady_period(scene, E=0.2, rtol=r, atol=r * 1e-3)[0]
               for r in (1e-4, 1e-6, 1e-9)]
    ref = periods[-1]
    assert abs(periods[0] / ref - 1) < 1e-3
    assert abs(periods[1] / ref - 1) < 1e-5
    assert abs(periods[1] - ref) < abs(periods[0] - ref) + 1e-12


# --- events -------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def prr_trace():
    scene = load_scene("paper-send-signal")
    proto = load_protocol("paper-ternary")
    from hgchan.transmitter import transmit

    sched = transmit(proto.encode("PRR"), proto.levels, proto.dtau)
    return channel_for(scene).transmit(sched), sched


def test_each_switch_lies_on_the_threshold(prr_trace):
    trace, _ = prr_trace
    switches = np.isin(trace.events.kind, ["deswell", "reswell"])
    assert switches.sum() > 100
    for t_ev, gel in zip(trace.events.t[switches], trace.events.gel[switches]):
        rows = np.flatnonzero(trace.t == t_ev)
        assert rows.size >= 2  # before and after the switch, same time
        assert np.allclose(trace.Y[rows, gel], 5.0, rtol=1e-9, atol=0)


def test_each_located_switch_is_on_the_crossed_side(prr_trace):
    """The event location keeps a state with 0 <= g, never one short of the threshold: Y at
    or above Y* where a gel deswells, at or below where it reswells (a merged switch of the
    other gel may be short of it by its rate times merge_tol, so only unmerged ones)."""
    trace, _ = prr_trace
    ev = trace.events
    for kind, sign in (("deswell", 1.0), ("reswell", -1.0)):
        sel = (ev.kind == kind) & ~ev.merged
        assert sel.sum() > 40
        for t_ev, gel in zip(ev.t[sel], ev.gel[sel]):
            row = np.flatnonzero(trace.t == t_ev)[0]  # the state before the switch
            assert sign * (trace.Y[row, gel] - 5.0) >= 0.0, (kind, t_ev)


@pytest.mark.slow  # ~9 s
def test_switches_late_in_a_long_run_lie_on_the_threshold_too():
    """2e5 tau (800 symbols): the event location has a tolerance on g, not on the time, so a
    switch at tau = 1e5 lies as close to Y* as one at tau = 100 -- far inside the
    integration's own error rtol Y* = 5e-5. (With a bracket tolerance of 1e-12 t they were
    up to 1e-3 off there.)"""
    from hgchan.transmitter import transmit

    scene, proto = load_scene("paper-send-signal"), load_protocol("paper-ternary")
    symbols = np.random.default_rng(3).integers(0, 3, 800)
    trace = channel_for(scene).transmit(transmit(symbols, proto.levels, proto.dtau))
    late = np.isin(trace.events.kind, ["deswell", "reswell"]) & (trace.events.t > 1e5)
    assert late.sum() > 3000
    rtol = trace.stats["rtol"]
    for t_ev, gel in zip(trace.events.t[late], trace.events.gel[late]):
        rows = np.flatnonzero(trace.t == t_ev)
        assert np.all(np.abs(trace.Y[rows, gel] - 5.0) <= 1e-2 * rtol * 5.0), t_ev


def test_switches_alternate_and_never_chatter(prr_trace):
    trace, sched = prr_trace
    for gel in (0, 1):
        mask = (trace.events.gel == gel) & np.isin(trace.events.kind, ["deswell", "reswell"])
        kinds = trace.events.kind[mask]
        assert np.all(kinds[:-1] != kinds[1:])  # deswell, reswell, deswell, ...
        assert np.min(np.diff(trace.events.t[mask])) > 1.0
    strain_steps = trace.events.select("strain")
    assert np.allclose(strain_steps, sched.switch_times[1:-1])


def test_width_jumps_exactly_at_reswell(prr_trace):
    trace, _ = prr_trace
    reswell = trace.events.select("reswell", gel=0)
    crossings = find_upward_crossings(trace.t, trace.receiver_width)
    assert np.allclose(crossings, reswell[reswell >= crossings[0] - 1e-9], atol=1e-9)


def test_synchronised_gels_switch_together():
    # at Q = 1000 both gels cross Y* within round-off; those crossings are merged
    scene = load_scene("paper-send-signal").replace(Q=1000.0)
    trace = channel_for(scene).transmit(StrainSchedule.constant(0.0, 400))
    merged = trace.events.merged
    assert merged.sum() >= 5
    for t_ev in trace.events.t[merged]:
        both = trace.events.gel[trace.events.t == t_ev]
        assert set(both.tolist()) == {0, 1}


def test_sliding_mode_is_detected_and_held():
    # constant rate law, Q = 10, Phi_inf = 3: with Y1 just below Y* and Y2 0.2 lower, the
    # swollen field pushes Y1 up (2.8 - 10*0.2 > 0) and the deswollen field pushes it back
    # (2.8 - 30*0.2 < 0): Filippov sliding on Y1 = Y*, not endless switching
    scene = Scene(B=15.0, Phi_inf=3.0, Q=10.0, rate_law="constant", Y_star=5.0)
    ch = ReducedChannel(scene, initial_state=(0.2, 5.0 - 1e-3, 0.2, 4.8))
    trace = ch.transmit(StrainSchedule.constant(0.0, 5.0))
    kinds = list(trace.events.kind)
    assert "slide-in" in kinds and "slide-out" in kinds
    t_in = trace.events.select("slide-in")[0]
    t_out = trace.events.select("slide-out")[0]
    assert t_out > t_in
    during = (trace.t > t_in) & (trace.t < t_out)
    assert during.sum() >= 2
    assert np.allclose(trace.Y[during, 0], 5.0, atol=1e-5)
    assert np.all((trace.Phi[during, 0] > 1.0) & (trace.Phi[during, 0] < 3.0))
    assert len(trace.events) < 10


# --- decoding ------------------------------------------------------------------------------

@pytest.mark.parametrize("decoder", ["formula", "formula-volume", "calibrated"])
def test_prr_decodes_at_the_papers_parameters(decoder):
    tx = send("PRR", load_scene("paper-send-signal"), load_protocol("paper-ternary"),
              decoder=decoder)
    assert tx.decoded_text == "PRR"
    assert tx.symbol_errors == 0
    assert tx.decoded.symbols.tolist() == [1, 2, 1, 2, 0, 0, 2, 0, 0]


# --- hard cases ----------------------------------------------------------------------------

@pytest.mark.parametrize("changes,E", [
    (dict(Q=0.0), 0.3), (dict(Q=1e-3), 0.3), (dict(Q=1000.0), 0.3),
    (dict(B=50.0), 0.2), (dict(Q=1000.0, B=50.0), 0.2), (dict(), 0.95),
    (dict(m=1.0, Phi_inf=3.0), 0.5),
])
def test_hard_cases_stay_finite_and_bounded(changes, E):
    scene = load_scene("paper-send-signal").replace(**changes)
    dur = 3 * single_oscillator_period(scene.A, scene.B)
    trace = channel_for(scene).transmit(StrainSchedule.constant(E, dur))
    assert np.all(np.isfinite(trace.X)) and np.all(np.isfinite(trace.Y))
    assert trace.X.min() > -1e-6 and trace.Y.min() > -1e-6
    assert trace.stats["steps"] < 200_000
    assert trace.stats["rejected"] < 0.5 * trace.stats["steps"]
    switches = np.isin(trace.events.kind, ["deswell", "reswell"])
    for gel in (0, 1):
        t_sw = trace.events.t[switches & (trace.events.gel == gel)]
        if t_sw.size > 1:
            assert np.min(np.diff(t_sw)) > 1e-3


def test_symbols_shorter_than_a_period_give_erasures_not_crashes():
    tx = send("PRR", load_scene(), load_protocol("paper-ternary", {"dtau": 30.0}))
    assert tx.warnings and "shorter than about two periods" in tx.warnings[0]
    assert len(tx.decoded.symbols) == 9
    assert "no-oscillation" in tx.window_periods.status


def test_numerical_failure_names_scene_and_time():
    scene = load_scene("paper-send-signal")
    with pytest.raises(NumericalError, match=r"scene 'paper-send-signal'.*tau = "):
        ReducedChannel(scene, max_steps=50).transmit(StrainSchedule.constant(0.0, 100.0))


def test_bad_options_are_input_errors():
    with pytest.raises(InputError, match="rtol"):
        ReducedChannel(load_scene(), rtol=2.0)
    with pytest.raises(InputError, match="initial_state"):
        ReducedChannel(load_scene(), initial_state=(1.0, -1.0, 0.0, 0.0))


def test_lumped_swelling_tends_to_instant_swelling_at_first_order_in_da():
    # dPhi/dt = (Phi_eq - Phi)/Da: the gels lag the switch by ~Da, so the period differs
    # from the instant model's by O(Da) (measured: 1.8e-3, 2.1e-4, 2.3e-5 at Da = 1, 0.1, 0.01)
    scene = load_scene("paper-send-signal")
    T0, _ = steady_period(scene, E=0.2)
    errors = []
    for Da in (1.0, 0.1, 0.01):
        T, trace = steady_period(scene.replace(swelling="lumped", Da=Da), E=0.2)
        errors.append(abs(T / T0 - 1))
        assert trace.Phi[:, 0].min() >= 1.0 - 1e-9 and trace.Phi[:, 0].max() <= 1.5 + 1e-9
    orders = np.log10(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all((orders > 0.7) & (orders < 1.3)), orders
    assert errors[-1] < 1e-4


def test_lumped_strain_step_is_undrained():
    scene = load_scene("paper-send-signal").replace(swelling="lumped", Da=5.0, Y_star=1e4)
    from hgchan.transmitter import transmit

    trace = channel_for(scene).transmit(transmit([0, 1], [0.0, 0.3], 50.0))
    t, a2 = trace.t, trace.width[:, 1]
    at_step = np.flatnonzero(t == 50.0)  # the samples before and after the switch
    assert at_step.size >= 2
    assert a2[at_step[-1]] == pytest.approx(a2[at_step[0]] / 0.7, rel=1e-9)
    assert a2[-1] == pytest.approx(1 / (0.7 * 1.3**3), rel=1e-3)


# --- chemical Langevin noise ------------------------------------------------------------

def _noisy_scene(sigma, seed=0):
    # A = 1, B = 1.5 < 1 + A^2: a stable focus at (1, 1.5); uncoupled, unresponsive gels
    return Scene(A=1.0, B=1.5, Q=0.0, Phi_inf=1.0, Y_star=1e4, X0=1.0, Y0=1.5,
                 chemical_noise=sigma, seed=seed)


def test_langevin_noise_matches_the_linear_noise_approximation():
    from scipy.linalg import solve_continuous_lyapunov

    sigma = 0.05
    trace = channel_for(_noisy_scene(sigma)).transmit(StrainSchedule.constant(0.0, 4000.0))
    keep = trace.t > 50.0
    grid = np.arange(50.0, 4000.0, 1.0)
    samples = []
    for gel in (0, 1):
        x = np.interp(grid, trace.t[keep], trace.X[keep, gel])
        y = np.interp(grid, trace.t[keep], trace.Y[keep, gel])
        samples.append(np.column_stack([x, y]))
    samples = np.concatenate(samples)
    measured = np.cov(samples.T)
    # stationary covariance of the linearised CLE: J S + S J^T + D = 0 with
    # D = sigma^2 sum_j nu_j nu_j^T a_j at the fixed point (a = A, X^2 Y, B X, X = 1, 1.5, 1.5, 1)
    J = np.array([[0.5, 1.0], [-1.5, -1.0]])
    D = sigma**2 * np.array([[5.0, -3.0], [-3.0, 3.0]])
    predicted = solve_continuous_lyapunov(J, -D)
    assert np.allclose(np.diag(measured), np.diag(predicted), rtol=0.12)
    assert measured[0, 1] == pytest.approx(predicted[0, 1], rel=0.2)
    assert np.allclose(samples.mean(axis=0), [1.0, 1.5], atol=0.02)


def test_langevin_noise_is_seeded():
    run = lambda seed: channel_for(_noisy_scene(0.05, seed)).transmit(
        StrainSchedule.constant(0.0, 50.0))
    a, b, c = run(1), run(1), run(2)
    assert np.array_equal(a.Y, b.Y)
    assert not np.array_equal(a.Y, c.Y)


def test_noise_still_decodes_prr_at_small_amplitude():
    scene = load_scene("paper-send-signal").replace(chemical_noise=0.01, seed=3)
    tx = send("PRR", scene, load_protocol("paper-ternary"))
    assert tx.decoded_text == "PRR"
    assert tx.trace.stats["steps"] >= 2250 / 0.01 - 1
