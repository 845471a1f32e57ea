r"""Compiled core of the full channel: two poroelastic gels and the water gap, 1-D.

Everything here is ``njit(cache=True)`` on plain arrays; :mod:`hgchan.channel.full` wraps it
in py-pde objects. The domain :math:`0 \le x \le \ell` holds gel 1 on :math:`[0, a_1]`, water
on :math:`[a_1, \ell - a_2]` and gel 2 on :math:`[\ell - a_2, \ell]`. Each subdomain is mapped
onto a fixed reference interval of ``n`` cells (front fixing), so cell widths are
:math:`a_1/n`, :math:`(\ell - a_1 - a_2)/n`, :math:`a_2/n` and every face moves with the
grid velocity of its map (:math:`\xi\dot a_1` in gel 1,
:math:`(1-\xi)\dot a_1 - \xi\dot a_2` in the water, :math:`-(1-\xi)\dot a_2` in gel 2).

State (conserved, so the invariants are linear in it): per cell ``k`` the amounts
:math:`M^X_k = X_k\,\Delta x_k`, :math:`M^Y_k = Y_k\,\Delta x_k` and the polymer
:math:`U_k = \Phi_k\,\Delta x_k` (zero in the water), interleaved ``[MX, MY, U]`` per cell,
then :math:`a_1, a_2`. For a moving control volume (Reynolds transport)

.. math::

    \frac{d M_k}{d\tau} = G_{k-1/2} - G_{k+1/2} + \Delta x_k\,\kappa_i\,\rho(\Phi_k)\,R(c_k),
    \qquad G = -D\,\partial_x c - v\,c ,

with :math:`D = 1/Da` in the gels and :math:`\ell^2/(\delta\,Da)` in the water, harmonic-mean
face diffusivity at each gel-water interface (flux and concentration continuous), the
grid-motion flux with the face average of the two cells (second order in the interface
position and the profiles; the upwind value was first order), no flux at the walls. The
polymer has the same form with :math:`D = 1/Da`
and zero flux through the walls *and* the interfaces (polymer never leaves a gel), and the
interfaces move so that the interface value is the equilibrium :math:`\Phi_{eq}`:

.. math::

    \dot a_1 = -\frac{1}{Da\,\Phi_{eq,1}} \partial_x\Phi\big|_{a_1},\qquad
    \dot a_2 = +\frac{1}{Da\,\Phi_{eq,2}} \partial_x\Phi\big|_{\ell - a_2},

with the one-sided second-order gradient through :math:`\Phi_{eq}` and the two nearest cell
values. Polymer is conserved exactly (a linear invariant of the state).

Linear algebra: the Jacobian is block tridiagonal (3x3 blocks, cells) plus a rank-4 border
(the dependence on :math:`a_1, a_2` and on the interface velocities), so each RODAS4 stage
solves with a block-Thomas factorisation and the Woodbury identity: :math:`O(n)` per step.
The block part is in closed form (:func:`cell_blocks`); the border's two interface columns
are differences (2 right-hand sides), its velocity columns exact.
"""

from __future__ import annotations

import sys
from typing import Any

import numpy as np
from numba import njit

from hgchan.channel import _rodas as core
from hgchan.channel._cache import stamp_cached
from hgchan.channel._linalg import lu_factor, lu_solve, lu_solve_transposed
from hgchan.physics import kinetics

# parameter layout
(F_A, F_B, F_YS, F_K1, F_K2, F_PHIINF, F_PHI2LO, F_PHI2HI, F_E, F_RATELAW, F_DG, F_DW,
 F_ELL, F_N, F_ADVECT, F_CATWATER, F_SLIDEW, F_BAND, F_SLIDEWIN, F_NOISE, F_NOISEDT) = range(21)
N_FULL_PARAMS = 21
N_RATE_PARAMS = 17  # F_A .. F_SLIDEW: all the right-hand side reads; the rest steers the solver

OK, FAIL_NAN, FAIL_NEGATIVE, FAIL_CHATTER, FAIL_GEOMETRY = (
    core.OK, core.FAIL_NAN, core.FAIL_NEGATIVE, core.FAIL_CHATTER, core.FAIL_GEOMETRY)
EV_DESWELL, EV_RESWELL, EV_SLIDE_IN, EV_SLIDE_OUT, EV_STRAIN = (
    core.EV_DESWELL, core.EV_RESWELL, core.EV_SLIDE_IN, core.EV_SLIDE_OUT, core.EV_STRAIN)
N_WHICH = 2  # event 0: the threshold (or a sliding gel's upper exit); 1: the lower exit
# integer arguments as int64 values, never literals: numba compiles a separate copy of a
# function for each literal integer it is called with
I0, I1, I3, I4 = np.int64(0), np.int64(1), np.int64(3), np.int64(4)
_rates = njit(cache=True)(kinetics.brusselator_rates)
_jac_entries = njit(cache=True, inline="always")(kinetics.brusselator_jacobian_entries)
_propensities = njit(cache=True)(kinetics.propensities)
_langevin = njit(cache=True)(kinetics.langevin_kick)

# summary columns recorded at every step
S_T, S_A1, S_A2, S_X1, S_Y1, S_X2, S_Y2, S_PHI1, S_PHI2, S_Y0, S_YL, S_YI1, S_YI2, S_E = range(14)
N_SUMMARY = 14


@njit(cache=True, inline="always")
def _widths(y, p):
    n = int(p[F_N])
    a1 = y[9 * n]
    a2 = y[9 * n + 1]
    return a1 / n, (p[F_ELL] - a1 - a2) / n, a2 / n


