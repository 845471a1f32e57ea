r"""Compiled model of N gels (and well-mixed water pools) for the integrator core.

The reduced channel generalised to a network (docs/networks.md §1). Node :math:`u` is a gel
(:math:`u < N`) or a water pool; for species :math:`c \in \{X, Y\}`,

.. math::

    \frac{dc_u}{d\tau} = r_u\,R_c(X_u, Y_u)
        + \frac{1}{V_u} \sum_{(u, v) \in \mathcal{E}} q_{uv}\,(c_v - c_u),

with, for a gel, :math:`V_u = a_u = a_0/((1-E_u)\Phi_u)` (its width) and
:math:`r_u = \kappa_u\Phi_u`, and for a pool :math:`V_u` its volume and :math:`r_u = 0`.
:math:`\Phi_u` is 1 or :math:`\Phi_\infty` for a free gel and the compression law's
:math:`\Phi^\mp(E_u)` for a held one, switched where :math:`Y_u` crosses :math:`Y^*`. The
exchange terms conserve :math:`\sum_u V_u c_u` (each edge moves what one node loses to the
other).

State ``y = (X_0, Y_0, X_1, Y_1, ...)`` in the node order the Python side chose (reverse
Cuthill-McKee, so that the Jacobian is banded with half-bandwidth ``kl = 2 max |u - v|`` over
the edges: 2 for a row of gels); ``modes`` one entry per gel (0 swollen, 1 deswollen).

The strain schedule of every held gel is merged into one sequence of segments; the core's
``seg_E`` carries the segment's *index* and the tables in the workspace hold each gel's
coefficients per segment and mode. The core's stage matrix :math:`M = \mathrm{fac}\,I - J` is
factored by a banded LU with partial pivoting (:func:`band_factor`, LINPACK's ``gbfa``
scheme: row interchanges within the band, upper fill to ``kl + ku``), so a step costs
:math:`O(n\,k_l^2)`: linear in N for a row, dense only where the graph is (a star, a pool
without storage is given as a complete graph). A chain (``kl = 2``) is factored by 2x2
block Thomas elimination instead (:func:`factor`), with the banded LU as its fallback.

Workspace ``ws`` (:func:`workspace`): ``(J, M, piv, dinv, ints, eu, ev, eq, cur_r, cur_w,
seg_r, seg_w, seg_phi, seg_strain)``; ``ints = (N gels, nodes, kl, segment, factors)``;
``M`` holds the banded LU's factors or a chain's block Thomas ones (:func:`factor`).
"""

from __future__ import annotations

import functools
import sys
from typing import Any

import numpy as np
from numba import njit

from hgchan.channel import _jit
from hgchan.channel import _rodas as core
from hgchan.channel._cache import stamp_cached
from hgchan.channel._linalg import blocktri_factor, blocktri_solve
from hgchan.physics import kinetics

P_A, P_B, P_YS, P_NOISE = range(4)
N_PARAMS = 4
INT_GELS, INT_NODES, INT_KL, INT_SEG, INT_LU = range(5)
LU_SINGULAR, LU_BAND, LU_BLOCKTRI = -1, 0, 1  # ints[INT_LU]: the factors in the workspace

OK, FAIL_NAN, FAIL_NEGATIVE, FAIL_CHATTER = (core.OK, core.FAIL_NAN, core.FAIL_NEGATIVE,
                                             core.FAIL_CHATTER)
N_WHICH = 1  # the threshold only (no Filippov sliding in the network model)
#: the core's step and event location are called by their symbol (``_jit.unlinked``, read
#: by ``_rodas.specialise``), and so are the Jacobian, the factorisation, the switch, the
#: segment start, the kick and the record: numba would link each into every compiled
#: caller and compile it again there. The right-hand side, the solve and the event, called
#: several times in every step and short, stay linked (inlinable). First compile of
#: ``chain-3`` (one profiled run each, numba's compile events, December 2026): 11.9 s of
#: CPU before, 9.2 s after (docs/networks.md §8)
UNLINKED_CORE = True
#: no reference counting, here or in the core (``_rodas``, module docstring): every
#: function here binds the 15-array workspace, and numba emitted an increment and a
#: decrement of each of its arrays wherever it is bound (borrowed at run time, so they did
#: nothing but cost compile time); the workspace ends with the core's scratch, and nothing
#: here allocates
CORE_NO_NRT = True
internal = functools.partial(_jit.internal, _nrt=False)
unlinked = functools.partial(_jit.unlinked, _nrt=False)

