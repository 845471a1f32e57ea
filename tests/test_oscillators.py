"""hgchan.analysis.oscillators (+ _locking, _spectra) and ``hgchan analyze``.

References: finite differences of the right-hand side, the closed-form eigenvalues of the
uncoupled Brusselator blocks and at the Hopf point B = 1 + A^2, the equations themselves
(residuals), an independent multi-start Newton search for fixed points, and simulation on
both sides of each located threshold.
"""

import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from hgchan.analysis.oscillators import (
    MODES,
    ModelSystem,
    bisect,
    coupled_jacobian,
    coupled_rhs,
    coupled_system_scene,
    fixed_points,
    kernel_jacobian,
    kernel_rhs,
    model_jacobian,
    model_rhs,
    simulate_state,
    stability_analysis,
)
from hgchan.analysis.oscillators_locking import find_plateaus, locking_analysis, measure_periods
from hgchan.analysis.oscillators_spectra import resample_uniform, welch_psd
from hgchan.channel.reduced import ReducedChannel
from hgchan.cli import app
from hgchan.scenes import load_scene

PAPER = dict(A=1.0, B=50.0, k=10.0)  # the supplement's t1_t2_plot


@pytest.fixture(scope="module")
def paper_analysis():
    """Fixed points only (no simulation) of the supplement's system over 1e-3..100."""
    return stability_analysis(coupled_system_scene(**PAPER), np.geomspace(1e-3, 100.0, 36),
                              simulate=False)


def _fd(f, y, h=1e-6):
    J = np.empty((4, 4))
    for j in range(4):
        e = np.zeros(4)
        e[j] = h * max(1.0, abs(y[j]))
        J[:, j] = (f(y + e) - f(y - e)) / (2 * e[j])
    return J


# --- right-hand sides and Jacobians ------------------------------------------------------

@pytest.mark.parametrize("A,B,k,Q", [(1.0, 50.0, 10.0, 0.1), (2.0, 3.0, 5.0, 3.0),
                                     (1.0, 3.0, 5.0, 0.0)])
def test_coupled_jacobian_matches_finite_differences_and_the_kernel(A, B, k, Q, rng):
    scene = coupled_system_scene(A, B, k, Q)
    p = ReducedChannel(scene).parameters(0.0)
    for _ in range(4):
        y = rng.uniform(0.05, 8.0, 4)
        J = coupled_jacobian(y, A, B, k, Q)
        assert np.allclose(J, _fd(lambda v: coupled_rhs(v, A, B, k, Q), y), rtol=1e-6,
                           atol=1e-6)
        # the kernel of coupled_system_scene is exactly coupled_system
        assert np.allclose(kernel_rhs(y, p, 0, 0), coupled_rhs(y, A, B, k, Q), rtol=1e-14,
                           atol=1e-12)
        assert np.allclose(kernel_jacobian(y, p, 0, 0), J, rtol=1e-14, atol=1e-12)
    # at (A, B/A): the supplement's printed matrix
    printed = np.array([[B - (1 + Q), A**2, Q, 0], [-B, -(A**2 + Q), 0, Q],
                        [Q, 0, k * (B - 1) - Q, k * A**2], [0, Q, -k * B, -k * A**2 - Q]])
    assert np.allclose(coupled_jacobian([A, B / A, A, B / A], A, B, k, Q), printed, atol=1e-13)


@pytest.mark.parametrize("mode", MODES)
def test_model_system_equals_the_kernel_in_every_mode(mode, rng):
    scene = load_scene("paper-vary-q").replace(Q=2.5, gap="exact")
    system = ModelSystem(scene)
    p = ReducedChannel(scene).parameters(scene.E)
    for _ in range(3):
        y = rng.uniform(0.05, 8.0, 4)
        assert np.allclose(system.rhs(y, mode, 2.5), kernel_rhs(y, p, *mode), rtol=1e-13,
                           atol=1e-12)
        J = system.jacobian(y, mode, 2.5)
        assert np.allclose(J, kernel_jacobian(y, p, *mode), rtol=1e-13, atol=1e-12)
        assert np.allclose(J, _fd(lambda v: system.rhs(v, mode, 2.5), y), rtol=1e-6,
                           atol=1e-6)