@njit(cache=True)
def phi_eq(y, p, gel, mode):
    r"""Interface equilibrium polymer fraction of a gel in a switching state.

    Modes 0 and 1 are the swollen and deswollen values. Mode 2 is *sliding*: the gel's
    interface hovers at the threshold (re-swelling draws in water richer in Y, which pushes
    Y back over Y*); there the response is the continuous ramp between both values across
    :math:`Y^*(1 \pm w)` (``p[F_SLIDEW]``), the equivalent control that keeps Y at the
    interface near Y* instead of switching back and forth.
    """
    if gel == 0:
        lo = 1.0
        hi = p[F_PHIINF]
    else:
        lo = p[F_PHI2LO]
        hi = p[F_PHI2HI]
    if mode == 0:
        return lo
    if mode == 1:
        return hi
    w = p[F_SLIDEW] * p[F_YS]
    s = (interface_Y(y, p, gel) - p[F_YS]) / w
    s = min(1.0, max(-1.0, s))
    return lo + (hi - lo) * 0.5 * (1.0 + s)


@njit(cache=True)
def velocities(y, p, modes):
    """Interface velocities (da1/dtau, da2/dtau) from the polymer gradient at each interface."""
    n = int(p[F_N])
    dx1, dxw, dx2 = _widths(y, p)
    dg = p[F_DG]
    f0 = phi_eq(y, p, I0, modes[0])
    f1 = y[3 * (n - 1) + 2] / dx1
    f2 = y[3 * (n - 2) + 2] / dx1
    # the cells hold averages: the one-sided difference exact for quadratics through the
    # interface value and the two nearest cell averages (second order; the centre-value
    # stencil (8 f0 - 9 f1 + f2)/(3 dx) is first order on averages, tests/channel/test_full)
    grad1 = (6.0 * f0 - 7.0 * f1 + f2) / (2.0 * dx1)
    v1 = -dg * grad1 / f0
    g0 = phi_eq(y, p, I1, modes[1])
    g1 = y[3 * (2 * n) + 2] / dx2
    g2 = y[3 * (2 * n + 1) + 2] / dx2
    grad2 = (7.0 * g1 - 6.0 * g0 - g2) / (2.0 * dx2)
    v2 = dg * grad2 / g0
    return v1, v2


@njit(cache=True)
def interface_Y(y, p, gel):
    """Y on the gel-water interface of one gel (flux-continuous face value)."""
    n = int(p[F_N])
    dx1, dxw, dx2 = _widths(y, p)
    dg = p[F_DG]
    dw = p[F_DW]
    if gel == 0:
        yl = y[3 * (n - 1) + 1] / dx1
        yr = y[3 * n + 1] / dxw
        gl = dg / (0.5 * dx1)
        gr = dw / (0.5 * dxw)
    else:
        yl = y[3 * (2 * n - 1) + 1] / dxw
        yr = y[3 * (2 * n) + 1] / dx2
        gl = dw / (0.5 * dxw)
        gr = dg / (0.5 * dx2)
    return (gl * yl + gr * yr) / (gl + gr)


@njit(cache=True, inline="always")
def _face(f, n, dx1, dxw, dx2):
    """Face ``f`` (between cells f-1 and f): its velocity is ``al v1 + be v2`` (each
    subdomain's faces move linearly between its walls and interfaces), and the widths of
    the cells on its left and right."""
    if f < n:
        al, be = f / n, 0.0
    elif f <= 2 * n:
        xi = (f - n) / n
        al, be = 1.0 - xi, -xi
    else:
        al, be = 0.0, -(1.0 - (f - 2 * n) / n)
    L = f - 1
    dxl = dx1 if L < n else (dxw if L < 2 * n else dx2)
    dxr = dx1 if f < n else (dxw if f < 2 * n else dx2)
    return al, be, dxl, dxr


@njit(cache=True, inline="always")
def _cell(k, n, dx1, dxw, dx2):
    """Width of cell ``k`` and its gel (0, 1; -1 for the water)."""
    if k < n:
        return dx1, 0
    if k < 2 * n:
        return dxw, -1
    return dx2, 1


@njit(cache=True, inline="always")
def _face_resistance(L, R, n, dxl, dxr, dg, dw):
    """Diffusive resistance between the centres of cells L and R (half a cell each)."""
    dl = dg if (L < n or L >= 2 * n) else dw
    dr = dg if (R < n or R >= 2 * n) else dw
    return 0.5 * dxl / dl + 0.5 * dxr / dr


@njit(cache=True, inline="always")
def _polymer_neighbours(y, p, modes, k, gel, phi, dx):
    """Polymer concentrations ``(phl, phh)`` on either side of gel cell k for the
    interstitial flux (mirror at the wall, phi_eq at the interface), and what they depend
    on: ``lnb``/``hnb`` (the neighbour cell's polymer), ``dl``/``dh`` (this cell's, per unit
    phi) and ``el``/``eh`` (phi_eq)."""
    n = int(p[F_N])
    nc = 3 * n
    lnb = hnb = False
    dl = dh = el = eh = 0.0
    if gel == 0:
        if k > 0:
            phl = y[3 * (k - 1) + 2] / dx
            lnb = True
        else:
            phl = phi
            dl = 1.0
        if k < n - 1:
            phh = y[3 * (k + 1) + 2] / dx
            hnb = True
        else:
            phh = 2.0 * phi_eq(y, p, I0, modes[0]) - phi
            dh = -1.0
            eh = 2.0
    else:
        if k > 2 * n:
            phl = y[3 * (k - 1) + 2] / dx
            lnb = True
        else:
            phl = 2.0 * phi_eq(y, p, I1, modes[1]) - phi
            dl = -1.0
            el = 2.0
        if k < nc - 1:
            phh = y[3 * (k + 1) + 2] / dx
            hnb = True
        else:
            phh = phi
            dh = 1.0
    return phl, phh, lnb, hnb, dl, dh, el, eh