_rates = njit(cache=True, inline="always")(kinetics.brusselator_rates)
_jac_entries = njit(cache=True, inline="always")(kinetics.brusselator_jacobian_entries)
_propensities = njit(cache=True, inline="always")(kinetics.propensities)
_langevin = njit(cache=True, inline="always")(kinetics.langevin_kick)


@internal
def rhs(y, p, modes, out, ws):
    """Reaction in every gel, exchange along every edge (module docstring)."""
    ints, eu, ev, eq, cur_r, cur_w = ws[4], ws[5], ws[6], ws[7], ws[8], ws[9]
    n_gels = ints[INT_GELS]
    n_nodes = ints[INT_NODES]
    A = p[P_A]
    B = p[P_B]
    for u in range(n_gels):
        r = cur_r[u, modes[u]]
        rx, ry = _rates(y[2 * u], y[2 * u + 1], A, B)
        out[2 * u] = r * rx
        out[2 * u + 1] = r * ry
    for u in range(n_gels, n_nodes):
        out[2 * u] = 0.0
        out[2 * u + 1] = 0.0
    for e in range(eu.shape[0]):
        u = eu[e]
        v = ev[e]
        q = eq[e]
        wu = cur_w[u, modes[u]] if u < n_gels else cur_w[u, 0]
        wv = cur_w[v, modes[v]] if v < n_gels else cur_w[v, 0]
        dx = y[2 * v] - y[2 * u]
        dy = y[2 * v + 1] - y[2 * u + 1]
        out[2 * u] += q * wu * dx
        out[2 * u + 1] += q * wu * dy
        out[2 * v] -= q * wv * dx
        out[2 * v + 1] -= q * wv * dy


@unlinked
def jacobian(y, p, modes, ws):
    """The analytic Jacobian. Only the entries of the diagonal blocks and of the edges are
    written (each assigned before it is summed into): the rest of ``J`` keeps the zeros of
    :func:`workspace` (the pattern is the graph's, fixed), without a pass over the band."""
    J, ints, eu, ev, eq, cur_r, cur_w = ws[0], ws[4], ws[5], ws[6], ws[7], ws[8], ws[9]
    n_gels = ints[INT_GELS]
    A = p[P_A]
    B = p[P_B]
    for u in range(n_gels):
        r = cur_r[u, modes[u]]
        a, b, c, d = _jac_entries(y[2 * u], y[2 * u + 1], A, B)
        J[2 * u, 2 * u] = r * a
        J[2 * u, 2 * u + 1] = r * b
        J[2 * u + 1, 2 * u] = r * c
        J[2 * u + 1, 2 * u + 1] = r * d
    for u in range(n_gels, ints[INT_NODES]):  # a pool: exchange only
        J[2 * u, 2 * u] = 0.0
        J[2 * u + 1, 2 * u + 1] = 0.0
    for e in range(eu.shape[0]):
        for s in range(2):
            J[2 * eu[e] + s, 2 * ev[e] + s] = 0.0
            J[2 * ev[e] + s, 2 * eu[e] + s] = 0.0
    for e in range(eu.shape[0]):
        u = eu[e]
        v = ev[e]
        q = eq[e]
        wu = q * (cur_w[u, modes[u]] if u < n_gels else cur_w[u, 0])
        wv = q * (cur_w[v, modes[v]] if v < n_gels else cur_w[v, 0])
        for s in range(2):
            iu = 2 * u + s
            iv = 2 * v + s
            J[iu, iu] -= wu
            J[iu, iv] += wu
            J[iv, iv] -= wv
            J[iv, iu] += wv


