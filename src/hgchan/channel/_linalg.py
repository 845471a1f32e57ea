"""Small dense LU (partial pivoting) for the compiled kernels, on flat offsets.

Plain loops over the leading ``n x n`` block, no array views and no BLAS call: for the
4x4 and 3x3 systems of the kernels this is faster than a LAPACK call and compiles small.

The factors keep the *reciprocals* of the pivots on the diagonal, so a solve multiplies
where it would divide: the substitutions are one dependent chain, and a division's latency
is about three times a multiplication's (for the 4x4 system of the reduced model this was
about a third of a solve).

:func:`blocktri_factor` and :func:`blocktri_solve` are the block Thomas elimination of a
chain of 2x2 blocks coupled by multiples of the identity (the network kernel's rows of
gels), without interchanges; they refuse what would need them.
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


@njit(cache=True, inline="always")
def _inverse2(a00, a01, a10, a11):
    r"""``(ok, inverse entries)`` of the 2x2 matrix ``[[a00, a01], [a10, a11]]``; ``ok`` is
    False (and the entries zero) when :math:`|\det| \le 10^{-6} \max|a|^2`."""
    d = a00 * a11 - a01 * a10
    s = max(max(abs(a00), abs(a01)), max(abs(a10), abs(a11)))
    if not abs(d) > 1e-6 * s * s:
        return False, 0.0, 0.0, 0.0, 0.0
    inv = 1.0 / d
    return True, a11 * inv, -a01 * inv, -a10 * inv, a00 * inv


@njit(cache=True, inline="always")
def block_inverse4(M, W):
    r"""The inverse of the 4x4 matrix M into W by its 2x2 blocks, or False (W untouched)
    when the leading block or the Schur complement is too ill-conditioned to eliminate
    without pivoting.

    With :math:`M = \begin{pmatrix} A & B \\ C & D \end{pmatrix}`,
    :math:`X = A^{-1} B`, :math:`Y = C A^{-1}` and the Schur complement
    :math:`S = D - C A^{-1} B`:

    .. math::

        M^{-1} = \begin{pmatrix} A^{-1} + X S^{-1} Y & -X S^{-1} \\
                                 -S^{-1} Y & S^{-1} \end{pmatrix}

    Every product is 2x2, so the work is a few dozen independent multiplications and two
    divisions, and a solve is then one matrix-vector product (:func:`matvec4`): four
    independent dot products instead of :func:`lu_solve`'s two dependent substitution
    chains. Refused (for :func:`lu_factor` with pivoting) when
    :math:`|\det A| \le 10^{-6} \max|A|^2` or :math:`|\det S| \le 10^{-6} \max|S|^2`.
    """
    ok, i00, i01, i10, i11 = _inverse2(M[0, 0], M[0, 1], M[1, 0], M[1, 1])
    if not ok:
        return False
    b00, b01, b10, b11 = M[0, 2], M[0, 3], M[1, 2], M[1, 3]
    c00, c01, c10, c11 = M[2, 0], M[2, 1], M[3, 0], M[3, 1]
    # X = A^-1 B, Y = C A^-1
    x00 = i00 * b00 + i01 * b10
    x01 = i00 * b01 + i01 * b11
    x10 = i10 * b00 + i11 * b10
    x11 = i10 * b01 + i11 * b11
    y00 = c00 * i00 + c01 * i10
    y01 = c00 * i01 + c01 * i11
    y10 = c10 * i00 + c11 * i10
    y11 = c10 * i01 + c11 * i11
    # S = D - C X
    s00 = M[2, 2] - (c00 * x00 + c01 * x10)
    s01 = M[2, 3] - (c00 * x01 + c01 * x11)
    s10 = M[3, 2] - (c10 * x00 + c11 * x10)
    s11 = M[3, 3] - (c10 * x01 + c11 * x11)
    ok, t00, t01, t10, t11 = _inverse2(s00, s01, s10, s11)
    if not ok:
        return False
    # top right -X S^-1, bottom left -S^-1 Y, top left A^-1 - (top right) Y
    r00 = -(x00 * t00 + x01 * t10)
    r01 = -(x00 * t01 + x01 * t11)
    r10 = -(x10 * t00 + x11 * t10)
    r11 = -(x10 * t01 + x11 * t11)
    W[0, 2], W[0, 3], W[1, 2], W[1, 3] = r00, r01, r10, r11
    W[2, 0] = -(t00 * y00 + t01 * y10)
    W[2, 1] = -(t00 * y01 + t01 * y11)
    W[3, 0] = -(t10 * y00 + t11 * y10)
    W[3, 1] = -(t10 * y01 + t11 * y11)
    W[0, 0] = i00 - (r00 * y00 + r01 * y10)
    W[0, 1] = i01 - (r00 * y01 + r01 * y11)
    W[1, 0] = i10 - (r10 * y00 + r11 * y10)
    W[1, 1] = i11 - (r10 * y01 + r11 * y11)
    W[2, 2], W[2, 3], W[3, 2], W[3, 3] = t00, t01, t10, t11
    return True


@njit(cache=True, inline="always")
def matvec4(W, b, o):
    """``b[o:o+4] <- W b[o:o+4]`` for a 4x4 W (the inverse of :func:`block_inverse4`)."""
    v0, v1, v2, v3 = b[o], b[o + 1], b[o + 2], b[o + 3]
    b[o] = W[0, 0] * v0 + W[0, 1] * v1 + W[0, 2] * v2 + W[0, 3] * v3
    b[o + 1] = W[1, 0] * v0 + W[1, 1] * v1 + W[1, 2] * v2 + W[1, 3] * v3
    b[o + 2] = W[2, 0] * v0 + W[2, 1] * v1 + W[2, 2] * v2 + W[2, 3] * v3
    b[o + 3] = W[3, 0] * v0 + W[3, 1] * v1 + W[3, 2] * v2 + W[3, 3] * v3



#: the largest multiplier :func:`blocktri_factor` accepts (``|l| max|S^-1|``, module
#: docstring of that function): beyond it the elimination without interchanges could lose
#: digits that a pivoted LU keeps, and the caller falls back to one
BLOCKTRI_GROWTH = 1e3


@njit(cache=True, inline="always")
def blocktri_factor(J, fac, F, nb):
    r"""Block LU (block Thomas) of :math:`M = \mathrm{fac}\,I - J` for a J that is block
    tridiagonal in 2x2 blocks whose *off-diagonal blocks are multiples of the identity*
    (a row of gels: each gel's own Jacobian on the diagonal, the exchange with a
    neighbour acts on X and Y alike). Reads the diagonal blocks of J and its entries
    :math:`l_{i+1} = J_{2i+2,\,2i}` and :math:`u_i = J_{2i,\,2i+2}`, so that
    :math:`M_{i+1,i} = -l_{i+1} I` and :math:`M_{i,i+1} = -u_i I`; writes the factors to
    row i of ``F`` (12 entries for block i; F has at least ``nb`` rows and 12 columns) for
    :func:`blocktri_solve`. ``nb`` blocks.

    Elimination block by block, without interchanges:

    .. math::

        S_0 = D_0, \qquad S_{i+1} = D_{i+1} - l_{i+1} u_i\,S_i^{-1},

    with :math:`D_i` the diagonal block of M. Block i keeps :math:`W_i = S_i^{-1}`,
    :math:`G_i = l_{i+1} W_i` and :math:`H_i = u_i W_i` (the solve then needs no division
    and its two dependent chains have two multiply-adds per block). False (F partly
    written) where a pivot block is nearly singular (:math:`|\det S_i| \le 10^{-6}
    \max|S_i|^2`, as :func:`block_inverse4`) or a multiplier block :math:`l_{i+1} W_i`
    exceeds :data:`BLOCKTRI_GROWTH` in any entry: where the blocks are not dominant
    enough to eliminate without pivoting, the caller uses a pivoted LU instead.
    """
    p00, p01, p10, p11 = 0.0, 0.0, 0.0, 0.0  # l_i u_{i-1} W_{i-1}
    for i in range(nb):
        r = 2 * i
        ok, w00, w01, w10, w11 = _inverse2(fac - J[r, r] - p00, -J[r, r + 1] - p01,
                                           -J[r + 1, r] - p10, fac - J[r + 1, r + 1] - p11)
        if not ok:
            return False
        F[i, 0], F[i, 1], F[i, 2], F[i, 3] = w00, w01, w10, w11
        if i + 1 < nb:
            lo = J[r + 2, r]
            up = J[r, r + 2]
            wmax = max(max(abs(w00), abs(w01)), max(abs(w10), abs(w11)))
            if abs(lo) * wmax > BLOCKTRI_GROWTH:
                return False
            F[i, 4], F[i, 5], F[i, 6], F[i, 7] = lo * w00, lo * w01, lo * w10, lo * w11
            F[i, 8], F[i, 9], F[i, 10], F[i, 11] = up * w00, up * w01, up * w10, up * w11
            c = lo * up
            p00, p01, p10, p11 = c * w00, c * w01, c * w10, c * w11
    return True


@njit(cache=True, inline="always")
def blocktri_solve(F, b, o, nb):
    r"""Solve with :func:`blocktri_factor`'s factors: ``b[o:o+2 nb]`` is overwritten.

    Forward :math:`z_0 = b_0`, :math:`z_{i+1} = b_{i+1} + G_i z_i`, keeping
    :math:`v_i = W_i z_i` in place of :math:`b_i`; back :math:`x_{nb-1} = v_{nb-1}`,
    :math:`x_i = v_i + H_i x_{i+1}`.
    """
    z0 = b[o]
    z1 = b[o + 1]
    for i in range(nb - 1):
        q = o + 2 * i
        n0 = b[q + 2] + F[i, 4] * z0 + F[i, 5] * z1
        n1 = b[q + 3] + F[i, 6] * z0 + F[i, 7] * z1
        b[q] = F[i, 0] * z0 + F[i, 1] * z1
        b[q + 1] = F[i, 2] * z0 + F[i, 3] * z1
        z0 = n0
        z1 = n1
    last = nb - 1
    q = o + 2 * last
    x0 = F[last, 0] * z0 + F[last, 1] * z1
    x1 = F[last, 2] * z0 + F[last, 3] * z1
    b[q] = x0
    b[q + 1] = x1
    for i in range(nb - 2, -1, -1):
        q = o + 2 * i
        n0 = b[q] + F[i, 8] * x0 + F[i, 9] * x1
        n1 = b[q + 1] + F[i, 10] * x0 + F[i, 11] * x1
        b[q] = n0
        b[q + 1] = n1
        x0 = n0
        x1 = n1


stamp_cached(globals())  # recompiled when any kernel source changes (see _cache)