@njit(cache=True)
def rhs_v(y, p, modes, v1, v2, out):
    """Right-hand side with the interface velocities given (held fixed for the Jacobian)."""
    n = int(p[F_N])
    nc = 3 * n
    dx1, dxw, dx2 = _widths(y, p)
    A = p[F_A]
    B = p[F_B]
    dg = p[F_DG]
    dw = p[F_DW]
    for i in range(out.shape[0]):
        out[i] = 0.0
    # reaction, and advection by the interstitial flux
    for k in range(nc):
        dx, gel = _cell(k, n, dx1, dxw, dx2)
        rx, ry = _rates(y[3 * k] / dx, y[3 * k + 1] / dx, A, B)
        if gel >= 0:
            phi = y[3 * k + 2] / dx
            kap = p[F_K1] if gel == 0 else p[F_K2]
            rate = kap * (phi if p[F_RATELAW] == 0.0 else 1.0)
            out[3 * k] += dx * rate * rx
            out[3 * k + 1] += dx * rate * ry
            if p[F_ADVECT] != 0.0:
                # q = (1/(Da Phi)) dPhi/dx, centred; mirror at the wall, Phi_eq at the interface
                lo = k - 1
                hi = k + 1
                phl, phh = _polymer_neighbours(y, p, modes, k, gel, phi, dx)[:2]
                q = dg * (phh - phl) / (2.0 * dx) / phi
                for s in range(2):
                    cl = y[3 * lo + s] / (dx1 if lo < n else (dxw if lo < 2 * n else dx2)) \
                        if lo >= 0 else y[3 * k + s] / dx
                    ch = y[3 * hi + s] / (dx1 if hi < n else (dxw if hi < 2 * n else dx2)) \
                        if hi < nc else y[3 * k + s] / dx
                    # upwind on the sign of q
                    c0 = y[3 * k + s] / dx
                    grad = (c0 - cl) / dx if q > 0 else (ch - c0) / dx
                    out[3 * k + s] -= dx * q * grad
        elif p[F_CATWATER] != 0.0:
            out[3 * k] += dx * rx
            out[3 * k + 1] += dx * ry
    # faces 1 .. nc-1 (0 and nc are walls)
    for f in range(1, nc):
        L = f - 1
        R = f
        al, be, dxl, dxr = _face(f, n, dx1, dxw, dx2)
        v = al * v1 + be * v2
        res = _face_resistance(L, R, n, dxl, dxr, dg, dw)
        for s in range(2):
            cl = y[3 * L + s] / dxl
            cr = y[3 * R + s] / dxr
            G = -(cr - cl) / res - v * 0.5 * (cr + cl)  # face average: second order
            out[3 * L + s] -= G
            out[3 * R + s] += G
        # polymer: only faces inside a gel; the interfaces carry no polymer
        if (f < n) or (f > 2 * n):
            pl = y[3 * L + 2] / dxl
            pr = y[3 * R + 2] / dxr
            # the grid-motion flux with the face average, as for the species (second order
            # in the interface position; upwinded it was first order, test_full)
            H = -dg * (pr - pl) / (0.5 * (dxl + dxr)) - v * 0.5 * (pr + pl)
            out[3 * L + 2] -= H
            out[3 * R + 2] += H
    out[9 * n] = v1
    out[9 * n + 1] = v2


@njit(cache=True)
def rate(y, p, modes, out):
    """The full right-hand side (interface velocities from the polymer gradients)."""
    v1, v2 = velocities(y, p, modes)
    rhs_v(y, p, modes, v1, v2, out)


@njit(cache=True, inline="always")
def _fd_step(v):
    return 1.5e-8 * max(abs(v), 1e-6)


@njit(cache=True)
def velocity_columns(y, p, v1, v2, Ucol):
    r"""Columns 2 and 3 of the border: :math:`\partial f / \partial v_1`,
    :math:`\partial f / \partial v_2` of :func:`rhs_v`, exactly.

    :func:`rhs_v` is affine in the interface velocities: a face moving at
    :math:`v = \alpha v_1 + \beta v_2` carries the advective flux
    :math:`-v\,(c_l + c_r)/2` of each species (and, inside a gel, of the polymer), and
    :math:`\dot a_i = v_i`. (Differences would cost two more evaluations of the right-hand
    side per Jacobian, 6 % of a step.)
    """
    n = int(p[F_N])
    nc = 3 * n
    dx1, dxw, dx2 = _widths(y, p)
    for i in range(Ucol.shape[0]):
        Ucol[i, 2] = 0.0
        Ucol[i, 3] = 0.0
    for f in range(1, nc):
        L = f - 1
        R = f
        al, be, dxl, dxr = _face(f, n, dx1, dxw, dx2)
        v = al * v1 + be * v2
        top = 3 if (f < n) or (f > 2 * n) else 2  # the polymer moves inside a gel only
        for s in range(top):
            up = 0.5 * (y[3 * R + s] / dxr + y[3 * L + s] / dxl)  # the face average
            # out[L] -= G, out[R] += G with dG/dv = -up
            Ucol[3 * L + s, 2] += al * up
            Ucol[3 * R + s, 2] -= al * up
            Ucol[3 * L + s, 3] += be * up
            Ucol[3 * R + s, 3] -= be * up
    Ucol[9 * n, 2] = 1.0
    Ucol[9 * n + 1, 3] = 1.0