@njit(cache=True, inline="always")
def band_factor(M, piv, dinv, n, kl):
    """LU with partial pivoting of the band matrix in ``M`` (half-bandwidths ``kl`` below
    and above; the upper fill reaches ``2 kl``), in place, LINPACK ``gbfa`` order: the
    multipliers stay where they were computed and :func:`band_solve` applies the
    interchanges step by step. ``dinv`` gets the reciprocals of the pivots (the solve
    multiplies by them). False if a pivot is exactly zero."""
    for k in range(n):
        last_row = min(n - 1, k + kl)
        pk = k
        big = abs(M[k, k])
        for i in range(k + 1, last_row + 1):
            if abs(M[i, k]) > big:
                big = abs(M[i, k])
                pk = i
        piv[k] = pk
        last_col = min(n - 1, k + 2 * kl)
        if pk != k:
            for j in range(k, last_col + 1):
                tmp = M[k, j]
                M[k, j] = M[pk, j]
                M[pk, j] = tmp
        d = M[k, k]
        if d == 0.0:
            return False
        dinv[k] = 1.0 / d
        for i in range(k + 1, last_row + 1):
            lik = M[i, k] / d
            M[i, k] = lik
            if lik != 0.0:
                for j in range(k + 1, last_col + 1):
                    M[i, j] -= lik * M[k, j]
    return True


@njit(cache=True, inline="always")
def band_solve(M, piv, dinv, b, o, n, kl):
    r"""Solve with :func:`band_factor`'s factors: ``b[o:o+n]`` is overwritten.

    The back substitution :math:`x_i = (b_i - \sum_{j>i} U_{ij} x_j) / U_{ii}` sums the
    far terms first and multiplies by the pivot's reciprocal, so that each row waits on
    its neighbour's :math:`x_{i+1}` for one multiply-add and one multiply only (the
    solve is a chain of dependent rows, six per step: 0.94 -> 0.81 us at N = 32, the
    solution unchanged to round-off).
    """
    for k in range(n):
        pk = piv[k]
        if pk != k:
            tmp = b[o + k]
            b[o + k] = b[o + pk]
            b[o + pk] = tmp
        bk = b[o + k]
        if bk != 0.0:
            for i in range(k + 1, min(n, k + kl + 1)):
                b[o + i] -= M[i, k] * bk
    for i in range(n - 1, -1, -1):
        acc = 0.0
        for j in range(min(n - 1, i + 2 * kl), i, -1):
            acc += M[i, j] * b[o + j]
        b[o + i] = (b[o + i] - acc) * dinv[i]


@unlinked
def factor(ws, fac):
    """Factor :math:`M = \\mathrm{fac}\\,I - J`. A chain (``kl <= 2``: every edge joins
    neighbours in node order, so J is block tridiagonal in 2x2 blocks, its off-diagonal
    blocks multiples of the identity) by the block Thomas elimination
    (:func:`hgchan.channel._linalg.blocktri_factor`, read from J itself: at N = 32 the
    factors take 0.44 us instead of the band LU's 1.7 and a solve 0.24 instead of 0.90,
    measured in a loop); any other graph, or a chain whose blocks
    are not dominant enough to eliminate without interchanges, by the banded LU: M built
    in the band of ``M`` (its fill region zeroed), then :func:`band_factor`.
    ``ints[INT_LU]`` says which factors the workspace holds."""
    J, M, piv, dinv, ints = ws[0], ws[1], ws[2], ws[3], ws[4]
    n = 2 * ints[INT_NODES]
    kl = ints[INT_KL]
    if kl <= 2 and blocktri_factor(J, fac, M, ints[INT_NODES]):
        ints[INT_LU] = LU_BLOCKTRI
        return
    for i in range(n):
        for j in range(max(0, i - kl), min(n, i + 2 * kl + 1)):
            M[i, j] = -J[i, j] if j <= i + kl else 0.0
        M[i, i] += fac
    if band_factor(M, piv, dinv, n, kl):
        ints[INT_LU] = LU_BAND
    else:
        ints[INT_LU] = LU_SINGULAR  # the solve returns nan, the step is rejected


