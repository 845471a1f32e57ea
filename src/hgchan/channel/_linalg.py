"""Small dense LU (partial pivoting) for the compiled kernels, on flat offsets.

Plain loops over the leading ``n x n`` block, no array views and no BLAS call: for the
4x4 and 3x3 systems of the kernels this is faster than a LAPACK call and compiles small.
"""

from __future__ import annotations

from numba import njit


@njit(cache=True, inline="always")
def lu_factor(M, piv, n):
    """In-place LU with partial pivoting of the leading n x n block of M."""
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
        for i in range(k + 1, n):
            M[i, k] /= M[k, k]
            for j in range(k + 1, n):
                M[i, j] -= M[i, k] * M[k, j]


@njit(cache=True, inline="always")
def lu_solve(M, piv, b, o, n):
    """Solve with :func:`lu_factor`'s factors on ``b[o:o+n]`` in place."""
    for k in range(n):
        if piv[k] != k:
            t = b[o + k]
            b[o + k] = b[o + piv[k]]
            b[o + piv[k]] = t
    for i in range(n):
        s = b[o + i]
        for j in range(i):
            s -= M[i, j] * b[o + j]
        b[o + i] = s
    for i in range(n - 1, -1, -1):
        s = b[o + i]
        for j in range(i + 1, n):
            s -= M[i, j] * b[o + j]
        b[o + i] = s / M[i, i]