@njit(cache=True)
def cell_blocks(y, p, modes, v1, v2, Dblk, Lblk, Ublk):
    r"""The block-tridiagonal part of the Jacobian, :math:`\partial f/\partial y` of
    :func:`rhs_v` over the cell amounts at fixed interface velocities and widths, in closed
    form (was 9 coloured differences, 22 us of a 75 us step at 24 cells).

    Per cell, with concentrations :math:`c = y/\Delta x`: the reaction
    :math:`\Delta x\,\rho\,R(X, Y)` gives :math:`\rho\,\partial R/\partial(X, Y)` and, for
    the linear rate law :math:`\rho = \kappa\phi`, :math:`\kappa R` in the polymer column;
    the interstitial advection :math:`-\Delta x\,q\,\nabla_{up} c` with
    :math:`q = D_g(\phi_h - \phi_l)/(2\Delta x\,\phi)` gives :math:`\mp q/\Delta x` on the
    diagonal and :math:`\pm q/\Delta x_{nb}` on the upwind neighbour, and
    :math:`-\Delta x\,\nabla_{up} c\;\partial q/\partial y` in the polymer columns (and,
    for a sliding gel, the Y columns of the interface cells through
    :math:`\phi_{eq}(Y_{int})`). Per face, :math:`G = -(c_r - c_l)/r - v c_{up}` is linear
    in the two cells' amounts (:math:`c_{up}` the face average). Against central differences of
    :func:`rhs_v` in test_full.
    """
    n = int(p[F_N])
    nc = 3 * n
    dx1, dxw, dx2 = _widths(y, p)
    A = p[F_A]
    B = p[F_B]
    dg = p[F_DG]
    dw = p[F_DW]
    for k in range(nc):
        for r in range(3):
            for j in range(3):
                Dblk[k, r, j] = 0.0
                Lblk[k, r, j] = 0.0
                Ublk[k, r, j] = 0.0
    for k in range(nc):
        dx, gel = _cell(k, n, dx1, dxw, dx2)
        X = y[3 * k] / dx
        Y = y[3 * k + 1] / dx
        ja, jb, jc, jd = _jac_entries(X, Y, A, B)
        if gel >= 0:
            phi = y[3 * k + 2] / dx
            kap = p[F_K1] if gel == 0 else p[F_K2]
            if p[F_RATELAW] == 0.0:
                rate = kap * phi
                rx, ry = _rates(X, Y, A, B)
                Dblk[k, 0, 2] += kap * rx
                Dblk[k, 1, 2] += kap * ry
            else:
                rate = kap
            Dblk[k, 0, 0] += rate * ja
            Dblk[k, 0, 1] += rate * jb
            Dblk[k, 1, 0] += rate * jc
            Dblk[k, 1, 1] += rate * jd
            if p[F_ADVECT] != 0.0:
                lo = k - 1
                hi = k + 1
                phl, phh, lnb, hnb, dl, dh, el, eh = _polymer_neighbours(y, p, modes, k, gel,
                                                                         phi, dx)
                scale = dg / (2.0 * dx) / phi
                q = scale * (phh - phl)
                dq_k = (scale * (dh - dl) - q / phi) / dx  # d q / d y[3k+2]
                dq_l = -scale / dx if lnb else 0.0  # d q / d y[3lo+2]
                dq_h = scale / dx if hnb else 0.0  # d q / d y[3hi+2]
                dq_eq = scale * (eh - el)  # d q / d phi_eq
                # a sliding gel's phi_eq follows Y on its interface (phi_eq's ramp)
                eq_l = eq_r = 0.0  # d phi_eq / d Y amounts of the interface's two cells
                if dq_eq != 0.0 and modes[gel] == 2:
                    w = p[F_SLIDEW] * p[F_YS]
                    sl = (interface_Y(y, p, gel) - p[F_YS]) / w
                    if -1.0 < sl < 1.0:
                        if gel == 0:
                            plo, phi_hi = 1.0, p[F_PHIINF]
                            dxa, dxb = dx1, dxw
                            ga, gb = dg / (0.5 * dx1), dw / (0.5 * dxw)
                        else:
                            plo, phi_hi = p[F_PHI2LO], p[F_PHI2HI]
                            dxa, dxb = dxw, dx2
                            ga, gb = dw / (0.5 * dxw), dg / (0.5 * dx2)
                        ramp = (phi_hi - plo) * 0.5 / w
                        eq_l = ramp * ga / (ga + gb) / dxa
                        eq_r = ramp * gb / (ga + gb) / dxb
                for sp in range(2):
                    c0 = y[3 * k + sp] / dx
                    if q > 0:
                        if lo >= 0:
                            dxn = _cell(lo, n, dx1, dxw, dx2)[0]
                            grad = (c0 - y[3 * lo + sp] / dxn) / dx
                            Dblk[k, sp, sp] -= q / dx
                            Lblk[k, sp, sp] += q / dxn
                        else:
                            grad = 0.0
                    else:
                        if hi < nc:
                            dxn = _cell(hi, n, dx1, dxw, dx2)[0]
                            grad = (y[3 * hi + sp] / dxn - c0) / dx
                            Dblk[k, sp, sp] += q / dx
                            Ublk[k, sp, sp] -= q / dxn
                        else:
                            grad = 0.0
                    m = -dx * grad  # d out[3k+sp] / d q
                    Dblk[k, sp, 2] += m * dq_k
                    if lnb:
                        Lblk[k, sp, 2] += m * dq_l
                    if hnb:
                        Ublk[k, sp, 2] += m * dq_h
                    if eq_l != 0.0 or eq_r != 0.0:
                        # the interface's cells: (n-1, n) for gel 0 (this cell, the next),
                        # (2n-1, 2n) for gel 1 (the previous, this cell)
                        if gel == 0:
                            Dblk[k, sp, 1] += m * dq_eq * eq_l
                            Ublk[k, sp, 1] += m * dq_eq * eq_r
                        else:
                            Lblk[k, sp, 1] += m * dq_eq * eq_l
                            Dblk[k, sp, 1] += m * dq_eq * eq_r
        elif p[F_CATWATER] != 0.0:
            Dblk[k, 0, 0] += ja
            Dblk[k, 0, 1] += jb
            Dblk[k, 1, 0] += jc
            Dblk[k, 1, 1] += jd
    # faces 1 .. nc-1: G = -(cr - cl)/res - v c_up, out[L] -= G, out[R] += G
    for f in range(1, nc):
        L = f - 1
        R = f
        al, be, dxl, dxr = _face(f, n, dx1, dxw, dx2)
        v = al * v1 + be * v2
        res = _face_resistance(L, R, n, dxl, dxr, dg, dw)
        gl = (1.0 / res - 0.5 * v) / dxl  # d G / d y[3L+s]
        gr = (-1.0 / res - 0.5 * v) / dxr  # d G / d y[3R+s]
        for sp in range(2):
            Dblk[L, sp, sp] -= gl
            Ublk[L, sp, sp] -= gr
            Lblk[R, sp, sp] += gl
            Dblk[R, sp, sp] += gr
        if (f < n) or (f > 2 * n):
            den = 0.5 * (dxl + dxr)
            hl = (dg / den - 0.5 * v) / dxl
            hr = (-dg / den - 0.5 * v) / dxr
            Dblk[L, 2, 2] -= hl
            Ublk[L, 2, 2] -= hr
            Lblk[R, 2, 2] += hl
            Dblk[R, 2, 2] += hr


