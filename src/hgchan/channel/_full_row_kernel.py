r"""Compiled core of the full model of N gels in a row: gel | water | gel | ... | gel, 1-D.

The two-gel full kernel (:mod:`hgchan.channel._full_kernel`) generalised to ``2N - 1``
subdomains; :mod:`hgchan.channel.full_row` wraps it. The container :math:`0 \le x \le L`
holds gel 0 on :math:`[0, a_0]`, water 0, gel 1 on :math:`[l_1, l_1 + a_1]`, ..., and gel
N-1 on :math:`[L - a_{N-1}, L]`: the end gels touch a wall, each interior gel has two
moving interfaces. Each subdomain ``d`` (even: gel ``d/2``, odd: water ``(d-1)/2``) is
mapped onto ``n`` cells of width :math:`w_d/n` (front fixing). Interface ``j`` lies between
subdomains ``j`` and ``j+1`` and moves at :math:`v_j`; a face at the fraction
:math:`\xi` of subdomain ``d`` moves at :math:`(1-\xi)\,v_{d-1} + \xi\,v_d` (the walls at
rest).

State: per cell ``k`` the amounts :math:`M^X_k = X_k\Delta x_k`, :math:`M^Y_k = Y_k\Delta x_k`,
:math:`U_k = \Phi_k\Delta x_k` (zero in the water), interleaved, then the gel widths
:math:`a_0 .. a_{N-1}`, then the left edges :math:`l_1 .. l_{N-2}` of the interior gels
(``2N - 2`` geometric unknowns). For two gels this is the two-gel kernel's state exactly
(:math:`a_1, a_2`), and the computation is the same to the last bit (tested). Per cell

.. math::

    \frac{dM_k}{d\tau} = G_{k-1/2} - G_{k+1/2} + \Delta x_k\,\kappa_g\,\rho(\Phi_k)\,R(c_k),
    \qquad G = -D\,\partial_x c - v\,c,

with :math:`D = 1/Da` in the gels, :math:`\ell^2/(\delta\,Da)` in the water (``ell`` the
scene's, as in the two-gel model), harmonic-mean diffusivity at every interface, the
grid-motion flux with the face average (second order), no flux at the two walls; the polymer the same with :math:`D = 1/Da` and
no flux through any interface. Every interface moves so that no polymer crosses it,

.. math::

    \dot x_j = -\frac{1}{Da\,\Phi_{eq,g}}\,\partial_x\Phi\big|_{x_j},

the gradient one-sided in gel ``g`` (second order through :math:`\Phi_{eq,g}` and the two
nearest cell averages), so :math:`\dot a_g = \dot x_{2g} - \dot x_{2g-1}` and
:math:`\dot l_g = \dot x_{2g-1}`.

Gels: one switching mode per gel (0 swollen, 1 deswollen, 2 sliding). A gel's switching
value is Y on its interface (an end gel) or the mean of Y on its two interfaces (an
interior gel; its one :math:`\Phi_{eq}` applies at both). Free gels have
:math:`\Phi_{eq} \in \{1, \Phi_\infty\}`; held gels (senders, relays) the compression law's
:math:`\Phi^\mp(E_g)` of their own strain. A strain step is undrained (as gel 2 of the
two-gel model): the gel keeps Φ and its concentrations, its width scales by
:math:`(1-E_{old})/(1-E_{new})` (an end gel at its wall, an interior gel about its centre)
and the adjacent water gives up the width at unchanged concentration. Schmitt band,
sliding and merging of coincident switches as in the two-gel kernel.

Linear algebra: 3x3 blocks per cell, block tridiagonal (closed form, as the two-gel
kernel's :func:`~hgchan.channel._full_kernel.cell_blocks`), plus a border of rank
:math:`4(N-1)`: one column per geometric unknown (differences of the right-hand side at
fixed interface velocities) and one per interface velocity (exact: the right-hand side is
affine in them). Its rows are unit rows and the velocities' gradients, each stored sparse
(a velocity depends on a dozen unknowns). Block Thomas and Woodbury: :math:`O(n N)` per
stage for a row of a few gels. One approximation: with advection on, a sliding interior
gel's :math:`\Phi_{eq}` depends on Y at its far interface too, outside the band; the cell
blocks keep the near interface's half of it only (the step control sees the rest).
"""

from __future__ import annotations

import functools
import sys
from typing import Any

import numba
import numpy as np

from hgchan.channel import _jit
from hgchan.channel import _rodas as core
from hgchan.channel._cache import stamp_cached
from hgchan.channel._full_kernel import block_solve as _block_solve2
from hgchan.channel._full_kernel import factor_cells
from hgchan.channel._full_kernel import kick_cell as _kick_cell
from hgchan.channel._full_kernel import block_lu_factor as _lu_factor
from hgchan.channel._linalg import lu_solve
from hgchan.physics import kinetics

# scalar parameters, then per gel (kappa, phi_eq low, phi_eq high, strain)
(P_A, P_B, P_YS, P_RATELAW, P_DG, P_DW, P_L, P_N, P_NG, P_ADVECT, P_CATWATER, P_SLIDEW,
 P_BAND, P_SLIDEWIN, P_NOISE) = range(15)
N_SCALARS = 15
G_KAPPA, G_LO, G_HI, G_E = range(4)
N_PER_GEL = 4

OK, FAIL_NAN, FAIL_NEGATIVE, FAIL_CHATTER, FAIL_GEOMETRY = (
    core.OK, core.FAIL_NAN, core.FAIL_NEGATIVE, core.FAIL_CHATTER, core.FAIL_GEOMETRY)
EV_DESWELL, EV_RESWELL, EV_SLIDE_IN, EV_SLIDE_OUT = (
    core.EV_DESWELL, core.EV_RESWELL, core.EV_SLIDE_IN, core.EV_SLIDE_OUT)
N_WHICH = 2  # event 0: the threshold (or a sliding gel's upper exit); 1: the lower exit
W_MAX = 12  # most unknowns one interface velocity depends on (its sparse gradient row)
#: an int64 zero for a constant index argument: a literal 0 compiles the callee a second
#: time, for the type Literal[int](0) (rhs_v_part, sub_width, interface_Y: about 1.7 s of
#: the first compile, measured in December 2026)
I0 = np.int64(0)

