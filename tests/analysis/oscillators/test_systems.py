"""hgchan.analysis.oscillators.systems: right-hand sides and Jacobians against finite
differences, the compiled kernel and the closed-form eigenvalues of the uncoupled blocks
and at the Hopf point B = 1 + A^2."""


import numpy as np
import pytest

from hgchan.analysis.oscillators import (
    MODES,
    ModelSystem,
    coupled_jacobian,
    coupled_rhs,
    coupled_system_scene,
    fixed_points,
    kernel_jacobian,
    kernel_rhs,
)
from hgchan.channel.reduced import ReducedChannel
from hgchan.scenes import load_scene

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