@njit(cache=True)
def jacobian_blocks(y, p, modes, Dblk, Lblk, Ublk, Ucol, Wrow, f0, yp, fp):
    """Block-tridiagonal part (:func:`cell_blocks`, velocities fixed) and the rank-4 border.

    ``Dblk[k]``, ``Lblk[k]`` (row cell k, column cell k-1), ``Ublk[k]`` (row k, column k+1);
    ``Ucol[:, r]`` and ``Wrow[r, :]`` with J = B + Ucol @ Wrow.
    """
    n = int(p[F_N])
    nc = 3 * n
    ntot = y.shape[0]
    v1, v2 = velocities(y, p, modes)
    rhs_v(y, p, modes, v1, v2, f0)
    cell_blocks(y, p, modes, v1, v2, Dblk, Lblk, Ublk)
    # border: d/da1, d/da2 (velocities fixed) by differences; d/dv1, d/dv2 exactly
    for r in range(2):
        for i in range(ntot):
            yp[i] = y[i]
        d = _fd_step(y[nc * 3 + r])
        yp[nc * 3 + r] += d
        rhs_v(yp, p, modes, v1, v2, fp)
        for i in range(ntot):
            Ucol[i, r] = (fp[i] - f0[i]) / d
    velocity_columns(y, p, v1, v2, Ucol)
    # W rows: e_a1, e_a2, grad v1, grad v2 (v1 depends on U of cells n-1, n-2 and a1, a2)
    for r in range(4):
        for i in range(ntot):
            Wrow[r, i] = 0.0
    Wrow[0, nc * 3] = 1.0
    Wrow[1, nc * 3 + 1] = 1.0
    # a tuple, not an array: no list and array construction to compile
    idx = (3 * (n - 1) + 2, 3 * (n - 2) + 2, 3 * (2 * n) + 2, 3 * (2 * n + 1) + 2,
           nc * 3, nc * 3 + 1, 3 * (n - 1) + 1, 3 * n + 1, 3 * (2 * n - 1) + 1,
           3 * (2 * n) + 1)
    for i in range(ntot):
        yp[i] = y[i]
    for i in idx:
        d = _fd_step(y[i])
        yp[i] = y[i] + d
        w1, w2 = velocities(yp, p, modes)
        Wrow[2, i] = (w1 - v1) / d
        Wrow[3, i] = (w2 - v2) / d
        yp[i] = y[i]
    return v1, v2


@njit(cache=True)
def block_lu_factor(M, piv, n):
    """:func:`~hgchan.channel._linalg.lu_factor` compiled once for :func:`factor_blocks`'
    3x3 and 4x4 factorisations (inlined, each of the two was its own copy; ``n`` an int64
    value, never a literal)."""
    lu_factor(M, piv, n)


@njit(cache=True)
def factor_cells(fac, Dblk, Lblk, Ublk, Fd, Gl, piv, tmp3):
    """Block Thomas factorisation of the cells' part of M = fac I - J (3x3 blocks): the
    pivot blocks ``Fd`` (LU-factored in place, pivots ``piv``) and the multipliers ``Gl``.
    Shared by this kernel and the row kernel."""
    nc = Dblk.shape[0]
    for k in range(nc):
        for r in range(3):
            for c in range(3):
                Fd[k, r, c] = -Dblk[k, r, c]
            Fd[k, r, r] += fac
        if k > 0:
            # G_k = L_k Fd_{k-1}^{-1}: solve Fd_{k-1}^T G_k^T = L_k^T column by column
            for r in range(3):
                # row r of G_k: x^T Fd_{k-1} = -L_k[r, :]  =>  Fd_{k-1}^T x = -L_k[r, :]^T
                for c in range(3):
                    tmp3[c] = -Lblk[k, r, c]
                lu_solve_transposed(Fd[k - 1], piv[k - 1], tmp3)
                for c in range(3):
                    Gl[k, r, c] = tmp3[c]
            # Fd_k -= G_k * (-U_{k-1})
            for r in range(3):
                for c in range(3):
                    s = 0.0
                    for m in range(3):
                        s += Gl[k, r, m] * (-Ublk[k - 1, m, c])
                    Fd[k, r, c] -= s
        block_lu_factor(Fd[k], piv[k], I3)