#: numpy's error model for every function compiled here: a float division by zero gives an
#: inf or a nan instead of raising, and the core's checks stop the run (``check_state``'s
#: ``FAIL_NAN``, or a step rejected down to ``hmin``): a NumericalError either way.
#: numba's default, Python's, tests the divisor of every division and gives each its own
#: path that raises ``ZeroDivisionError``: this kernel divides by cell widths, resistances
#: and polymer fractions in every loop, and those paths were about a quarter of LLVM's time
#: in the first compile (one cold run each way, December 2026: 51 s against 72 s of
#: LLVM's pass timings under load). A run that divides by no zero computes the same numbers
#: to the bit either way (IEEE division; test_full_row's row of two against the two-gel
#: kernel, which keeps Python's model). The two-gel kernel's helpers called here
#: (``factor_cells`` ...) and the rate laws shared with it set neither the error model nor
#: ``_nrt``: numba compiles a callee that leaves an option unset with its first compiled
#: caller's (``Flags.inherit_if_not_set``), and the disk cache keeps that variant under the
#: same key. The numbers are the same either way (they divide by no zero and allocate
#: nothing; the row of two against the two-gel kernel in test_full_row).
njit = functools.partial(numba.njit, error_model="numpy")
unlinked = functools.partial(_jit.unlinked, error_model="numpy", _nrt=False)
#: every function compiled here is called by its symbol (``unlinked``), and so are the
#: core's step and event location (``_rodas.specialise``): numba links the code of every
#: callee into each compiled caller and compiles it again there, which was 78 % of LLVM's
#: time in the first compile (docs/performance.md, "Cold compile of the full row kernel")
UNLINKED_CORE = True
#: no reference counting in the core or here (``_nrt=False``; ``_rodas``, module
#: docstring): the workspace ends with the core's scratch, and nothing here allocates.
#: numba emitted an increment and a decrement of each of the workspace's 25 arrays wherever
#: the tuple is bound; borrowed at run time they did nothing, but in a cold
#: ``chain-3-full`` they were a third of the LLVM IR (102 574 instructions, now 68 582;
#: ``advance`` 27 264, now 12 541)
CORE_NO_NRT = True

_rates = numba.njit(cache=True)(kinetics.brusselator_rates)  # shared with _full_kernel
_jac_entries = numba.njit(cache=True, inline="always")(kinetics.brusselator_jacobian_entries)

# summary row: t, then per gel (width, mean X, mean Y, mean Phi, switching Y, strain)
R_WIDTH, R_X, R_Y, R_PHI, R_YSW, R_E = range(6)
N_ROW = 6


@njit(cache=True, inline="always")
def gel_param(p, g, field):
    return p[N_SCALARS + N_PER_GEL * g + field]


@njit(cache=True, inline="always")
def _geo0(p):
    """Index of the first geometric unknown (after the 3 amounts of every cell)."""
    return 3 * int(p[P_N]) * (2 * int(p[P_NG]) - 1)


@njit(cache=True, inline="always")
def _left(y, p, g):
    """Left edge of gel g."""
    ng = int(p[P_NG])
    if g == 0:
        return 0.0
    if g == ng - 1:
        return p[P_L] - y[_geo0(p) + g]
    return y[_geo0(p) + ng + g - 1]


