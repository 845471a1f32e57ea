"""The kernels' small LU and 4x4 block inverse (hgchan.channel._linalg) and borrowed arrays
(_borrow).

References: numpy.linalg.solve / numpy.linalg.inv (LAPACK gesv) on the same matrices. The
LU's pivoting cases are built so that a solve without row exchanges would divide by zero;
the block inverse must refuse a singular leading block or Schur complement (it accepts a
zero diagonal whose 2x2 blocks are regular). The block Thomas solve of a chain's
fac I - J: numpy.linalg.solve on the dense matrix, on random well-conditioned systems of
the pattern it is written for; it must refuse what would need pivoting.
"""

from __future__ import annotations

import numpy as np
import pytest
from numba import njit

from hgchan.channel._borrow import borrowed
from hgchan.channel._linalg import (BLOCKTRI_GROWTH, block_inverse4, blocktri_factor,
                                   blocktri_solve, lu_factor, lu_solve, lu_solve_transposed,
                                   matvec4)


@njit(cache=True)
def _solve(A, b, transposed):
    n = A.shape[0]
    M = A.copy()
    piv = np.empty(n, dtype=np.int64)
    lu_factor(M, piv, n)
    x = np.zeros(n + 2)
    x[1:n + 1] = b
    if transposed:
        y = b.copy()
        lu_solve_transposed(M, piv, y)
        return y
    lu_solve(M, piv, x, 1, n)  # at an offset: the neighbours stay untouched
    return x


def _cases():
    rng = np.random.default_rng(7)
    yield rng.normal(size=(4, 4)) + 4 * np.eye(4)
    yield rng.normal(size=(3, 3))
    yield np.array([[0.0, 1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0],
                    [0.0, 0.0, 0.0, 2.0], [0.0, 0.0, 3.0, 1.0]])  # zero leading pivots
    yield np.array([[1e-20, 1.0], [1.0, 1.0]])  # needs a row exchange for accuracy
    yield rng.normal(size=(6, 6))