@njit(cache=True)
def factor_blocks(fac, Dblk, Lblk, Ublk, Ucol, Wrow, Fd, Gl, piv, Z, C, cpiv, ntot, tmp3,
                  tmpv):
    """Factor M = fac I - J: block Thomas of the cell part, Woodbury capacitance."""
    factor_cells(fac, Dblk, Lblk, Ublk, Fd, Gl, piv, tmp3)
    # Z = Mb^{-1} Ucol ; C = I - W Z
    for r in range(4):
        for i in range(ntot):
            tmpv[i] = Ucol[i, r]
        block_solve(Fd, Gl, Ublk, piv, tmpv, fac, tmp3)
        for i in range(ntot):
            Z[i, r] = tmpv[i]
    for r in range(4):
        for c in range(4):
            s = 0.0
            for i in range(ntot):
                s += Wrow[r, i] * Z[i, c]
            C[r, c] = (1.0 if r == c else 0.0) - s
    block_lu_factor(C, cpiv, I4)


@njit(cache=True)
def block_solve(Fd, Gl, Ublk, piv, b, fac, tmp3):
    """Solve Mb x = b in place (cells block-tridiagonal, the two a rows diagonal)."""
    nc = Fd.shape[0]
    for k in range(1, nc):
        for r in range(3):
            s = 0.0
            for c in range(3):
                s += Gl[k, r, c] * b[3 * (k - 1) + c]
            b[3 * k + r] -= s
    for k in range(nc - 1, -1, -1):
        for r in range(3):
            tmp3[r] = b[3 * k + r]
        if k < nc - 1:
            for r in range(3):
                s = 0.0
                for c in range(3):
                    s += -Ublk[k, r, c] * b[3 * (k + 1) + c]
                tmp3[r] -= s
        lu_solve(Fd[k], piv[k], tmp3, 0, 3)
        for r in range(3):
            b[3 * k + r] = tmp3[r]
    b[3 * nc] /= fac
    b[3 * nc + 1] /= fac


@njit(cache=True)
def solve_blocks(Fd, Gl, Ublk, piv, Z, C, cpiv, Wrow, b, fac, tmp3, t4):
    """x = M^{-1} b in place (Woodbury)."""
    block_solve(Fd, Gl, Ublk, piv, b, fac, tmp3)
    ntot = b.shape[0]
    for r in range(4):
        s = 0.0
        for i in range(ntot):
            s += Wrow[r, i] * b[i]
        t4[r] = s
    lu_solve(C, cpiv, t4, 0, 4)
    for i in range(ntot):
        s = 0.0
        for r in range(4):
            s += Z[i, r] * t4[r]
        b[i] += s


@njit(cache=True)
def event_value(y, p, modes, gel, which):
    """Threshold function of one gel: it fires where it becomes non-negative.

    A Schmitt band of relative width ``p[F_BAND]`` separates the two switching levels, so a
    brief re-crossing of Y* right after a switch does not switch the gel back. A sliding gel
    (mode 2) has two exits, ``which`` 0: Y rises above :math:`Y^*(1+w)` (to deswollen) and
    1: Y falls below :math:`Y^*(1-w)` (to swollen).
    """
    yi = interface_Y(y, p, gel)
    if modes[gel] == 2:
        w = p[F_SLIDEW] * p[F_YS]
        if which == 0:
            return yi - (p[F_YS] + w)
        return (p[F_YS] - w) - yi
    if which != 0:
        return -1.0
    band = p[F_BAND] * p[F_YS]
    if modes[gel] == 0:
        return yi - (p[F_YS] + band)       # watch Y rise above Y*(1 + band)
    return (p[F_YS] - band) - yi            # watch Y fall below Y*(1 - band)


@njit(cache=True)
def langevin_kick_cells(y, p, h):
    r"""Chemical Langevin increment of every reacting cell over a step h (operator split).

    As in :func:`hgchan.channel._reduced_kernel.kick`, per cell of width
    :math:`\Delta x`: :math:`\sigma/\sqrt{\Delta x}` times the square roots of the four
    Brusselator propensities (scaled by the cell's rate); amounts reflected at zero.
    """
    n = int(p[F_N])
    dx1, dxw, dx2 = _widths(y, p)
    A = p[F_A]
    B = p[F_B]
    for k in range(3 * n):
        if k < n:
            dx, kap = dx1, p[F_K1]
        elif k < 2 * n:
            if p[F_CATWATER] == 0.0:
                continue
            dx, kap = dxw, 1.0
        else:
            dx, kap = dx2, p[F_K2]
        kick_cell(y, k, dx, kap, k < n or k >= 2 * n, p[F_RATELAW] == 0.0, A, B,
                  p[F_NOISE], h)


@njit(cache=True, inline="always")
def kick_cell(y, k, dx, kap, in_gel, linear, A, B, sigma, h):
    """The Langevin increment of cell k (width dx; rate kap Phi in a gel with the linear
    rate law, kap in a gel otherwise, 1 in the water). The full row kernel's too (njit:
    see _jit)."""
    X = y[3 * k] / dx
    Y = y[3 * k + 1] / dx
    if in_gel:
        phi = y[3 * k + 2] / dx
        r = kap * (phi if linear else 1.0)
    else:
        r = 1.0
    sig = sigma * np.sqrt(h / dx)
    a1, a2, a3, a4 = _propensities(X, Y, A, B)
    Xn, Yn = _langevin(X, Y, a1, a2, a3, a4, r, sig)
    y[3 * k] = Xn * dx
    y[3 * k + 1] = Yn * dx