# --- eigenvalues against closed forms ----------------------------------------------------

def _block_eigenvalues(A, B, rate):
    tr, det = B - 1 - A * A, A * A
    disc = complex(tr * tr - 4 * det) ** 0.5
    return [rate * (tr + disc) / 2, rate * (tr - disc) / 2]


def _sorted(ev):
    ev = np.asarray(ev, dtype=complex)
    return ev[np.lexsort((ev.imag, ev.real))]


@pytest.mark.parametrize("A,B,k", [(1.0, 50.0, 10.0), (1.0, 3.0, 5.0), (2.0, 4.0, 0.5)])
def test_uncoupled_eigenvalues_are_the_two_blocks(A, B, k):
    [fp] = fixed_points(coupled_system_scene(A, B, k, 0.0))
    assert fp.symmetric
    expected = _block_eigenvalues(A, B, 1.0) + _block_eigenvalues(A, B, k)
    assert np.allclose(_sorted(fp.eigenvalues), _sorted(expected), rtol=1e-10, atol=1e-10)


@pytest.mark.parametrize("A", [1.0, 1.5])
def test_hopf_point_eigenvalues(A):
    B = 1 + A * A
    # uncoupled, k = 3: +-iA and +-3iA
    ev = [f for f in fixed_points(coupled_system_scene(A, B, 3.0, 0.0)) if f.symmetric][0]
    assert np.allclose(ev.eigenvalues.real, 0.0, atol=1e-12)
    assert np.allclose(np.sort(ev.eigenvalues.imag), [-3 * A, -A, A, 3 * A])
    # identical gels, any coupling: the in-phase mode keeps +-iA (on the Hopf point), the
    # anti-phase mode is damped by 2Q
    sym = [f for f in fixed_points(coupled_system_scene(A, B, 1.0, 0.7)) if f.symmetric][0]
    ev = _sorted(sym.eigenvalues)
    assert np.allclose(ev[2:], _sorted([1j * A, -1j * A]), atol=1e-10)
    assert np.allclose(ev[:2].real, -1.4, atol=1e-10)


# --- fixed points -----------------------------------------------------------------------

CASES = [(coupled_system_scene(**PAPER, Q=q), None) for q in (0.002, 0.02, 0.1, 20.0, 60.0)]
CASES += [(coupled_system_scene(1.0, 3.0, 5.0, q), None) for q in (0.1, 1.0)]
CASES += [(load_scene("paper-vary-q").replace(Q=q), None) for q in (0.22, 0.6, 1.78)]


@pytest.mark.parametrize("scene,_", CASES, ids=lambda v: getattr(v, "name", "") + (
    f"-Q{v.coupling:g}" if hasattr(v, "coupling") else ""))
def test_all_fixed_points_solve_the_equations(scene, _, rng):
    system = ModelSystem(scene)
    Q = scene.coupling
    fps = system.fixed_points(Q, include_virtual=True)
    sym = np.array([scene.A, scene.B / scene.A] * 2)
    for fp in fps:
        assert np.all(fp.state >= 0)
        assert np.max(np.abs(system.rhs(fp.state, fp.mode, Q))) < 1e-10
    # (A, B/A) is among them, in every mode when the modes differ (identical modes, as in
    # coupled_system, are reported once)
    modes = MODES if system.switching else [(0, 0)]
    for mode in modes:
        assert any(f.mode == mode and np.allclose(f.state, sym) for f in fps)
    # independent search: Newton from 100 random states per mode; nothing it finds may be
    # missing
    from hgchan.analysis.oscillators import _newton

    scale = np.array([3 * scene.A + 10, 2 * scene.B / scene.A + 100] * 2)
    for mode in modes:
        known = [f.state for f in fps if f.mode == mode]
        for _ in range(100):
            y, _, ok = _newton(rng.uniform(0, 1, 4) * scale, scene.A, scene.B,
                               system.rates(mode, Q))
            if ok:
                assert any(np.allclose(y, s, rtol=1e-6, atol=1e-8) for s in known), (mode, y)


