"""The kernels' small LU and 4x4 block inverse (hgchan.channel._linalg) and borrowed arrays
(_borrow).

References: numpy.linalg.solve / numpy.linalg.inv (LAPACK gesv) on the same matrices. The
LU's pivoting cases are built so that a solve without row exchanges would divide by zero;
the block inverse must refuse a singular leading block or Schur complement (it accepts a
zero diagonal whose 2x2 blocks are regular).
"""

from __future__ import annotations

import numpy as np
import pytest
from numba import njit

from hgchan.channel._borrow import borrowed
from hgchan.channel._linalg import (block_inverse4, lu_factor, lu_solve, lu_solve_transposed,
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