@njit(cache=True)
def _summary(t, y, p, modes, row):
    n = int(p[F_N])
    dx1, dxw, dx2 = _widths(y, p)
    a1 = y[9 * n]
    a2 = y[9 * n + 1]
    sx1 = 0.0
    sy1 = 0.0
    su1 = 0.0
    sx2 = 0.0
    sy2 = 0.0
    su2 = 0.0
    for k in range(n):
        sx1 += y[3 * k]
        sy1 += y[3 * k + 1]
        su1 += y[3 * k + 2]
        j = 2 * n + k
        sx2 += y[3 * j]
        sy2 += y[3 * j + 1]
        su2 += y[3 * j + 2]
    row[S_T] = t
    row[S_A1] = a1
    row[S_A2] = a2
    row[S_X1] = sx1 / a1
    row[S_Y1] = sy1 / a1
    row[S_X2] = sx2 / a2
    row[S_Y2] = sy2 / a2
    row[S_PHI1] = su1 / a1
    row[S_PHI2] = su2 / a2
    row[S_Y0] = y[1] / dx1
    row[S_YL] = y[3 * (3 * n - 1) + 1] / dx2
    row[S_YI1] = interface_Y(y, p, I0)
    row[S_YI2] = interface_Y(y, p, I1)
    row[S_E] = p[F_E]


# ------------------------------------------------------------------ the core's interface
# workspace: (Dblk, Lblk, Ublk, Fd, Gl, piv, Ucol, Wrow, Z, C, cpiv, tmp3, tmpv, t4, f0, yp, fp).
# Functions called from one place are inlined there (one compiled unit less each).

@njit(cache=True, inline="always")
def rhs(y, p, modes, out, ws):
    rate(y, p, modes, out)


@njit(cache=True, inline="always")
def jacobian(y, p, modes, ws):
    jacobian_blocks(y, p, modes, ws[0], ws[1], ws[2], ws[6], ws[7], ws[14], ws[15], ws[16])


@njit(cache=True, inline="always")
def rhs_start(y, p, modes, out, ws):
    """f(y0) for a step's first stage: :func:`jacobian_blocks` left it in ``ws[14]`` at the
    step's start (see the core's docstring)."""
    f0 = ws[14]
    for i in range(out.shape[0]):
        out[i] = f0[i]


@njit(cache=True, inline="always")
def factor(ws, fac):
    factor_blocks(fac, ws[0], ws[1], ws[2], ws[6], ws[7], ws[3], ws[4], ws[5], ws[8], ws[9],
                  ws[10], ws[6].shape[0], ws[11], ws[12])


@njit(cache=True, inline="always")
def solve(ws, b, o, fac):
    n = ws[6].shape[0]
    solve_blocks(ws[3], ws[4], ws[2], ws[5], ws[8], ws[9], ws[10], ws[7], b[o:o + n], fac,
                 ws[11], ws[13])


@njit(cache=True, inline="always")
def error_norm(y, y1, K, o, rtol, atol, p):
    """RMS error with the concentrations' absolute tolerance scaled by the cell widths."""
    n = int(p[F_N])
    nc = 3 * n
    ntot = y.shape[0]
    dx1, dxw, dx2 = _widths(y, p)
    err = 0.0
    for i in range(ntot):
        if i < 3 * nc:
            k = i // 3
            dx = dx1 if k < n else (dxw if k < 2 * n else dx2)
            s_i = atol * dx + rtol * max(abs(y[i]), abs(y1[i]))
        else:
            s_i = atol + rtol * max(abs(y[i]), abs(y1[i]))
        e = K[o + i] / s_i
        err += e * e
    return np.sqrt(err / ntot)


# The core's functions that take the workspace tuple ``ws`` (17 arrays) are inlined
# wrappers of compiled functions that do not: a compiled function with ``ws`` in its
# signature unpacks all 17 arrays in its Python entry wrapper, about 0.08 s of compilation
# each.

@njit(cache=True, inline="always")
def event(y, p, modes, gel, which, ws):
    return event_value(y, p, modes, gel, which)


@njit(cache=True, inline="always")
def switch(y, p, modes, gel, which, t, merge_tol, ws, f, swt, swn, evt, evi, nev):
    return switch_modes(y, p, modes, gel, which, t, merge_tol, ws[15], f, swt, swn, evt, evi,
                        nev)


@njit(cache=True)
def switch_modes(y, p, modes, gel, which, t, merge_tol, yp, f, swt, swn, evt, evi, nev):
    """Switch ``gel`` (and the other gel if it crosses within ``merge_tol``); a switch back
    within the sliding window of the previous one puts the gel in the sliding state."""
    ntot = y.shape[0]
    other = 1 - gel
    merge_other = False
    if modes[other] != 2:
        go = event_value(y, p, modes, other, I0)
        merge_other = go >= 0.0
        if not merge_other:
            # does the other gel cross within merge_tol too?
            rate(y, p, modes, f)
            for i in range(ntot):
                yp[i] = y[i] + 1e-6 * f[i]
            speed = (event_value(yp, p, modes, other, I0) - go) / 1e-6
            if speed > 0.0 and -go <= speed * merge_tol:
                merge_other = True
    status = OK
    var = -1
    for g_ in range(2):
        if g_ != gel and not merge_other:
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
        # a switch back within the sliding window of the previous one: the gel is held at
        # the threshold, so it slides (equivalent control)
        if t - core.last_switch(swt, swn, g_) < p[F_SLIDEWIN]:
            new_mode = 2
            nev = core.log_event(evt, evi, nev, t, g_, EV_SLIDE_IN, merged)
        modes[g_] = new_mode
        if core.note_switch(swt, swn, g_, t):
            status = FAIL_CHATTER
            var = g_
    return nev, status, var