def test_paper_fixed_point_count():
    # the supplement's system at Q = 0.02: five fixed points, one of them stable, asymmetric
    fps = fixed_points(coupled_system_scene(**PAPER, Q=0.02))
    assert len(fps) == 5
    stable = [f for f in fps if f.stable]
    assert len(stable) == 1 and not stable[0].symmetric
    assert stable[0].state[0] > 10 and stable[0].state[3] > 400  # X1-rich gel 1, Y-rich gel 2


# --- thresholds ---------------------------------------------------------------------------

def test_bisect_brackets_a_step_within_tolerance():
    lo, hi, n = bisect(lambda q: q >= math.pi, 1.0, 10.0, rtol=1e-6)
    assert lo < math.pi <= hi and hi - lo <= 1e-6 * hi
    lo, hi, _ = bisect(lambda q: q >= 0.25, 0.0, 1.0, rtol=1e-9, p_lo=False)
    assert lo < 0.25 <= hi


def test_thresholds_do_not_depend_on_the_grid(paper_analysis):
    other = stability_analysis(coupled_system_scene(**PAPER), np.geomspace(2e-3, 50.0, 23),
                               simulate=False)

    def key(a):
        return sorted((t.kind, t.Q) for t in a.thresholds if 2e-3 < t.Q < 50)

    ka, kb = key(paper_analysis), key(other)
    assert [k for k, _ in ka] == [k for k, _ in kb]
    for (_, qa), (_, qb) in zip(ka, kb):
        assert qa == pytest.approx(qb, rel=3e-4)


def test_hopf_threshold_within_tolerance_and_against_simulation(paper_analysis):
    a = paper_analysis
    [hopf] = [t for t in a.thresholds if t.kind == "hopf" and t.Q > 1]
    assert hopf.Q_hi - hopf.Q_lo <= a.q_tol * hopf.Q_hi
    assert hopf.stable_side == "below" and hopf.frequency > 1
    system = ModelSystem(a.scene)
    branch = a.branches[hopf.branches[0]]
    y_ref = branch.states[int(np.argmin(np.abs(np.array(branch.Q) - hopf.Q)))]

    def at(q):
        return min((f for f in system.fixed_points(q) if not f.symmetric),
                   key=lambda f: np.max(np.abs(f.state - y_ref) / (1 + np.abs(y_ref))))

    assert at(hopf.Q_lo).max_re < 0 < at(hopf.Q_hi).max_re
    # simulation 10 % either side, from the fixed point perturbed by 1e-3
    for q, decays in ((0.9 * hopf.Q, True), (1.1 * hopf.Q, False)):
        fp = at(q)
        y0 = fp.state * (1 + 1e-3 * np.array([1.0, -1.0, 1.0, -1.0]))
        trace = simulate_state(a.scene.replace(Q=q), 40.0, y0, rtol=1e-8)
        late = trace.t >= 30.0
        dev = np.max(np.abs(trace.Y[late, 0] - fp.state[1]))
        if decays:
            assert dev < 1e-6 * fp.state[1]
        else:
            assert dev > 1.0  # sustained: the perturbation grew by more than 100x


def test_stable_fixed_point_is_born_at_the_fold(paper_analysis):
    a = paper_analysis
    # below the fold no fixed point is stable; just above it one is
    fold = [t for t in a.thresholds if t.kind == "fold" and 0.01 < t.Q < 0.02][0]
    hopf = [t for t in a.thresholds if t.kind == "hopf" and t.Q < 0.02][0]
    assert fold.Q < hopf.Q < 1.001 * fold.Q and hopf.stable_side == "above"
    system = ModelSystem(a.scene)
    assert not any(f.stable for f in system.fixed_points(0.99 * fold.Q))
    assert any(f.stable for f in system.fixed_points(1.01 * hopf.Q))
    # the symmetric fixed point is never stable
    assert np.all(a.symmetric_max_re > 400)