@pytest.mark.parametrize("A", list(_cases()))
def test_lu_solve_matches_lapack(A):
    b = np.arange(1.0, A.shape[0] + 1.0)
    x = _solve(A, b, False)
    assert x[0] == 0.0 and x[-1] == 0.0
    np.testing.assert_allclose(x[1:-1], np.linalg.solve(A, b), rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("A", list(_cases()))
def test_transposed_solve_matches_lapack(A):
    b = np.arange(1.0, A.shape[0] + 1.0)
    np.testing.assert_allclose(_solve(A, b, True), np.linalg.solve(A.T, b), rtol=1e-12,
                               atol=1e-14)


@njit(cache=True)
def _block_solve(A, b):
    W = np.full((4, 4), np.nan)
    ok = block_inverse4(A.copy(), W)
    x = np.zeros(6)
    x[1:5] = b
    if ok:
        matvec4(W, x, 1)  # at an offset: the neighbours stay untouched
    return ok, W, x


def _brusselator_like(rng, fac):
    """fac I - J for a random J with the reduced model's pattern (two 2x2 kinetic blocks,
    diagonal coupling), the matrices the reduced kernel's hot path inverts."""
    J = np.zeros((4, 4))
    J[:2, :2] = rng.normal(scale=50.0, size=(2, 2))
    J[2:, 2:] = rng.normal(scale=50.0, size=(2, 2))
    w1, w2 = rng.uniform(1.0, 40.0, size=2)
    J[0, 2] = J[1, 3] = w1
    J[2, 0] = J[3, 1] = w2
    J -= np.diag([w1, w1, w2, w2])
    return fac * np.eye(4) - J


def _block_cases():
    rng = np.random.default_rng(11)
    yield rng.normal(size=(4, 4)) + 4 * np.eye(4)
    yield np.array([[0.0, 1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0],
                    [0.0, 0.0, 0.0, 2.0], [0.0, 0.0, 3.0, 1.0]])  # zero diagonal, no pivot
    for fac in (1e-2, 1.0, 4e2, 4e6):
        yield _brusselator_like(rng, fac)


@pytest.mark.parametrize("A", list(_block_cases()))
def test_block_inverse_matches_lapack(A):
    b = np.arange(1.0, 5.0)
    ok, W, x = _block_solve(A, b)
    assert ok
    inv = np.linalg.inv(A)
    scale = np.abs(inv).max()
    np.testing.assert_allclose(W, inv, rtol=0, atol=1e-12 * scale)
    assert x[0] == 0.0 and x[-1] == 0.0
    np.testing.assert_allclose(x[1:5], np.linalg.solve(A, b), rtol=0,
                               atol=1e-12 * scale * 4.0)


@pytest.mark.parametrize("A", [
    np.array([[1.0, 1.0, 1.0, 0.0], [1.0, 1.0, 0.0, 1.0],
              [1.0, 0.0, 1.0, 0.0], [0.0, 1.0, 0.0, 1.0]]),  # leading block singular
    np.array([[1.0, 0.0, 1.0, 0.0], [0.0, 1.0, 0.0, 1.0],
              [1.0, 0.0, 1.0, 0.0], [0.0, 1.0, 0.0, 1.0 + 1e-9]]),  # Schur block ~ 0
])
def test_block_inverse_refuses_what_needs_pivoting(A):
    assert not _block_solve(A, np.ones(4))[0]


def _chain_jacobian(rng, nb, scale=50.0):
    """A random J with a chain's pattern: 2x2 blocks on the diagonal, neighbours coupled
    by multiples of the identity (X to X and Y to Y alike), as the network kernel's."""
    n = 2 * nb
    J = np.zeros((n, n))
    for i in range(nb):
        J[2 * i:2 * i + 2, 2 * i:2 * i + 2] = rng.normal(scale=scale, size=(2, 2))
        if i + 1 < nb:
            lo, up = rng.uniform(-40.0, 40.0, size=2)
            J[2 * i + 2, 2 * i] = J[2 * i + 3, 2 * i + 1] = lo
            J[2 * i, 2 * i + 2] = J[2 * i + 1, 2 * i + 3] = up
    return J


@njit(cache=True)
def _blocktri(J, fac, b, o):
    nb = J.shape[0] // 2
    F = np.full((nb, 12), np.nan)
    x = b.copy()
    ok = blocktri_factor(J, fac, F, nb)
    if ok:
        blocktri_solve(F, x, o, nb)
    return ok, x


@pytest.mark.parametrize("nb", [1, 2, 3, 8, 33])
def test_block_thomas_solves_like_lapack(nb):
    rng = np.random.default_rng(nb)
    for trial in range(5):
        J = _chain_jacobian(rng, nb)
        # well conditioned: fac above the blocks' own scale and the coupling (block
        # diagonal dominance), so that no pivoting is needed
        fac = 2.0 * (np.abs(J).sum(axis=1).max()) * (1.0 + trial)
        M = fac * np.eye(2 * nb) - J
        assert np.linalg.cond(M) < 1e3
        b = np.r_[7.0, rng.normal(size=2 * nb), -3.0]
        ok, x = _blocktri(J, fac, b, 1)  # at an offset: the neighbours stay untouched
        assert ok
        assert x[0] == 7.0 and x[-1] == -3.0
        np.testing.assert_allclose(x[1:-1], np.linalg.solve(M, b[1:-1]), rtol=1e-12,
                                   atol=1e-14 * np.abs(x).max())


def test_block_thomas_on_stiff_chains_without_dominance():
    """fac small against the kinetic blocks (the stiff steps' M is nearly -J): the blocks
    are not dominant, the elimination still accurate where it accepts, to the accuracy
    LAPACK's own solution has (condition number times round-off)."""
    rng = np.random.default_rng(5)
    accepted = 0
    for fac in (1e-3, 1e-1, 1.0, 10.0):
        for _ in range(20):
            J = _chain_jacobian(rng, 16)
            M = fac * np.eye(32) - J
            b = rng.normal(size=32)
            ok, x = _blocktri(J, fac, b, 0)
            if not ok:
                continue
            accepted += 1
            ref = np.linalg.solve(M, b)
            tol = 1e-15 * np.linalg.cond(M) * BLOCKTRI_GROWTH
            assert np.max(np.abs(x - ref)) <= tol * np.abs(ref).max()
    assert accepted >= 40  # most are accepted: the check is exercised


@pytest.mark.parametrize("case", ["singular pivot block", "large multiplier"])
def test_block_thomas_refuses_what_needs_pivoting(case):
    J = np.zeros((6, 6))
    fac = 1.0
    if case == "singular pivot block":  # fac I - J_00 = [[1, 1], [1, 1]]: singular
        J[0, 1] = J[1, 0] = -1.0
    else:  # fac I - J_00 = 1e-5 I: regular, but the multiplier 1e4 / 1e-5 is huge
        J[0, 0] = J[1, 1] = 1.0 - 1e-5
    J[2, 0] = J[3, 1] = 1e4 if case == "large multiplier" else 1.0
    J[0, 2] = J[1, 3] = 1.0
    M = fac * np.eye(6) - J
    assert np.linalg.cond(M) < 1e12  # M itself is regular: a pivoted LU solves it
    ok, _ = _blocktri(J, fac, np.ones(6), 0)
    assert not ok


@njit
def _borrow_and_write(a, ws):
    b = borrowed(a)
    w = borrowed(ws)
    b[0] = 5.0
    w[1][1, 1] = 7.0
    return b.sum() + w[0].shape[0]


def test_borrowed_views_share_memory():
    a = np.zeros(3)
    ws = (np.zeros(2), np.zeros((2, 2)))
    assert _borrow_and_write(a, ws) == 5.0 + 2
    assert a[0] == 5.0 and ws[1][1, 1] == 7.0