@njit(cache=True, inline="always")
def begin_segment(y, p, modes, E, lo, hi, first, ws):
    return begin_strain(y, p, E, lo, hi)


@njit(cache=True)
def begin_strain(y, p, E, lo, hi):
    """A new strain level (:func:`begin_segment`); a change of strain acts on gel 2
    undrained: its width scales by (1-E_old)/(1-E_new) at fixed Phi and concentrations, the
    water gap gives up the width."""
    n = int(p[F_N])
    nc = 3 * n
    stepped = E != p[F_E]
    if stepped:
        scale = (1.0 - p[F_E]) / (1.0 - E)
        a2_old = y[3 * nc + 1]
        a2_new = a2_old * scale
        dxw_old = (p[F_ELL] - y[3 * nc] - a2_old) / n
        dxw_new = (p[F_ELL] - y[3 * nc] - a2_new) / n
        if dxw_new <= 0.0:
            return FAIL_GEOMETRY, 3 * nc + 1, False
        for k in range(2 * n, 3 * n):
            for s in range(3):
                y[3 * k + s] *= scale
        for k in range(n, 2 * n):
            for s in range(2):
                y[3 * k + s] *= dxw_new / dxw_old
        y[3 * nc + 1] = a2_new
    p[F_E] = E
    p[F_PHI2LO] = lo
    p[F_PHI2HI] = hi
    return OK, -1, stepped


@njit(cache=True, inline="always")
def kick(y, p, modes, h, ws):
    langevin_kick_cells(y, p, h)


@njit(cache=True, inline="always")
def check(y, p, atol):
    """Finite, non-negative amounts (beyond 1e3 atol), gels of positive width that do not
    touch."""
    n = int(p[F_N])
    nc = 3 * n
    for i in range(y.shape[0]):
        if not np.isfinite(y[i]):
            return FAIL_NAN, i
        if i < 3 * nc and y[i] < -1e3 * atol:
            return FAIL_NEGATIVE, i
    if y[3 * nc] <= 0.0 or y[3 * nc + 1] <= 0.0 or y[3 * nc] + y[3 * nc + 1] >= p[F_ELL]:
        return FAIL_GEOMETRY, 3 * nc
    return OK, -1


@njit(cache=True, inline="always")
def record(t, y, p, modes, ws, rec, i):
    _summary(t, y, p, modes, rec[i])


def workspace(ntot: int, cells: int) -> tuple:
    """Scratch arrays of :func:`advance` for ``ntot = 9 cells + 2`` states."""
    nc = 3 * cells
    return (np.zeros((nc, 3, 3)), np.zeros((nc, 3, 3)), np.zeros((nc, 3, 3)),
            np.zeros((nc, 3, 3)), np.zeros((nc, 3, 3)), np.zeros((nc, 3), dtype=np.int64),
            np.zeros((ntot, 4)), np.zeros((4, ntot)), np.zeros((ntot, 4)), np.zeros((4, 4)),
            np.zeros(4, dtype=np.int64), np.empty(3), np.empty(ntot), np.empty(4),
            np.empty(ntot), np.empty(ntot), np.empty(ntot))


step, advance, advance_noisy = core.specialise(sys.modules[__name__])
"""The core (:mod:`hgchan.channel._rodas`) compiled with this model."""


def ahead_plan() -> list[tuple[Any, tuple]]:
    """What a helper process compiles while the first full-model run compiles :func:`advance`
    (:mod:`hgchan.channel._ahead`): ``(dispatcher, signature)`` of functions that
    ``advance`` reaches late in its own compilation, with the argument types of their calls
    in :func:`jacobian_blocks`, :func:`factor`, :func:`solve` and :func:`switch`.

    Without the helper, ``advance`` reaches the Jacobian's cell blocks about 3 s into its
    compilation, the block factorisation and solve at 6 s and the switch at 10 s; with the
    cell blocks loaded, the factorisation at about 4 s. The helper starts with the cell
    blocks, then the solve (it compiles the block solve that the factorisation calls too:
    with the factorisation first, the solve came a few milliseconds late), then the
    factorisation and the switch. Not planned:

    - the right-hand side, and what comes before it: too early for the helper;
    - the step and the event location: they call the right-hand side;
    - the velocity columns, reached right after the cell blocks: planned, they made the
      factorisation late (measured).

    test_ahead checks these signatures against a run.
    """
    from numba import typeof, types

    cells = 2
    ntot = 9 * cells + 2
    ws = [typeof(a) for a in workspace(ntot, cells)]
    vec, ivec = typeof(np.zeros(ntot)), typeof(np.zeros(2, dtype=np.int64))
    mat, imat = typeof(np.zeros((2, 2))), typeof(np.zeros((2, 2), dtype=np.int64))
    f, i = types.float64, types.int64
    return [
        (cell_blocks, (vec, vec, ivec, f, f, ws[0], ws[1], ws[2])),
        (solve_blocks, (ws[3], ws[4], ws[2], ws[5], ws[8], ws[9], ws[10], ws[7], vec, f,
                        ws[11], ws[13])),
        (factor_blocks, (f, ws[0], ws[1], ws[2], ws[6], ws[7], ws[3], ws[4], ws[5], ws[8],
                         ws[9], ws[10], i, ws[11], ws[12])),
        (switch_modes, (vec, vec, ivec, i, i, f, f, ws[15], vec, mat, ivec, vec, imat, i)),
    ]


stamp_cached(globals())  # recompiled when any kernel source changes (see _cache)