@internal
def solve(ws, b, o, fac):
    M, piv, dinv, ints = ws[1], ws[2], ws[3], ws[4]
    n = 2 * ints[INT_NODES]
    lu = ints[INT_LU]
    if lu == LU_BLOCKTRI:
        blocktri_solve(M, b, o, ints[INT_NODES])
    elif lu == LU_BAND:
        band_solve(M, piv, dinv, b, o, n, ints[INT_KL])
    else:
        for i in range(n):
            b[o + i] = np.nan


error_norm = core.rms_error_norm


@internal
def event(y, p, modes, gel, which, ws):
    """The threshold of ``gel`` in the direction its mode watches (fires where >= 0)."""
    g = y[2 * gel + 1] - p[P_YS]
    return g if modes[gel] == 0 else -g


@unlinked
def switch(y, p, modes, gel, which, t, merge_tol, ws, f, swt, swn, evt, evi, nev):
    """Switch ``gel``, and with it every gel on or within ``merge_tol`` of its own
    threshold and heading across it (identical gels cross together)."""
    n_gels = ws[4][INT_GELS]
    rhs(y, p, modes, f, ws)
    for u in range(n_gels):
        if u == gel:
            continue
        g = event(y, p, modes, u, which, ws)  # which = 0 (int64: one compiled event)
        rate = f[2 * u + 1] if modes[u] == 0 else -f[2 * u + 1]
        if g >= 0.0 or (rate > 0.0 and -g <= rate * merge_tol):
            modes[u] = 1 - modes[u]
            kind = core.EV_DESWELL if modes[u] == 1 else core.EV_RESWELL
            nev = core.log_event(evt, evi, nev, t, u, kind, 1)
            if core.note_switch(swt, swn, u, t):
                return nev, FAIL_CHATTER, 2 * u + 1
            if nev >= evt.shape[0] - 1:  # the core's margin is per step: stop short
                break
    modes[gel] = 1 - modes[gel]
    kind = core.EV_DESWELL if modes[gel] == 1 else core.EV_RESWELL
    nev = core.log_event(evt, evi, nev, t, gel, kind, 0)
    if core.note_switch(swt, swn, gel, t):
        return nev, FAIL_CHATTER, 2 * gel + 1
    return nev, OK, -1


@unlinked
def begin_segment(y, p, modes, E, lo, hi, first, ws):
    """Segment ``int(E)`` of the merged strain schedule: every gel's coefficients."""
    ints, cur_r, cur_w, seg_r, seg_w = ws[4], ws[8], ws[9], ws[10], ws[11]
    k = int(E)
    ints[INT_SEG] = k
    for u in range(cur_r.shape[0]):
        for m in range(2):
            cur_r[u, m] = seg_r[k, u, m]
            cur_w[u, m] = seg_w[k, u, m]
    return OK, -1, False


@unlinked
def kick(y, p, modes, h, ws):
    r"""Chemical Langevin increment over a step ``h``, gel by gel in kernel order (the
    two-gel kernel's :func:`hgchan.channel._reduced_kernel.kick`, for N gels).

    Reaction :math:`j` of gel :math:`u` (propensity :math:`r_u a_j`, stoichiometry
    :data:`hgchan.physics.kinetics.STOICHIOMETRY`) adds
    :math:`\nu_j\,\sigma\,a_u^{-1/2}\sqrt{r_u a_j h}\,\xi_j`: ``chemical_noise``
    :math:`\sigma` over the square root of the gel's width (fewer molecules in a smaller
    gel). A pool holds no reaction and gets no kick. Concentrations are reflected at zero.
    """
    ints, cur_r, cur_w = ws[4], ws[8], ws[9]
    A = p[P_A]
    B = p[P_B]
    for u in range(ints[INT_GELS]):
        r = cur_r[u, modes[u]]
        sig = p[P_NOISE] * np.sqrt(cur_w[u, modes[u]]) * np.sqrt(h)  # cur_w = 1/a_u
        X = y[2 * u]
        Y = y[2 * u + 1]
        a1, a2, a3, a4 = _propensities(X, Y, A, B)
        y[2 * u], y[2 * u + 1] = _langevin(X, Y, a1, a2, a3, a4, r, sig)