@unlinked
def sub_width(y, p, d):
    """Width of subdomain d (even: gel d/2, odd: the water after gel (d-1)/2); for two gels
    the same floating-point expressions as the two-gel kernel."""
    g0 = _geo0(p)
    if d % 2 == 0:
        return y[g0 + d // 2]
    ng = int(p[P_NG])
    w = (d - 1) // 2
    lft = _left(y, p, w) + y[g0 + w]
    if w == ng - 2:
        return (p[P_L] - lft) - y[g0 + ng - 1]
    return y[g0 + ng + w] - lft


@njit(cache=True, inline="always")
def _diff(p, d):
    return p[P_DG] if d % 2 == 0 else p[P_DW]


@unlinked
def interface_Y(y, p, j):
    """Y on interface j (between subdomains j and j+1), the flux-continuous face value."""
    n = int(p[P_N])
    dxl = sub_width(y, p, j) / n
    dxr = sub_width(y, p, j + 1) / n
    kl = (j + 1) * n - 1
    yl = y[3 * kl + 1] / dxl
    yr = y[3 * (kl + 1) + 1] / dxr
    gl = _diff(p, j) / (0.5 * dxl)
    gr = _diff(p, j + 1) / (0.5 * dxr)
    return (gl * yl + gr * yr) / (gl + gr)


@unlinked
def switch_Y(y, p, g):
    """The value gel g switches on: Y on its interface, the mean of both for an interior gel."""
    ng = int(p[P_NG])
    if g == 0:
        return interface_Y(y, p, I0)
    if g == ng - 1:
        return interface_Y(y, p, 2 * ng - 3)
    return 0.5 * (interface_Y(y, p, 2 * g - 1) + interface_Y(y, p, 2 * g))


@unlinked
def phi_eq(y, p, g, mode):
    """Interface equilibrium polymer fraction of gel g (0 swollen, 1 deswollen, 2 the
    sliding ramp across :math:`Y^*(1 \\pm w)`)."""
    lo = gel_param(p, g, G_LO)
    hi = gel_param(p, g, G_HI)
    if mode == 0:
        return lo
    if mode == 1:
        return hi
    w = p[P_SLIDEW] * p[P_YS]
    s = (switch_Y(y, p, g) - p[P_YS]) / w
    s = min(1.0, max(-1.0, s))
    return lo + (hi - lo) * 0.5 * (1.0 + s)


@unlinked
def velocity(y, p, modes, j):
    """Velocity of interface j from the polymer gradient in its gel (no polymer crosses)."""
    n = int(p[P_N])
    dg = p[P_DG]
    if j % 2 == 0:  # the right edge of gel j/2
        g = j // 2
        dx = sub_width(y, p, 2 * g) / n
        k = (2 * g + 1) * n - 1
        f0 = phi_eq(y, p, g, modes[g])
        f1 = y[3 * k + 2] / dx
        f2 = y[3 * (k - 1) + 2] / dx
        grad = (6.0 * f0 - 7.0 * f1 + f2) / (2.0 * dx)
        return -dg * grad / f0
    g = (j + 1) // 2  # the left edge of gel g
    dx = sub_width(y, p, 2 * g) / n
    k = 2 * g * n
    g0 = phi_eq(y, p, g, modes[g])
    g1 = y[3 * k + 2] / dx
    g2 = y[3 * (k + 1) + 2] / dx
    grad = (7.0 * g1 - 6.0 * g0 - g2) / (2.0 * dx)
    return -(dg * grad / g0)


@unlinked
def velocities(y, p, modes, v):
    for j in range(v.shape[0]):
        v[j] = velocity(y, p, modes, j)


@njit(cache=True, inline="always")
def _face(p, v, d, i, n, nd, dxl_d, dxr):
    """Face ``d n + i`` (i = 0: the interface before subdomain d): its cells L and R, the
    left cell's width, its velocity and the diffusive resistance between the two cell
    centres (half a cell each, in series)."""
    dxl = dxl_d if i == 0 else dxr
    v_f = _face_v(v, d, i / n, nd)
    res = 0.5 * dxl / (_diff(p, d - 1) if i == 0 else _diff(p, d)) + 0.5 * dxr / _diff(p, d)
    return d * n + i - 1, d * n + i, dxl, v_f, res


@njit(cache=True, inline="always")
def _face_v(v, d, xi, nd):
    """Velocity of the face at fraction xi of subdomain d."""
    vl = v[d - 1] if d > 0 else 0.0
    vr = v[d] if d < nd - 1 else 0.0
    return (1.0 - xi) * vl + xi * vr


@unlinked
def _polymer_neighbours(y, p, modes, k, g, phi, dx):
    """Polymer concentrations ``(phl, phh)`` on either side of cell k of gel g for the
    interstitial flux (mirror at a wall, phi_eq at an interface), and what they depend on:
    ``lnb``/``hnb`` (the neighbour cell), ``dl``/``dh`` (this cell, per unit phi),
    ``el``/``eh`` (phi_eq)."""
    n = int(p[P_N])
    ng = int(p[P_NG])
    k0 = 2 * g * n
    lnb = hnb = False
    dl = dh = el = eh = 0.0
    if k > k0:
        phl = y[3 * (k - 1) + 2] / dx
        lnb = True
    elif g == 0:
        phl = phi
        dl = 1.0
    else:
        phl = 2.0 * phi_eq(y, p, g, modes[g]) - phi
        dl = -1.0
        el = 2.0
    if k < k0 + n - 1:
        phh = y[3 * (k + 1) + 2] / dx
        hnb = True
    elif g == ng - 1:
        phh = phi
        dh = 1.0
    else:
        phh = 2.0 * phi_eq(y, p, g, modes[g]) - phi
        dh = -1.0
        eh = 2.0
    return phl, phh, lnb, hnb, dl, dh, el, eh


@unlinked
def rhs_v(y, p, modes, v, out):
    """Right-hand side with the interface velocities ``v`` given (fixed for the Jacobian)."""
    ng = int(p[P_NG])
    rhs_v_part(y, p, modes, v, out, I0, 2 * ng - 2)
    g0 = _geo0(p)
    for g in range(ng):
        if g == 0:
            out[g0] = v[0]
        elif g == ng - 1:
            out[g0 + g] = -v[2 * ng - 3]
        else:
            out[g0 + g] = v[2 * g] - v[2 * g - 1]
            out[g0 + ng + g - 1] = v[2 * g - 1]


@unlinked
def rhs_v_part(y, p, modes, v, out, d_lo, d_hi):
    """The cells' rates of :func:`rhs_v` in subdomains ``d_lo .. d_hi`` only (the faces
    bounding that range included, so those cells are complete; the cells just outside get
    partial sums, the rest is not touched). The same operations in the same order as over
    the whole row, so a geometric column of the Jacobian by differences is exact zero
    outside the subdomains its unknown moves, and the same to the bit inside."""
    n = int(p[P_N])
    ng = int(p[P_NG])
    nd = 2 * ng - 1
    nc = n * nd
    A = p[P_A]
    B = p[P_B]
    dg = p[P_DG]
    for i in range(max(0, 3 * (d_lo * n - 1)), min(3 * nc, 3 * ((d_hi + 1) * n + 1))):
        out[i] = 0.0
    for d in range(d_lo, d_hi + 1):
        dx = sub_width(y, p, d) / n
        if d % 2 == 0:
            g = d // 2
            kap = gel_param(p, g, G_KAPPA)
            dxm = sub_width(y, p, d - 1) / n if d > 0 else dx
            dxp = sub_width(y, p, d + 1) / n if d < nd - 1 else dx
            for k in range(d * n, (d + 1) * n):
                rx, ry = _rates(y[3 * k] / dx, y[3 * k + 1] / dx, A, B)
                phi = y[3 * k + 2] / dx
                rate = kap * (phi if p[P_RATELAW] == 0.0 else 1.0)
                out[3 * k] += dx * rate * rx
                out[3 * k + 1] += dx * rate * ry
                if p[P_ADVECT] != 0.0:
                    lo = k - 1
                    hi = k + 1
                    phl, phh = _polymer_neighbours(y, p, modes, k, g, phi, dx)[:2]
                    q = dg * (phh - phl) / (2.0 * dx) / phi
                    for s in range(2):
                        cl = y[3 * lo + s] / (dx if lo >= d * n else dxm) if lo >= 0 \
                            else y[3 * k + s] / dx
                        ch = y[3 * hi + s] / (dx if hi < (d + 1) * n else dxp) if hi < nc \
                            else y[3 * k + s] / dx
                        c0 = y[3 * k + s] / dx
                        grad = (c0 - cl) / dx if q > 0 else (ch - c0) / dx
                        out[3 * k + s] -= dx * q * grad
        elif p[P_CATWATER] != 0.0:
            for k in range(d * n, (d + 1) * n):
                rx, ry = _rates(y[3 * k] / dx, y[3 * k + 1] / dx, A, B)
                out[3 * k] += dx * rx
                out[3 * k + 1] += dx * ry
    # faces 1 .. nc-1 (0 and nc are the walls): those of d_lo .. d_hi and the one after
    dxr = sub_width(y, p, d_lo - 1) / n if d_lo > 0 else 0.0
    for d in range(d_lo, min(d_hi + 2, nd)):
        dxl_d = dxr  # subdomain d-1's cell width
        dxr = sub_width(y, p, d) / n
        in_gel = d % 2 == 0
        for i in range(n if d <= d_hi else 1):
            if d == 0 and i == 0:
                continue
            L, R, dxl, v_f, res = _face(p, v, d, i, n, nd, dxl_d, dxr)
            for s in range(2):
                cl = y[3 * L + s] / dxl
                cr = y[3 * R + s] / dxr
                G = -(cr - cl) / res - v_f * 0.5 * (cr + cl)  # face average
                out[3 * L + s] -= G
                out[3 * R + s] += G
            if in_gel and i > 0:
                pl = y[3 * L + 2] / dxl
                pr = y[3 * R + 2] / dxr
                # the grid-motion flux with the face average, as in the two-gel kernel
                H = -dg * (pr - pl) / (0.5 * (dxl + dxr)) - v_f * 0.5 * (pr + pl)
                out[3 * L + 2] -= H
                out[3 * R + 2] += H


@njit(cache=True)
def rate(y, p, modes, v, out):
    """The full right-hand side (interface velocities from the polymer gradients)."""
    velocities(y, p, modes, v)
    rhs_v(y, p, modes, v, out)


@njit(cache=True, inline="always")
def _fd_step(x):
    return 1.5e-8 * max(abs(x), 1e-6)


@unlinked
def velocity_columns(y, p, v, Ucol, ng_geo):
    r"""The border's velocity columns, :math:`\partial f/\partial v_j` of :func:`rhs_v`,
    exactly (it is affine in the velocities)."""
    n = int(p[P_N])
    ng = int(p[P_NG])
    nd = 2 * ng - 1
    g0 = 3 * n * nd
    nv = 2 * ng - 2
    for i in range(Ucol.shape[0]):
        for r in range(nv):
            Ucol[i, ng_geo + r] = 0.0
    dxr = sub_width(y, p, I0) / n
    for d in range(nd):
        dxl_d = dxr  # subdomain d-1's cell width
        dxr = sub_width(y, p, d) / n
        top = 3 if d % 2 == 0 else 2
        for i in range(n):
            f = d * n + i
            if f == 0:
                continue
            L = f - 1
            R = f
            dxl = dxl_d if i == 0 else dxr
            xi = i / n
            v_f = _face_v(v, d, xi, nd)
            tp = top if i > 0 else 2  # the interfaces carry no polymer
            for s in range(tp):
                up = 0.5 * (y[3 * R + s] / dxr + y[3 * L + s] / dxl)  # the face average
                if d > 0:
                    c = ng_geo + d - 1
                    Ucol[3 * L + s, c] += (1.0 - xi) * up
                    Ucol[3 * R + s, c] -= (1.0 - xi) * up
                if d < nd - 1:
                    c = ng_geo + d
                    Ucol[3 * L + s, c] += xi * up
                    Ucol[3 * R + s, c] -= xi * up
    for g in range(ng):
        if g == 0:
            Ucol[g0, ng_geo] = 1.0
        elif g == ng - 1:
            Ucol[g0 + g, ng_geo + 2 * ng - 3] = -1.0
        else:
            Ucol[g0 + g, ng_geo + 2 * g] = 1.0
            Ucol[g0 + g, ng_geo + 2 * g - 1] = -1.0
            Ucol[g0 + ng + g - 1, ng_geo + 2 * g - 1] = 1.0


@unlinked
def cell_blocks(y, p, modes, v, Dblk, Lblk, Ublk):
    r"""The block-tridiagonal part of the Jacobian: :math:`\partial f/\partial y` of
    :func:`rhs_v` over the cell amounts at fixed interface velocities and widths, in closed
    form (the two-gel kernel's :func:`~hgchan.channel._full_kernel.cell_blocks` per
    subdomain; tested against differences)."""
    n = int(p[P_N])
    ng = int(p[P_NG])
    nd = 2 * ng - 1
    nc = n * nd
    A = p[P_A]
    B = p[P_B]
    dg = p[P_DG]
    for k in range(nc):
        for r in range(3):
            for j in range(3):
                Dblk[k, r, j] = 0.0
                Lblk[k, r, j] = 0.0
                Ublk[k, r, j] = 0.0
    for d in range(nd):
        dx = sub_width(y, p, d) / n
        gel = d % 2 == 0
        if not gel and p[P_CATWATER] == 0.0:
            continue
        g = d // 2
        for k in range(d * n, (d + 1) * n):
            X = y[3 * k] / dx
            Y = y[3 * k + 1] / dx
            ja, jb, jc, jd = _jac_entries(X, Y, A, B)
            if not gel:
                Dblk[k, 0, 0] += ja
                Dblk[k, 0, 1] += jb
                Dblk[k, 1, 0] += jc
                Dblk[k, 1, 1] += jd
                continue
            phi = y[3 * k + 2] / dx
            kap = gel_param(p, g, G_KAPPA)
            if p[P_RATELAW] == 0.0:
                rate_ = kap * phi
                rx, ry = _rates(X, Y, A, B)
                Dblk[k, 0, 2] += kap * rx
                Dblk[k, 1, 2] += kap * ry
            else:
                rate_ = kap
            Dblk[k, 0, 0] += rate_ * ja
            Dblk[k, 0, 1] += rate_ * jb
            Dblk[k, 1, 0] += rate_ * jc
            Dblk[k, 1, 1] += rate_ * jd
            if p[P_ADVECT] != 0.0:
                _advection_blocks(y, p, modes, k, g, phi, dx, dg, Dblk, Lblk, Ublk)
    # faces: G = -(cr - cl)/res - v c_up, out[L] -= G, out[R] += G
    dxr = sub_width(y, p, I0) / n
    for d in range(nd):
        dxl_d = dxr  # subdomain d-1's cell width
        dxr = sub_width(y, p, d) / n
        in_gel = d % 2 == 0
        for i in range(n):
            if d == 0 and i == 0:
                continue
            L, R, dxl, v_f, res = _face(p, v, d, i, n, nd, dxl_d, dxr)
            gl = (1.0 / res - 0.5 * v_f) / dxl
            gr = (-1.0 / res - 0.5 * v_f) / dxr
            for sp in range(2):
                Dblk[L, sp, sp] -= gl
                Ublk[L, sp, sp] -= gr
                Lblk[R, sp, sp] += gl
                Dblk[R, sp, sp] += gr
            if in_gel and i > 0:
                den = 0.5 * (dxl + dxr)
                hl = (dg / den - 0.5 * v_f) / dxl
                hr = (-dg / den - 0.5 * v_f) / dxr
                Dblk[L, 2, 2] -= hl
                Ublk[L, 2, 2] -= hr
                Lblk[R, 2, 2] += hl
                Dblk[R, 2, 2] += hr


@unlinked
def _advection_blocks(y, p, modes, k, g, phi, dx, dg, Dblk, Lblk, Ublk):
    """The interstitial advection's entries of cell k of gel g (see :func:`cell_blocks`)."""
    n = int(p[P_N])
    ng = int(p[P_NG])
    nc = n * (2 * ng - 1)
    lo = k - 1
    hi = k + 1
    phl, phh, lnb, hnb, dl, dh, el, eh = _polymer_neighbours(y, p, modes, k, g, phi, dx)
    scale = dg / (2.0 * dx) / phi
    q = scale * (phh - phl)
    dq_k = (scale * (dh - dl) - q / phi) / dx
    dq_l = -scale / dx if lnb else 0.0
    dq_h = scale / dx if hnb else 0.0
    dq_eq = scale * (eh - el)
    # a sliding gel's phi_eq follows Y on its interface(s): the near interface's two cells
    eq_l = eq_r = 0.0
    j = -1
    if dq_eq != 0.0 and modes[g] == 2:
        w = p[P_SLIDEW] * p[P_YS]
        sl = (switch_Y(y, p, g) - p[P_YS]) / w
        if -1.0 < sl < 1.0:
            j = 2 * g - 1 if k == 2 * g * n and g > 0 else 2 * g  # the interface next to k
            dxa = sub_width(y, p, j) / n
            dxb = sub_width(y, p, j + 1) / n
            ga = _diff(p, j) / (0.5 * dxa)
            gb = _diff(p, j + 1) / (0.5 * dxb)
            plo = gel_param(p, g, G_LO)
            phi_hi = gel_param(p, g, G_HI)
            ramp = (phi_hi - plo) * 0.5 / w
            if 0 < g < ng - 1:
                ramp *= 0.5  # the mean of the two interfaces (the far half is left out)
            eq_l = ramp * ga / (ga + gb) / dxa
            eq_r = ramp * gb / (ga + gb) / dxb
    for sp in range(2):
        c0 = y[3 * k + sp] / dx
        if q > 0:
            if lo >= 0:
                dxn = sub_width(y, p, lo // n) / n
                grad = (c0 - y[3 * lo + sp] / dxn) / dx
                Dblk[k, sp, sp] -= q / dx
                Lblk[k, sp, sp] += q / dxn
            else:
                grad = 0.0
        else:
            if hi < nc:
                dxn = sub_width(y, p, hi // n) / n
                grad = (y[3 * hi + sp] / dxn - c0) / dx
                Dblk[k, sp, sp] += q / dx
                Ublk[k, sp, sp] -= q / dxn
            else:
                grad = 0.0
        m = -dx * grad
        Dblk[k, sp, 2] += m * dq_k
        if lnb:
            Lblk[k, sp, 2] += m * dq_l
        if hnb:
            Ublk[k, sp, 2] += m * dq_h
        if eq_l != 0.0 or eq_r != 0.0:
            # the interface's cells: (k, k+1) at a gel's right edge, (k-1, k) at its left
            if j == 2 * g:
                Dblk[k, sp, 1] += m * dq_eq * eq_l
                Ublk[k, sp, 1] += m * dq_eq * eq_r
            else:
                Lblk[k, sp, 1] += m * dq_eq * eq_l
                Dblk[k, sp, 1] += m * dq_eq * eq_r


@unlinked
def _velocity_support(p, j, widx):
    """The unknowns velocity j depends on, ascending: the polymer of its two gel cells, Y
    of the cells on the interfaces its gel switches on, and the geometric unknowns of its
    gel and the two neighbours (the widths of the gel and of the waters beside it)."""
    n = int(p[P_N])
    ng = int(p[P_NG])
    g0 = 3 * n * (2 * ng - 1)
    g = j // 2 if j % 2 == 0 else (j + 1) // 2
    cnt = 0
    # cells, ascending: polymer of the two gel cells, Y of the interface cells
    if j % 2 == 0:
        k = (2 * g + 1) * n - 1
        cells_u = (k - 1, k)
    else:
        k = 2 * g * n
        cells_u = (k, k + 1)
    lo_if = 2 * g - 1 if g > 0 else 2 * g
    hi_if = 2 * g if g < ng - 1 else 2 * g - 1
    # sorted in place in widx's first entries (at most 6 of W_MAX), then the repeats
    # dropped in place: the kept index never passes the one read
    tmp = widx
    m = 0
    tmp[m] = 3 * cells_u[0] + 2
    tmp[m + 1] = 3 * cells_u[1] + 2
    m += 2
    for jj in (lo_if, hi_if):
        kl = (jj + 1) * n - 1
        tmp[m] = 3 * kl + 1
        tmp[m + 1] = 3 * (kl + 1) + 1
        m += 2
        if lo_if == hi_if:
            break
    # insertion sort of the cell indices, dropping repeats
    for a in range(1, m):
        x = tmp[a]
        b = a - 1
        while b >= 0 and tmp[b] > x:
            tmp[b + 1] = tmp[b]
            b -= 1
        tmp[b + 1] = x
    for a in range(m):
        if cnt == 0 or widx[cnt - 1] != tmp[a]:
            widx[cnt] = tmp[a]
            cnt += 1
    # the geometric unknowns: widths of gels g-1 .. g+1, then their left edges
    for h in range(max(0, g - 1), min(ng, g + 2)):
        widx[cnt] = g0 + h
        cnt += 1
    for h in range(max(1, g - 1), min(ng - 1, g + 2)):
        widx[cnt] = g0 + ng + h - 1
        cnt += 1
    return cnt


@unlinked
def jacobian_blocks(y, p, modes, Dblk, Lblk, Ublk, Ucol, widx, wval, wcnt, f0, yp, fp, v):
    """Block-tridiagonal part (:func:`cell_blocks`, velocities fixed) and the border
    ``J = B + Ucol @ W``, W's rows sparse (``widx``, ``wval``, ``wcnt``); ``f0 = f(y)``."""
    n = int(p[P_N])
    ng = int(p[P_NG])
    g0 = 3 * n * (2 * ng - 1)
    ngeo = 2 * ng - 2
    ntot = y.shape[0]
    velocities(y, p, modes, v)
    rhs_v(y, p, modes, v, f0)
    cell_blocks(y, p, modes, v, Dblk, Lblk, Ublk)
    # geometric columns by differences (velocities fixed), over the subdomains each
    # unknown moves (a gel's width: the gel and the waters beside it; an interior gel's
    # left edge: those waters) and one more on each side
    nd = 2 * ng - 1
    for i in range(ntot):
        yp[i] = y[i]
    for r in range(ngeo):
        g = r if r < ng else r - ng + 1
        d_lo = max(0, 2 * g - 2)
        d_hi = min(nd - 1, 2 * g + 2)
        d = _fd_step(y[g0 + r])
        yp[g0 + r] = y[g0 + r] + d
        rhs_v_part(yp, p, modes, v, fp, d_lo, d_hi)
        for i in range(ntot):
            Ucol[i, r] = 0.0
        for i in range(3 * d_lo * n, 3 * (d_hi + 1) * n):
            Ucol[i, r] = (fp[i] - f0[i]) / d
        yp[g0 + r] = y[g0 + r]
    velocity_columns(y, p, v, Ucol, ngeo)
    # W: unit rows of the geometric unknowns, then each velocity's gradient
    for r in range(ngeo):
        widx[r, 0] = g0 + r
        wval[r, 0] = 1.0
        wcnt[r] = 1
    for j in range(ngeo):
        r = ngeo + j
        cnt = _velocity_support(p, j, widx[r])
        wcnt[r] = cnt
        for a in range(cnt):
            i = widx[r, a]
            d = _fd_step(y[i])
            yp[i] = y[i] + d
            wval[r, a] = (velocity(yp, p, modes, j) - v[j]) / d
            yp[i] = y[i]


@unlinked
def factor_blocks(fac, Dblk, Lblk, Ublk, Ucol, widx, wval, wcnt, Fd, Gl, piv, Z, C, cpiv,
                  tmp3, tmpv):
    """Factor M = fac I - J: block Thomas of the cells, then the Woodbury capacitance."""
    ntot = tmpv.shape[0]
    rank = Ucol.shape[1]
    factor_cells(fac, Dblk, Lblk, Ublk, Fd, Gl, piv, tmp3)
    for r in range(rank):
        for i in range(ntot):
            tmpv[i] = Ucol[i, r]
        block_solve(Fd, Gl, Ublk, piv, tmpv, fac, tmp3)
        for i in range(ntot):
            Z[i, r] = tmpv[i]
    for r in range(rank):
        for c in range(rank):
            s = 0.0
            for a in range(wcnt[r]):
                s += wval[r, a] * Z[widx[r, a], c]
            C[r, c] = (1.0 if r == c else 0.0) - s
    _lu_factor(C, cpiv, np.int64(rank))


@unlinked
def block_solve(Fd, Gl, Ublk, piv, b, fac, tmp3):
    """Solve Mb x = b in place: the two-gel kernel's block Thomas solve (cells, and the
    first two geometric rows, which are diagonal), then the other geometric rows."""
    _block_solve2(Fd, Gl, Ublk, piv, b, fac, tmp3)
    for i in range(3 * Fd.shape[0] + 2, b.shape[0]):
        b[i] /= fac


@unlinked
def solve_blocks(Fd, Gl, Ublk, piv, Z, C, cpiv, widx, wval, wcnt, b, fac, tmp3, tr):
    """x = M^{-1} b in place (Woodbury)."""
    block_solve(Fd, Gl, Ublk, piv, b, fac, tmp3)
    ntot = b.shape[0]
    rank = tr.shape[0]
    for r in range(rank):
        s = 0.0
        for a in range(wcnt[r]):
            s += wval[r, a] * b[widx[r, a]]
        tr[r] = s
    lu_solve(C, cpiv, tr, 0, rank)
    for i in range(ntot):
        s = 0.0
        for r in range(rank):
            s += Z[i, r] * tr[r]
        b[i] += s


@unlinked
def event_value(y, p, modes, g, which):
    """Threshold function of gel g (fires where it becomes non-negative): the Schmitt band,
    or a sliding gel's two exits (as the two-gel kernel's)."""
    yi = switch_Y(y, p, g)
    if modes[g] == 2:
        w = p[P_SLIDEW] * p[P_YS]
        if which == 0:
            return yi - (p[P_YS] + w)
        return (p[P_YS] - w) - yi
    if which != 0:
        return -1.0
    band = p[P_BAND] * p[P_YS]
    if modes[g] == 0:
        return yi - (p[P_YS] + band)
    return (p[P_YS] - band) - yi


@unlinked
def switch_modes(y, p, modes, gel, which, t, merge_tol, yp, v, merge, f, swt, swn, evt, evi,
                 nev):
    """Switch ``gel`` and every other gel that crosses within ``merge_tol``; a switch back
    within the sliding window of the previous one puts the gel in the sliding state."""
    ntot = y.shape[0]
    ng = int(p[P_NG])
    have_rate = False
    for u in range(ng):
        merge[u] = 0
        if u == gel or modes[u] == 2:
            continue
        go = event_value(y, p, modes, u, I0)
        if go >= 0.0:
            merge[u] = 1
            continue
        if not have_rate:  # rate's two calls (see rhs)
            velocities(y, p, modes, v)
            rhs_v(y, p, modes, v, f)
            for i in range(ntot):
                yp[i] = y[i] + 1e-6 * f[i]
            have_rate = True
        speed = (event_value(yp, p, modes, u, I0) - go) / 1e-6
        if speed > 0.0 and -go <= speed * merge_tol:
            merge[u] = 1
    status = OK
    var = -1
    for g_ in range(ng):
        if g_ != gel and merge[g_] == 0:
            continue
        if g_ != gel and nev >= evt.shape[0] - 3:  # the core's margin is per step
            continue
        old = modes[g_]
        merged = 1 if g_ != gel else 0
        if old == 2:
            modes[g_] = 1 if (g_ == gel and which == 0) else 0
            nev = core.log_event(evt, evi, nev, t, g_, EV_SLIDE_OUT, merged)
            core.note_switch(swt, swn, g_, t)
            continue
        new_mode = 1 - old
        kind = EV_DESWELL if old == 0 else EV_RESWELL
        nev = core.log_event(evt, evi, nev, t, g_, kind, merged)
        if t - core.last_switch(swt, swn, g_) < p[P_SLIDEWIN]:
            new_mode = 2
            nev = core.log_event(evt, evi, nev, t, g_, EV_SLIDE_IN, merged)
        modes[g_] = new_mode
        if core.note_switch(swt, swn, g_, t):
            status = FAIL_CHATTER
            var = g_
    return nev, status, var


@unlinked
def begin_strain(y, p, k, seg_E, seg_lo, seg_hi):
    """Segment k of the merged strain schedules: every held gel whose strain changes is
    stepped undrained (module docstring); the interface equilibria of the segment."""
    n = int(p[P_N])
    ng = int(p[P_NG])
    g0 = 3 * n * (2 * ng - 1)
    for g in range(ng):
        E = seg_E[k, g]
        base = N_SCALARS + N_PER_GEL * g
        if E != p[base + G_E]:
            scale = (1.0 - p[base + G_E]) / (1.0 - E)
            a_old = y[g0 + g]
            a_new = a_old * scale
            wl = 2 * g - 1  # the waters beside the gel, as subdomains
            wr = 2 * g + 1
            old_l = sub_width(y, p, wl) / n if g > 0 else 0.0
            old_r = sub_width(y, p, wr) / n if g < ng - 1 else 0.0
            y[g0 + g] = a_new
            if 0 < g < ng - 1:
                y[g0 + ng + g - 1] -= 0.5 * (a_new - a_old)
            new_l = sub_width(y, p, wl) / n if g > 0 else 1.0
            new_r = sub_width(y, p, wr) / n if g < ng - 1 else 1.0
            if new_l <= 0.0 or new_r <= 0.0:
                return FAIL_GEOMETRY, g0 + g
            for c in range(2 * g * n, (2 * g + 1) * n):
                for s in range(3):
                    y[3 * c + s] *= scale
            if g > 0:
                for c in range(wl * n, (wl + 1) * n):
                    for s in range(2):
                        y[3 * c + s] *= new_l / old_l
            if g < ng - 1:
                for c in range(wr * n, (wr + 1) * n):
                    for s in range(2):
                        y[3 * c + s] *= new_r / old_r
        p[base + G_E] = E
        p[base + G_LO] = seg_lo[k, g]
        p[base + G_HI] = seg_hi[k, g]
    return OK, -1


@unlinked
def _summary(t, y, p, modes, row):
    n = int(p[P_N])
    ng = int(p[P_NG])
    g0 = 3 * n * (2 * ng - 1)
    row[0] = t
    for g in range(ng):
        a = y[g0 + g]
        sx = 0.0
        sy = 0.0
        su = 0.0
        for k in range(2 * g * n, (2 * g + 1) * n):
            sx += y[3 * k]
            sy += y[3 * k + 1]
            su += y[3 * k + 2]
        o = 1 + N_ROW * g
        row[o + R_WIDTH] = a
        row[o + R_X] = sx / a
        row[o + R_Y] = sy / a
        row[o + R_PHI] = su / a
        row[o + R_YSW] = switch_Y(y, p, g)
        row[o + R_E] = gel_param(p, g, G_E)


# ------------------------------------------------------------------ the core's interface
# ws: (Dblk, Lblk, Ublk, Fd, Gl, piv, Ucol, widx, wval, wcnt, Z, C, cpiv, tmp3, tmpv, tr,
#      f0, yp, fp, v, merge, seg_E, seg_lo, seg_hi)

@njit(cache=True, inline="always")
def rhs(y, p, modes, out, ws):
    """:func:`rate`'s two calls, not a call of it: ``rate`` keeps its wrappers for Python
    (:class:`~hgchan.channel._row_pde.RowPDE`), so a call from here compiled it, its
    wrappers and one more module holding both callees (about 3 % of the first compile)."""
    v = ws[19]
    velocities(y, p, modes, v)
    rhs_v(y, p, modes, v, out)


@njit(cache=True, inline="always")
def rhs_start(y, p, modes, out, ws):
    """f(y0) for a step's first stage: :func:`jacobian_blocks` left it in ``ws[16]``."""
    f0 = ws[16]
    for i in range(out.shape[0]):
        out[i] = f0[i]


@njit(cache=True, inline="always")
def jacobian(y, p, modes, ws):
    jacobian_blocks(y, p, modes, ws[0], ws[1], ws[2], ws[6], ws[7], ws[8], ws[9], ws[16],
                    ws[17], ws[18], ws[19])


@njit(cache=True, inline="always")
def factor(ws, fac):
    factor_blocks(fac, ws[0], ws[1], ws[2], ws[6], ws[7], ws[8], ws[9], ws[3], ws[4], ws[5],
                  ws[10], ws[11], ws[12], ws[13], ws[14])


@njit(cache=True, inline="always")
def solve(ws, b, o, fac):
    n = ws[14].shape[0]
    solve_blocks(ws[3], ws[4], ws[2], ws[5], ws[10], ws[11], ws[12], ws[7], ws[8], ws[9],
                 b[o:o + n], fac, ws[13], ws[15])


@unlinked
def error_norm_cells(y, y1, K, o, rtol, atol, p):
    """RMS error with the concentrations' absolute tolerance scaled by the cell widths."""
    n = int(p[P_N])
    ng = int(p[P_NG])
    nd = 2 * ng - 1
    ntot = y.shape[0]
    err = 0.0
    for d in range(nd):
        dx = sub_width(y, p, d) / n
        for i in range(3 * d * n, 3 * (d + 1) * n):
            e = K[o + i] / (atol * dx + rtol * max(abs(y[i]), abs(y1[i])))
            err += e * e
    for i in range(3 * nd * n, ntot):
        e = K[o + i] / (atol + rtol * max(abs(y[i]), abs(y1[i])))
        err += e * e
    return np.sqrt(err / ntot)


@njit(cache=True, inline="always")
def error_norm(y, y1, K, o, rtol, atol, p):
    return error_norm_cells(y, y1, K, o, rtol, atol, p)


@njit(cache=True, inline="always")
def event(y, p, modes, gel, which, ws):
    return event_value(y, p, modes, gel, which)


@njit(cache=True, inline="always")
def switch(y, p, modes, gel, which, t, merge_tol, ws, f, swt, swn, evt, evi, nev):
    return switch_modes(y, p, modes, gel, which, t, merge_tol, ws[17], ws[19], ws[20], f,
                        swt, swn, evt, evi, nev)


@njit(cache=True, inline="always")
def begin_segment(y, p, modes, E, lo, hi, first, ws):
    """``E`` is the merged segment's index; the tables per gel are in the workspace. The
    strain steps are logged by the Python side (per gel), not here."""
    status, var = begin_strain(y, p, int(E), ws[21], ws[22], ws[23])
    return status, var, False


@unlinked
def langevin_kick_cells(y, p, h):
    r"""Chemical Langevin increment of every reacting cell over a step h (operator split),
    as the two-gel kernel's :func:`~hgchan.channel._full_kernel.langevin_kick_cells`: per
    cell of width :math:`\Delta x`, :math:`\sigma\sqrt{h/\Delta x}` times the square roots
    of the four Brusselator propensities (scaled by the cell's rate); the gels' cells, and
    the water's only with the catalyst in the water; amounts reflected at zero. The cells
    left to right, so a row of two draws the two-gel kernel's numbers in its order."""
    n = int(p[P_N])
    ng = int(p[P_NG])
    nd = 2 * ng - 1
    A = p[P_A]
    B = p[P_B]
    for d in range(nd):
        in_gel = d % 2 == 0
        if not in_gel and p[P_CATWATER] == 0.0:
            continue
        dx = sub_width(y, p, d) / n
        kap = gel_param(p, d // 2, G_KAPPA) if in_gel else 1.0
        for k in range(d * n, (d + 1) * n):
            _kick_cell(y, k, dx, kap, in_gel, p[P_RATELAW] == 0.0, A, B, p[P_NOISE], h)


@njit(cache=True, inline="always")
def kick(y, p, modes, h, ws):
    """Chemical noise: :func:`langevin_kick_cells` (only ``advance_noisy`` calls it)."""
    langevin_kick_cells(y, p, h)


@unlinked
def check_state(y, p, atol):
    """Finite, non-negative amounts (beyond 1e3 atol), every subdomain of positive width."""
    n = int(p[P_N])
    ng = int(p[P_NG])
    nd = 2 * ng - 1
    for i in range(y.shape[0]):
        if not np.isfinite(y[i]):
            return FAIL_NAN, i
        if i < 3 * nd * n and y[i] < -1e3 * atol:
            return FAIL_NEGATIVE, i
    for d in range(nd):
        if sub_width(y, p, d) <= 0.0:
            return FAIL_GEOMETRY, 3 * nd * n + d // 2
    return OK, -1


@njit(cache=True, inline="always")
def check(y, p, atol):
    return check_state(y, p, atol)


@njit(cache=True, inline="always")
def record(t, y, p, modes, ws, rec, i):
    _summary(t, y, p, modes, rec[i])


def workspace(cells: int, gels: int, tables: tuple) -> tuple:
    """Scratch arrays of :func:`advance`, the last the core's own (``CORE_NO_NRT``);
    ``tables`` = ``(seg_E, seg_lo, seg_hi)`` of shape (segments, gels)."""
    nc = cells * (2 * gels - 1)
    ntot = 3 * nc + 2 * gels - 2
    rank = 4 * (gels - 1)
    nv = 2 * gels - 2
    seg_E, seg_lo, seg_hi = (np.ascontiguousarray(a, dtype=float) for a in tables)
    return (np.zeros((nc, 3, 3)), np.zeros((nc, 3, 3)), np.zeros((nc, 3, 3)),
            np.zeros((nc, 3, 3)), np.zeros((nc, 3, 3)), np.zeros((nc, 3), dtype=np.int64),
            np.zeros((ntot, rank)), np.zeros((rank, W_MAX), dtype=np.int64),
            np.zeros((rank, W_MAX)), np.zeros(rank, dtype=np.int64), np.zeros((ntot, rank)),
            np.zeros((rank, rank)), np.zeros(rank, dtype=np.int64), np.empty(3),
            np.empty(ntot), np.empty(rank), np.empty(ntot), np.empty(ntot), np.empty(ntot),
            np.empty(nv), np.zeros(gels, dtype=np.int64), seg_E, seg_lo, seg_hi,
            np.empty(11 * ntot))


step, advance, advance_noisy = core.specialise(sys.modules[__name__])
"""The core (:mod:`hgchan.channel._rodas`) compiled with this model."""


#: how long the main process waits for the helper to finish the plan item it is compiling
#: when the main process needs it (:mod:`hgchan.channel._ahead`): the step and the event
#: location take the helper about 5-10 s of CPU each (the step with the right-hand side it
#: shares with the Jacobian), where compiling one here would take as long again
AHEAD_WAIT_S = 20.0


def ahead_plan() -> list[tuple[Any, tuple]]:
    """What a helper process compiles while the first run compiles :func:`advance`
    (:mod:`hgchan.channel._ahead`): ``(dispatcher, signature)`` of the core's step, its
    event location and the switch, with the argument types of their calls in
    :func:`advance`. test_ahead checks these signatures against a run.

    The main process compiles what ``advance`` reaches in this order (one cold run, numba's
    compile events, December 2026): the strain step and the summary row, the Jacobian
    (about 18 % of the compilation, reached at 11 %), the step (25 %, with the
    factorisation, the solve and the right-hand side, reached at 28 %), the error norm,
    the event location (18 %, at 56 %), the switch (7 %, at 73 %), the check, then
    ``advance`` itself (22 %, at the end). The helper takes the step and the event location
    (which calls the step), then the switch, while the main process compiles the strain
    step, the summary and the Jacobian: those the main process reaches first stay with it.
    Before, the plan was the Jacobian, the solve, the factorisation and the switch, and the
    main process reached the Jacobian before the helper had compiled it."""
    from numba import typeof, types

    seg = np.zeros((1, 3))
    ws = typeof(workspace(8, 3, (seg, seg, seg)))
    vec, ivec = typeof(np.zeros(4)), typeof(np.zeros(3, dtype=np.int64))
    mat, imat = typeof(np.zeros((2, 2))), typeof(np.zeros((2, 2), dtype=np.int64))
    f, i = types.float64, types.int64
    wst = list(ws)
    locate = advance.py_func.__globals__["model_locate"]  # the core's, bound to this model
    return [
        (step, (vec, f, vec, ivec, ws, vec, vec, vec, vec)),
        # ``fast`` is the constant False (this model has no fast path)
        (locate, (vec, vec, f, i, i, types.literal(False), vec, ivec, ws, vec, vec, vec, vec,
                  vec, vec)),
        (switch_modes, (vec, vec, ivec, i, i, f, f, wst[17], wst[19], wst[20], vec, mat, ivec,
                        vec, imat, i)),
    ]

stamp_cached(globals())  # recompiled when any kernel source changes (see _cache)