def test_oscillation_dies_near_012_into_the_asymmetric_fixed_point():
    # the supplement: "beyond Q ~ 0.12 the numerical solutions become stable"
    scene = coupled_system_scene(**PAPER)
    a = stability_analysis(scene, [0.08, 0.1, 0.13, 0.16], sweeps=("rest",),
                           sim_q_tol=2e-3)
    osc = [p.oscillating for p in a.sweeps["rest"]]
    assert osc == [True, True, False, False]
    [t] = a.transitions
    assert t.kind == "dies" and 0.105 < t.Q < 0.12 and t.Q_hi - t.Q_lo <= 2e-3 * t.Q_hi
    assert not t.symmetric
    X1, Y1, X2, Y2 = t.rest_state
    assert X1 > 10 and Y1 < 5 and X2 < 0.05 and Y2 > 50
    # hysteresis: at Q = 0.05 the stable fixed point coexists with the oscillation
    fp = [f for f in fixed_points(scene.replace(Q=0.05)) if f.stable][0]
    rest = simulate_state(scene.replace(Q=0.05), 3000.0, fp.state)
    assert np.ptp(rest.Y[rest.t > 1500, 0]) < 1e-6
    moving = simulate_state(scene.replace(Q=0.05), 3000.0)
    assert np.ptp(moving.Y[moving.t > 1500, 0]) > 100


@pytest.mark.slow
def test_full_sweep_shows_hysteresis():
    a = stability_analysis(coupled_system_scene(**PAPER), np.geomspace(5e-3, 0.3, 16))
    kinds = {(t.sweep, t.kind): t for t in a.transitions}
    assert 0.105 < kinds[("up", "dies")].Q < 0.12
    # sweeping down the oscillation returns only where the stable fixed point is born
    down = kinds[("down", "starts")]
    birth = [t for t in a.thresholds if t.stable_side == "above"][0]
    assert down.Q == pytest.approx(birth.Q, rel=2e-3)
    assert any("Hysteresis" in line for line in a.findings())


@pytest.mark.slow
def test_quasi_static_up_sweep_starts_oscillating_at_the_hopf_point(paper_analysis):
    [hopf] = [t for t in paper_analysis.thresholds if t.kind == "hopf" and t.Q > 1]
    a = stability_analysis(coupled_system_scene(**PAPER), [1.0, 5.0, 13.0, 17.0, 20.0],
                           sweeps=("up", "down"), sim_q_tol=1e-3)
    kinds = {(t.sweep, t.kind): t for t in a.transitions}
    # up: the resting state is handed on quasi-statically and loses stability at the Hopf
    # point (within the finite-time growth of a barely unstable focus)
    assert kinds[("up", "starts")].Q == pytest.approx(hopf.Q, rel=3e-3)
    # down: the large oscillation outlives the Hopf point (subcritical: coexistence)
    assert kinds[("down", "dies")].Q < 0.7 * hopf.Q


# --- locking --------------------------------------------------------------------------------

@pytest.mark.parametrize("Q,n", [(0.00075, 9), (0.0055, 2), (0.006, 2), (0.02, 1)])
def test_simulated_periods_lock_to_integers_on_plateaus(Q, n):
    # plateaus identified with `hgchan analyze locking`: 9 on 7.3e-4..8.9e-4,
    # 2 on 5.4e-3..6.5e-3, 1 from 7.8e-3 to the death of the oscillation
    scene = coupled_system_scene(**PAPER, Q=Q)
    duration = 12000.0 if n > 2 else 4000.0
    trace = simulate_state(scene, duration, rtol=1e-7)
    T1, T2, _, _, ratio, rotation, n1 = measure_periods(trace.t, trace.Y, duration / 3)
    assert n1 >= 4
    assert abs(ratio - n) < 1e-2
    assert rotation == pytest.approx(n, abs=1e-12)


def test_locking_analysis_finds_a_plateau_and_predictions():
    res = locking_analysis([0.0055, 0.006, 0.02, 0.03], duration=4000.0)
    assert [pl.n for pl in res.plateaus] == [2, 1]
    assert res.plateaus[0].max_deviation < 1e-2
    for p in res.points:
        assert p.oscillating and p.prediction.T2 == pytest.approx(p.T2, rel=0.06)
    assert res.points[-1].prediction.n == 1
    json.dumps(res.to_dict(), allow_nan=False)