check = core.check_concentrations


@unlinked
def record(t, y, p, modes, ws, rec, i):
    """Row ``(t, y..., Phi_0 .. Phi_{N-1}, E_0 .. E_{N-1})``."""
    ints, seg_phi, seg_strain = ws[4], ws[12], ws[13]
    n = y.shape[0]
    n_gels = ints[INT_GELS]
    k = ints[INT_SEG]
    rec[i, 0] = t
    for j in range(n):
        rec[i, 1 + j] = y[j]
    for u in range(n_gels):
        rec[i, 1 + n + u] = seg_phi[k, u, modes[u]]
        rec[i, 1 + n + n_gels + u] = seg_strain[k, u]


def workspace(n_gels: int, n_nodes: int, kl: int, edges: tuple, tables: tuple) -> tuple:
    """Scratch and model arrays of :func:`advance` (module docstring), the last the core's
    own (``CORE_NO_NRT``). ``edges`` is
    ``(eu, ev, eq)`` in node order; ``tables`` is ``(seg_r, seg_w, seg_phi, seg_strain)``
    with shapes ``(segments, nodes, 2)`` ×3 and ``(segments, nodes)``."""
    n = 2 * n_nodes
    eu, ev, eq = (np.ascontiguousarray(edges[0], dtype=np.int64),
                  np.ascontiguousarray(edges[1], dtype=np.int64),
                  np.ascontiguousarray(edges[2], dtype=float))
    seg_r, seg_w, seg_phi, seg_strain = (np.ascontiguousarray(a, dtype=float) for a in tables)
    ints = np.array([n_gels, n_nodes, kl, 0, LU_SINGULAR], dtype=np.int64)
    # M: the band LU's n x n, or a chain's block Thomas factors in its first rows (12 each)
    return (np.zeros((n, n)), np.zeros((n, max(n, 12))), np.zeros(n, dtype=np.int64),
            np.zeros(n), ints, eu, ev, eq, seg_r[0].copy(), seg_w[0].copy(), seg_r, seg_w,
            seg_phi, seg_strain, np.empty(11 * n))


step, advance, advance_noisy = core.specialise(sys.modules[__name__])
"""The core (:mod:`hgchan.channel._rodas`) compiled with this model."""


def ahead_plan() -> list[tuple[Any, tuple]]:
    """What a helper process compiles while the first run compiles :func:`advance`
    (:mod:`hgchan.channel._ahead`): the step and the event location, with the argument
    types of their calls in the core (they do not depend on the number of gels). Without a
    helper they are a quarter of the first compile and half of the core's (step 4.4 s,
    location 7.9 s, advance 13.4 s of 49 s, measured function by function on a loaded
    machine); ``advance`` reaches
    them after the event, switch, segment and record functions. test_ahead checks the
    signatures against a run.
    """
    from numba import typeof, types

    edges = (np.array([0, 1]), np.array([1, 2]), np.array([1.0, 1.0]))
    tables = (np.zeros((1, 3, 2)), np.zeros((1, 3, 2)), np.ones((1, 3, 2)), np.zeros((1, 3)))
    vec, ivec = typeof(np.zeros(6)), typeof(np.zeros(3, dtype=np.int64))
    ws = typeof(workspace(3, 3, 2, edges, tables))
    locate = advance.py_func.__globals__["model_locate"]
    i64 = types.int64
    return [(step, (vec, types.float64, vec, ivec, ws, vec, vec, vec, vec)),
            (locate, (vec, vec, types.float64, i64, i64, types.BooleanLiteral(False), vec,
                      ivec, ws, vec, vec, vec, vec, vec, vec))]

stamp_cached(globals())  # recompiled when any kernel source changes (see _cache)
