"""The kernels' small LU (hgchan.channel._linalg) and borrowed arrays (_borrow).

References: numpy.linalg.solve (LAPACK gesv) on the same matrices; the pivoting cases are
built so that a solve without row exchanges would divide by zero.
"""

from __future__ import annotations

import numpy as np
import pytest
from numba import njit

from hgchan.channel._borrow import borrowed
from hgchan.channel._linalg import lu_factor, lu_solve, lu_solve_transposed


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
