"""Small dense LU (partial pivoting) for the compiled kernels, on flat offsets.

Plain loops over the leading ``n x n`` block, no array views and no BLAS call: for the
4x4 and 3x3 systems of the kernels this is faster than a LAPACK call and compiles small.

The factors keep the *reciprocals* of the pivots on the diagonal, so a solve multiplies
where it would divide: the substitutions are one dependent chain, and a division's latency
is about three times a multiplication's (for the 4x4 system of the reduced model this was
about a third of a solve).
"""

from __future__ import annotations

from numba import njit

from hgchan.channel._cache import stamp_cached


@njit(cache=True, inline="always")
def lu_factor(M, piv, n):
    """In-place LU with partial pivoting of the leading n x n block of M.

    Afterwards the strict lower triangle holds L (unit diagonal), the strict upper triangle
    U and the diagonal :math:`1/U_{kk}`; ``piv[k]`` is the row swapped with row k at step k.
    A zero pivot is replaced by 1e-300 (the solve then overflows to inf, which the
    integrator's error test rejects).
    """
    for k in range(n):
        imax = k
        vmax = abs(M[k, k])
        for i in range(k + 1, n):
            if abs(M[i, k]) > vmax:
                vmax = abs(M[i, k])
                imax = i
        piv[k] = imax
        if imax != k:
            for j in range(n):
                t = M[k, j]
                M[k, j] = M[imax, j]
                M[imax, j] = t
        if M[k, k] == 0.0:
            M[k, k] = 1e-300
        inv = 1.0 / M[k, k]
        for i in range(k + 1, n):
            M[i, k] *= inv
            for j in range(k + 1, n):
                M[i, j] -= M[i, k] * M[k, j]
        M[k, k] = inv


@njit(cache=True, inline="always")
def lu_solve(M, piv, b, o, n):
    """Solve with :func:`lu_factor`'s factors on ``b[o:o+n]`` in place."""
    for k in range(n):
        # swapped unconditionally (with itself where piv[k] == k): no branch
        q = o + piv[k]
        t = b[o + k]
        b[o + k] = b[q]
        b[q] = t
    for i in range(n):
        s = b[o + i]
        for j in range(i):
            s -= M[i, j] * b[o + j]
        b[o + i] = s
    for i in range(n - 1, -1, -1):
        s = b[o + i]
        for j in range(i + 1, n):
            s -= M[i, j] * b[o + j]
        b[o + i] = s * M[i, i]


@njit(cache=True)
def lu_solve_transposed(LU, piv, b):
    """Solve :math:`A^T x = b` in place with :func:`lu_factor`'s factors of the square A.

    :math:`A = P^T L U` gives :math:`A^T = U^T L^T P`: solve :math:`U^T z = b`, then
    :math:`L^T w = z`, and :math:`x = P^T w`.
    """
    n = LU.shape[0]
    for i in range(n):
        s = b[i]
        for j in range(i):
            s -= LU[j, i] * b[j]
        b[i] = s * LU[i, i]
    for i in range(n - 1, -1, -1):
        s = b[i]
        for j in range(i + 1, n):
            s -= LU[j, i] * b[j]
        b[i] = s
    for k in range(n - 1, -1, -1):
        q = piv[k]
        t = b[k]
        b[k] = b[q]
        b[q] = t


stamp_cached(globals())  # recompiled when any kernel source changes (see _cache)
