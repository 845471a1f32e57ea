"""Fixed points of two coupled Brusselators (hgchan.analysis.oscillators.fixed_points):
every one solves the equations, none is missed by an independent multi-start Newton
search, (A, B/A, A, B/A) is always among them, and the supplement's count at Q = 0.02."""

import numpy as np
import pytest

from hgchan.analysis.oscillators import MODES, ModelSystem, coupled_system_scene, fixed_points
from hgchan.analysis.oscillators.fixed_points import (
    mode_fixed_points,
    newton_polish,
    state_distance,
)
from hgchan.analysis.oscillators.systems import ModeRates
from hgchan.errors import InputError
from hgchan.scenes import load_scene

PAPER = dict(A=1.0, B=50.0, k=10.0)  # the supplement's t1_t2_plot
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
    scale = np.array([3 * scene.A + 10, 2 * scene.B / scene.A + 100] * 2)
    for mode in modes:
        known = [f.state for f in fps if f.mode == mode]
        for _ in range(100):
            y, _, ok = newton_polish(rng.uniform(0, 1, 4) * scale, scene.A, scene.B,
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


def test_uncoupled_gels_have_the_single_brusselator_fixed_point():
    """Q = 0 (w1 = w2 = 0): each gel alone, whose only fixed point is (A, B/A)."""
    got = mode_fixed_points(2.0, 5.0, ModeRates(1.0, 1.5, 0.0, 0.0))
    assert len(got) == 1 and got[0] == pytest.approx([2.0, 2.5, 2.0, 2.5])


def test_one_sided_coupling_is_refused():
    with pytest.raises(InputError) as info:
        mode_fixed_points(1.0, 3.0, ModeRates(1.0, 1.0, 0.5, 0.0))
    assert info.value.field == "Q"


def test_newton_polish_converges_quadratically_to_the_symmetric_point():
    """From about 1 % off (A, B/A, A, B/A) at A = 1, B = 3 (beyond a single gel's Hopf point
    B = 1 + A^2 = 2: unstable, but still a zero of the equations), Newton lands on it to
    round-off."""
    rates = ModeRates(1.0, 1.0, 0.3, 0.3)
    y, res, ok = newton_polish(np.array([1.01, 2.97, 0.99, 3.02]), 1.0, 3.0, rates)
    assert ok and res < 1e-12 and y == pytest.approx([1.0, 3.0, 1.0, 3.0], abs=1e-12)


def test_state_distance():
    a = np.array([1.0, 2.0, 3.0, 4.0])
    assert state_distance(a, a) == 0.0
    # |1 - 2| / (1 + 2 + 1e-3) = 0.333: the largest relative difference
    assert state_distance(a, a + [1.0, 0, 0, 0]) == pytest.approx(1 / 3.001)


def test_a_fixed_point_knows_its_mode_side_and_stability():
    """The symmetric point of the supplement's system at Q = 0.02: Y = B/A = 50 on both
    gels; stable iff every eigenvalue has a negative real part."""
    scene = coupled_system_scene(**PAPER, Q=0.02)
    fps = ModelSystem(scene).fixed_points(0.02)
    sym = [f for f in fps if f.symmetric]
    assert len(sym) == 1 and sym[0].state == pytest.approx([1.0, 50.0, 1.0, 50.0])
    for f in fps:
        assert f.stable == (f.max_re < 0) and f.admissible
        assert f.residual < 1e-10
