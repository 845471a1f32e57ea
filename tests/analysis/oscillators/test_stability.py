"""hgchan.analysis.oscillators.stability: thresholds over Q and hysteresis (the fixed
points themselves: test_fixed_points.py; bisection: test_branches.py).

References: the equations themselves (residuals), an independent multi-start Newton search
for fixed points, and simulation on both sides of each located threshold.
"""

import numpy as np
import pytest

from hgchan.analysis.oscillators import (
    ModelSystem,
    coupled_system_scene,
    fixed_points,
    simulate_state,
    stability_analysis,
)

PAPER = dict(A=1.0, B=50.0, k=10.0)  # the supplement's t1_t2_plot


@pytest.fixture(scope="module")
def paper_analysis():
    """Fixed points only (no simulation) of the supplement's system over 1e-3..100."""
    return stability_analysis(coupled_system_scene(**PAPER), np.geomspace(1e-3, 100.0, 36),
                              simulate=False)


# --- thresholds ---------------------------------------------------------------------------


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