def test_find_plateaus_splits_runs():
    from hgchan.analysis.oscillators_locking import LockingPoint

    def pt(q, r):
        return LockingPoint(q, r, 1.0, 0, 0, r, r, 5, True, None)

    pl = find_plateaus([pt(1, 3.001), pt(2, 2.999), pt(3, 2.5), pt(4, 2.0), pt(5, 2.02)])
    assert [(p.n, p.points) for p in pl] == [(3, 2), (2, 1)]


# --- spectra --------------------------------------------------------------------------------

def test_welch_peak_of_a_sinusoid_on_an_irregular_grid(rng):
    t = np.sort(rng.uniform(0.0, 3000.0, 40000))
    T = 7.3
    y = 2.0 + np.sin(2 * np.pi * t / T)
    sp = welch_psd(t, y)
    (period, power), *_ = sp.dominant_periods(3)
    assert period == pytest.approx(T, rel=2e-3)
    assert power == 1.0
    assert sp.broadband_fraction() < 1e-3
    # two tones: both found, the stronger first
    y2 = np.sin(2 * np.pi * t / 7.3) + 0.3 * np.sin(2 * np.pi * t / 1.9)
    peaks = welch_psd(t, y2).dominant_periods(2)
    assert [p for p, _ in peaks] == pytest.approx([7.3, 1.9], rel=3e-3)
    # white noise has no lines
    assert welch_psd(t, rng.normal(size=t.size)).broadband_fraction() > 0.5


def test_resample_uniform_keeps_the_value_after_a_jump():
    t = np.array([0.0, 1.0, 1.0, 2.0])
    y = np.array([0.0, 0.0, 1.0, 1.0])
    tu, yu = resample_uniform(t, y, dt=0.5)
    assert np.allclose(tu, [0, 0.5, 1.0, 1.5, 2.0])
    assert np.allclose(yu, [0, 0, 1, 1, 1])


# --- command line -------------------------------------------------------------------------

runner = CliRunner()


def _json(result):
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)


def test_cli_stability_json_and_plot(tmp_path):
    png = tmp_path / "s.png"
    data = _json(runner.invoke(app, ["analyze", "stability", "--q-min", "0.01", "--q-max",
                                     "0.2", "--n", "6", "--no-simulate", "--json",
                                     "--plot", str(png)]))
    coupled, scene = data["systems"]
    assert coupled["name"] == "coupled_system" and scene["name"] == "hgchan paper-vary-q"
    assert any(t["kind"] == "fold" for t in coupled["thresholds"])
    assert png.read_bytes()[:4] == b"\x89PNG"
    text = runner.invoke(app, ["analyze", "stability", "--q-min", "0.01", "--q-max", "0.2",
                               "--n", "4", "--no-simulate", "--no-scene"])
    assert text.exit_code == 0 and "unstable at every Q" in text.stdout


def test_cli_locking_and_spectrum_json():
    data = _json(runner.invoke(app, ["analyze", "locking", "--q-min", "0.0055", "--q-max",
                                     "0.006", "--n", "2", "--duration", "3000", "--json"]))
    assert [round(p["ratio"]) for p in data["points"]] == [2, 2]
    data = _json(runner.invoke(app, ["analyze", "spectrum", "--q", "0,10", "--scene-q", "1",
                                     "--duration", "400", "--json"]))
    runs = data["coupled_system"]["runs"]
    assert [r["Q"] for r in runs] == [0.0, 10.0]
    # Q = 0: gel 2 runs 5 times faster than gel 1
    T1 = runs[0]["dominant_Y1"][0]["period"]
    T2 = runs[0]["dominant_Y2"][0]["period"]
    assert T1 / T2 == pytest.approx(5.0, rel=0.02)
    assert data["scene"]["runs"][0]["oscillating"]


def test_cli_bad_input_is_one_line():
    r = runner.invoke(app, ["analyze", "stability", "--q-min", "0", "--no-simulate"])
    assert r.exit_code == 2 and "q-min" in r.output
    r = runner.invoke(app, ["analyze", "spectrum", "--q", "a,b"])
    assert r.exit_code == 2 and "q:" in r.output
