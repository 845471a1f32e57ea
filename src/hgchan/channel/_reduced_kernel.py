r"""Compiled core of the reduced channel: right-hand side, Jacobian, Rodas4 with events.

Everything here is a numba ``njit(cache=True)`` function of plain arrays, so it compiles once
per machine (cached on disk) and a whole transmission runs without returning to Python.

State ``y = (X1, Y1, X2, Y2)``; parameters in the float array ``p`` (indices ``P_*``);
the switching state of each gel in ``modes``: 0 swollen (``Y_i`` below ``Y*``),
1 deswollen (above), 2 sliding on ``Y_i = Y*`` (Filippov).

Integrator: RODAS4 (Hairer & Wanner, *Solving ODEs II*, §IV.7), a 6-stage, order-4(3),
L-stable, stiffly accurate Rosenbrock method, in the form

.. math::

    (\tfrac{1}{h\gamma} I - J) K_i = f\Big(y_0 + \sum_{j<i} a_{ij} K_j\Big)
                                      + \sum_{j<i} \tfrac{c_{ij}}{h} K_j,
    \qquad y_1 = y_0 + \sum_j m_j K_j,\quad \mathrm{err} = K_6 .

It is linearly implicit (one LU of a 4x4 matrix per step, no Newton iteration), so a
restart after an event costs nothing and the coupling stiffness at large Q does not limit
the step.

Events: a threshold crossing of gel i is a root of :math:`g = Y_i - Y^*` in the direction
its mode watches. The root is found on the exact step map :math:`h \mapsto g(\Phi_h(y_0))`
(Illinois method), so the state after the event is integrated exactly to it, never
interpolated; the bracket end on the crossed side is kept, so the restart cannot fire a
false re-crossing. Crossings of the other gel within ``merge_tol`` of the first are switched
together. After a switch the new vector field is checked: if it points back across the
threshold while the old one pointed forward, the gel enters a Filippov sliding mode
(convex combination of both fields with :math:`\dot Y_i = 0`), left when either field stops
pointing at the threshold.
"""

from __future__ import annotations

import numpy as np
from numba import literal_unroll, njit

# parameter vector layout
P_A, P_B, P_Q, P_YS, P_K1, P_K2, P_PHIINF, P_PHI2LO, P_PHI2HI, P_E = range(10)
P_RATELAW, P_GAP, P_ELL, P_STORAGE, P_INVDA, P_NOISE, P_NOISEDT = 10, 11, 12, 13, 14, 15, 16
P_TABLE = 17  # (r1, r2, w1, w2) for modes (0,0), (0,1), (1,0), (1,1): see fill_table
N_PARAMS = P_TABLE + 16

# event kinds in the event log
EV_DESWELL, EV_RESWELL, EV_SLIDE_IN, EV_SLIDE_OUT, EV_STRAIN = 1, 0, 2, 3, 4

# status codes
OK, FAIL_STEPS, FAIL_HMIN, FAIL_NAN, FAIL_NEGATIVE, FAIL_CHATTER = 0, 1, 2, 3, 4, 5

# RODAS4 coefficients (Hairer & Wanner; transformed form)
_GAMMA = 0.25
_A21 = 1.544
_A31, _A32 = 0.9466785280815826, 0.2557011698983284
_A41, _A42, _A43 = 3.314825187068521, 2.896124015972201, 0.9986419139977817
_A51, _A52, _A53, _A54 = (1.221224509226641, 6.019134481288629, 12.53708332932087,
                          -0.6878860361058950)
_C21 = -5.6688
_C31, _C32 = -2.430093356833875, -0.2063599157091915
_C41, _C42, _C43 = -0.1073529058151375, -9.594562251023355, -20.47028614809616
_C51, _C52, _C53, _C54 = (7.496443313967647, -10.24680431464352, -33.99990352819905,
                          11.70890893206160)
_C61, _C62, _C63, _C64, _C65 = (8.083246795921522, -7.981132988064893, -31.52159432874371,
                                16.31930543123136, -6.058818238834054)


@njit(cache=True, inline="always")
def gel_phis(p, m1, m2):
    """Polymer fractions (Phi1, Phi2) of the two gels in the pure modes m1, m2 (0 or 1)."""
    phi1 = p[P_PHIINF] if m1 == 1 else 1.0
    phi2 = p[P_PHI2HI] if m2 == 1 else p[P_PHI2LO]
    return phi1, phi2


@njit(cache=True)
def _mode_coefficients(p, m1, m2):
    """Reaction multipliers and coupling weights of both gels in pure modes."""
    phi1, phi2 = gel_phis(p, m1, m2)
    return coefficients_for(p, phi1, phi2)


@njit(cache=True)
def coefficients_for(p, phi1, phi2):
    """Reaction multipliers and coupling weights at given polymer fractions."""
    E = p[P_E]
    a1 = 1.0 / phi1
    a2 = 1.0 / ((1.0 - E) * phi2)
    if p[P_RATELAW] == 0.0:
        r1 = p[P_K1] * phi1
        r2 = p[P_K2] * phi2
    else:
        r1 = p[P_K1]
        r2 = p[P_K2]
    q = p[P_Q]
    gap = p[P_ELL] - a1 - a2
    if gap < 1e-3 * p[P_ELL]:
        gap = 1e-3 * p[P_ELL]
    if p[P_GAP] != 0.0:
        q = q * p[P_ELL] / gap
    if p[P_STORAGE] != 0.0:
        # the gap's linear profile stores gap*(c1 + c2)/2: half of it lumped onto each gel
        v1 = a1 + 0.5 * gap
        v2 = a2 + 0.5 * gap
        return r1 * a1 / v1, r2 * a2 / v2, q / v1, q / v2
    return r1, r2, q / a1, q / a2


@njit(cache=True)
def fill_table(p):
    """Tabulate the coefficients of the four pure modes in ``p`` (after E or Phi2 change).

    They depend on the modes and the strain only, so the right-hand side reads them instead
    of recomputing four divisions per call.
    """
    for m1 in range(2):
        for m2 in range(2):
            r1, r2, w1, w2 = _mode_coefficients(p, m1, m2)
            base = P_TABLE + 4 * (2 * m1 + m2)
            p[base] = r1
            p[base + 1] = r2
            p[base + 2] = w1
            p[base + 3] = w2


@njit(cache=True, inline="always")
def _coefficients(p, m1, m2):
    base = P_TABLE + 4 * (2 * m1 + m2)
    return p[base], p[base + 1], p[base + 2], p[base + 3]


@njit(cache=True, inline="always")
def _species_at(y, p, r1, r2, w1, w2, out, o):
    """Brusselator kinetics plus coupling of both gels into ``out[o:o+4]``."""
    A = p[P_A]
    B = p[P_B]
    X1, Y1, X2, Y2 = y[0], y[1], y[2], y[3]
    q1 = X1 * X1 * Y1
    q2 = X2 * X2 * Y2
    out[o] = r1 * (A + q1 - (1.0 + B) * X1) + w1 * (X2 - X1)
    out[o + 1] = r1 * (B * X1 - q1) + w1 * (Y2 - Y1)
    out[o + 2] = r2 * (A + q2 - (1.0 + B) * X2) + w2 * (X1 - X2)
    out[o + 3] = r2 * (B * X2 - q2) + w2 * (Y1 - Y2)


@njit(cache=True, inline="always")
def rhs4_at(y, p, m1, m2, out, o):
    """The 4-state right-hand side in pure modes (the hot path: no calls, no branches on
    the variant; the coefficients come from the mode table)."""
    r1, r2, w1, w2 = _coefficients(p, m1, m2)
    _species_at(y, p, r1, r2, w1, w2, out, o)


@njit(cache=True)
def rhs_lumped_at(y, p, m1, m2, out, o):
    """Lumped swelling: the state carries (Phi1, Phi2), relaxing to the mode's equilibrium
    at rate 1/Da; they set the coefficients."""
    r1, r2, w1, w2 = coefficients_for(p, y[4], y[5])
    eq1, eq2 = gel_phis(p, m1, m2)
    out[o + 4] = (eq1 - y[4]) * p[P_INVDA]
    out[o + 5] = (eq2 - y[5]) * p[P_INVDA]
    _species_at(y, p, r1, r2, w1, w2, out, o)


@njit(cache=True, inline="always")
def rhs_pure_at(y, p, m1, m2, out, o):
    """Right-hand side with both gels in pure (non-sliding) modes, into ``out[o:o+n]``."""
    if y.shape[0] == 6:
        rhs_lumped_at(y, p, m1, m2, out, o)
    else:
        rhs4_at(y, p, m1, m2, out, o)


@njit(cache=True, inline="always")
def rhs_pure(y, p, m1, m2, out):
    """Right-hand side with both gels in pure (non-sliding) modes."""
    rhs_pure_at(y, p, m1, m2, out, 0)


@njit(cache=True)
def sliding_fraction(y, p, modes, gel, tmp):
    """Filippov weight alpha of the deswollen field for a sliding gel (dY_gel/dt = 0)."""
    m1 = modes[0] if modes[0] != 2 else 0
    m2 = modes[1] if modes[1] != 2 else 0
    if gel == 0:
        rhs_pure(y, p, 0, m2, tmp)
        f0 = tmp[1]
        rhs_pure(y, p, 1, m2, tmp)
        f1 = tmp[1]
    else:
        rhs_pure(y, p, m1, 0, tmp)
        f0 = tmp[3]
        rhs_pure(y, p, m1, 1, tmp)
        f1 = tmp[3]
    d = f0 - f1
    if d == 0.0:
        return 0.5
    a = f0 / d
    return min(1.0, max(0.0, a))


@njit(cache=True)
def rhs(y, p, modes, out, tmp):
    """Right-hand side for any modes; a sliding gel uses the Filippov combination."""
    if modes[0] != 2 and modes[1] != 2:
        rhs_pure(y, p, modes[0], modes[1], out)
        return
    # one sliding gel at a time is combined; a second sliding gel is frozen at alpha
    if modes[0] == 2:
        gel = 0
    else:
        gel = 1
    alpha = sliding_fraction(y, p, modes, gel, tmp)
    other = modes[1 - gel] if modes[1 - gel] != 2 else 0
    if gel == 0:
        rhs_pure(y, p, 0, other, out)
        rhs_pure(y, p, 1, other, tmp)
    else:
        rhs_pure(y, p, other, 0, out)
        rhs_pure(y, p, other, 1, tmp)
    for k in range(out.shape[0]):
        out[k] = (1.0 - alpha) * out[k] + alpha * tmp[k]


@njit(cache=True, inline="always")
def jac_pure(y, p, m1, m2, J):
    """Analytic Jacobian of :func:`rhs_pure`."""
    r1, r2, w1, w2 = _coefficients(p, m1, m2)
    B = p[P_B]
    X1, Y1, X2, Y2 = y[0], y[1], y[2], y[3]
    J[:, :] = 0.0
    J[0, 0] = r1 * (2.0 * X1 * Y1 - (1.0 + B)) - w1
    J[0, 1] = r1 * X1 * X1
    J[0, 2] = w1
    J[1, 0] = r1 * (B - 2.0 * X1 * Y1)
    J[1, 1] = -r1 * X1 * X1 - w1
    J[1, 3] = w1
    J[2, 0] = w2
    J[2, 2] = r2 * (2.0 * X2 * Y2 - (1.0 + B)) - w2
    J[2, 3] = r2 * X2 * X2
    J[3, 1] = w2
    J[3, 2] = r2 * (B - 2.0 * X2 * Y2)
    J[3, 3] = -r2 * X2 * X2 - w2


@njit(cache=True)
def jac(y, p, modes, J, f0, tmp, ytmp, ftmp):
    """Jacobian: analytic in pure modes, forward differences while a gel slides or when
    the state carries the polymer fractions (lumped swelling)."""
    if modes[0] != 2 and modes[1] != 2 and y.shape[0] == 4:
        jac_pure(y, p, modes[0], modes[1], J)
        return
    n = y.shape[0]
    rhs(y, p, modes, f0, tmp)
    for k in range(n):
        ytmp[k] = y[k]
    for k in range(n):
        dk = 1e-7 * max(1.0, abs(y[k]))
        ytmp[k] = y[k] + dk
        rhs(ytmp, p, modes, ftmp, tmp)
        for i in range(n):
            J[i, k] = (ftmp[i] - f0[i]) / dk
        ytmp[k] = y[k]


@njit(cache=True, inline="always")
def _lu_factor(M, piv):
    """In-place LU with partial pivoting of a small dense matrix."""
    _lu_factor_n(M, piv, M.shape[0])


@njit(cache=True, inline="always")
def _lu_factor_n(M, piv, n):
    """:func:`_lu_factor` of the leading n x n block (a literal n unrolls the loops)."""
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
def _lu_solve(M, piv, b):
    n = M.shape[0]
    for k in range(n):
        if piv[k] != k:
            t = b[k]
            b[k] = b[piv[k]]
            b[piv[k]] = t
    for i in range(n):
        s = b[i]
        for j in range(i):
            s -= M[i, j] * b[j]
        b[i] = s
    for i in range(n - 1, -1, -1):
        s = b[i]
        for j in range(i + 1, n):
            s -= M[i, j] * b[j]
        b[i] = s / M[i, i]


@njit(cache=True, inline="always")
def _lu_solve_at(M, piv, b, o):
    """:func:`_lu_solve` on ``b[o:o+n]`` (no array views in the hot loop)."""
    _lu_solve_n(M, piv, b, o, M.shape[0])


@njit(cache=True, inline="always")
def _lu_solve_n(M, piv, b, o, n):
    """:func:`_lu_solve_at` with the size given (a literal n unrolls the loops)."""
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


_STAGES = (0, 1, 2, 3, 4, 5)


@njit(cache=True, inline="always")
def _stage_input(s, y0, K, ys, n):
    """Argument of RODAS4 stage s: y0 + sum_j a_sj K_j (stage 5 adds K_4 to stage 4's)."""
    if s == 0:
        for i in range(n):
            ys[i] = y0[i]
    elif s == 1:
        for i in range(n):
            ys[i] = y0[i] + _A21 * K[i]
    elif s == 2:
        for i in range(n):
            ys[i] = y0[i] + _A31 * K[i] + _A32 * K[n + i]
    elif s == 3:
        for i in range(n):
            ys[i] = y0[i] + _A41 * K[i] + _A42 * K[n + i] + _A43 * K[2 * n + i]
    elif s == 4:
        for i in range(n):
            ys[i] = (y0[i] + _A51 * K[i] + _A52 * K[n + i] + _A53 * K[2 * n + i]
                     + _A54 * K[3 * n + i])
    else:
        for i in range(n):
            ys[i] = ys[i] + K[4 * n + i]


@njit(cache=True, inline="always")
def _stage_correction(s, K, c, n):
    """Add sum_j c_sj/h K_j to stage s's right-hand side (c = 1/h)."""
    o = s * n
    if s == 1:
        for i in range(n):
            K[o + i] += c * _C21 * K[i]
    elif s == 2:
        for i in range(n):
            K[o + i] += c * (_C31 * K[i] + _C32 * K[n + i])
    elif s == 3:
        for i in range(n):
            K[o + i] += c * (_C41 * K[i] + _C42 * K[n + i] + _C43 * K[2 * n + i])
    elif s == 4:
        for i in range(n):
            K[o + i] += c * (_C51 * K[i] + _C52 * K[n + i] + _C53 * K[2 * n + i]
                             + _C54 * K[3 * n + i])
    elif s == 5:
        for i in range(n):
            K[o + i] += c * (_C61 * K[i] + _C62 * K[n + i] + _C63 * K[2 * n + i]
                             + _C64 * K[3 * n + i] + _C65 * K[4 * n + i])


@njit(cache=True)
def rodas4_step(y0, h, p, modes, J, y1, K, M, piv, ys, f, tmp):
    """One RODAS4 step of size h from y0 with Jacobian J; writes y1.

    ``K`` is flat, stage s in ``K[s*n:(s+1)*n]``; the last stage ``K[5n:6n]`` is the local
    error estimate. The stages are unrolled at compile time (``literal_unroll``) and the
    4-state pure-mode right-hand side is evaluated in place: no array views and no calls
    in the hot loop (measured 2x faster per step than a stage loop over views).
    """
    n = y0.shape[0]
    fac = 1.0 / (h * _GAMMA)
    c = 1.0 / h
    if n == 4 and modes[0] != 2 and modes[1] != 2:
        m1 = modes[0]
        m2 = modes[1]
        for i in range(4):
            for j in range(4):
                M[i, j] = -J[i, j]
            M[i, i] += fac
        _lu_factor_n(M, piv, 4)
        for s in literal_unroll(_STAGES):
            _stage_input(s, y0, K, ys, 4)
            rhs4_at(ys, p, m1, m2, K, s * 4)
            _stage_correction(s, K, c, 4)
            _lu_solve_n(M, piv, K, s * 4, 4)
    else:
        for i in range(n):
            for j in range(n):
                M[i, j] = -J[i, j]
            M[i, i] += fac
        _lu_factor(M, piv)
        for s in range(6):
            _stage_input(s, y0, K, ys, n)
            rhs(ys, p, modes, f, tmp)
            for i in range(n):
                K[s * n + i] = f[i]
            _stage_correction(s, K, c, n)
            _lu_solve_at(M, piv, K, s * n)
    for i in range(n):
        y1[i] = ys[i] + K[5 * n + i]


@njit(cache=True)
def _event_value(y, p, modes, gel, which, tmp):
    """Event function of one gel. which=0: threshold; 1, 2: sliding exits."""
    if which == 0:
        return y[1 + 2 * gel] - p[P_YS]
    m1 = modes[0] if modes[0] != 2 else 0
    m2 = modes[1] if modes[1] != 2 else 0
    if gel == 0:
        rhs_pure(y, p, 0 if which == 1 else 1, m2, tmp)
        return tmp[1]
    rhs_pure(y, p, m1, 0 if which == 1 else 1, tmp)
    return tmp[3]


@njit(cache=True, inline="always")
def _crossed(mode, which, g):
    """Has an event function reached the side that fires, for a gel in this mode?"""
    if mode == 0:
        return g >= 0.0           # watching Y rise through Y*
    if mode == 1:
        return g <= 0.0           # watching Y fall through Y*
    if which == 1:
        return g <= 0.0           # swollen field stops pushing up: leave to swollen
    return g >= 0.0               # deswollen field stops pushing down: leave to deswollen


@njit(cache=True)
def reject_factor(err):
    """Step-size factor after a rejected step: 0.9 err^(-1/4), at least 0.2."""
    return max(0.2, 0.9 / np.sqrt(np.sqrt(err)))


@njit(cache=True)
def accept_factor(err, h, h_acc, err_acc, after_reject):
    """Step-size factor after an accepted step: Gustafsson's predictive controller (as in
    Hairer's RODAS), in [0.2, 6], not growing right after a rejection.

    Returns ``(factor, err_acc)`` where ``err_acc`` is the error to remember for the next
    prediction (``h_acc`` is the caller's ``h``).
    """
    err_c = max(err, 1e-10)
    root = np.sqrt(np.sqrt(err_c))
    fac = min(6.0, max(0.2, 0.9 / root))
    if h_acc > 0.0:
        fac_g = (h / h_acc) * np.sqrt(np.sqrt(err_acc / err_c)) * 0.9 / root
        fac = min(fac, min(6.0, max(0.2, fac_g)))
    if after_reject:
        fac = min(fac, 1.0)
    return fac, max(1e-2, err_c)


@njit(cache=True, inline="always")
def illinois_update(crossed, hx, gx, lo, hi, glo, ghi, side):
    """One Illinois (modified regula falsi) bracket update for an event root in [lo, hi].

    ``crossed``: the trial point ``hx`` lies on the far side of the event. Returns the new
    ``(lo, hi, glo, ghi, side)``; the end kept twice in a row has its value halved.
    """
    if crossed:
        if side == 1:
            glo *= 0.5
        return lo, hx, glo, gx, 1
    if side == -1:
        ghi *= 0.5
    return hx, hi, gx, ghi, -1


@njit(cache=True)
def _grow2(a, cap):
    b = np.empty((cap, a.shape[1]), dtype=a.dtype)
    b[: a.shape[0]] = a
    return b


@njit(cache=True)
def _grow1(a, cap):
    b = np.empty(cap, dtype=a.dtype)
    b[: a.shape[0]] = a
    return b


@njit(cache=True, inline="always")
def _store(t, y, p, modes, tbuf, ybuf, phibuf, ebuf, nout, tmp):
    if nout >= tbuf.shape[0]:
        cap = 2 * tbuf.shape[0]
        tbuf = _grow1(tbuf, cap)
        ybuf = _grow2(ybuf, cap)
        phibuf = _grow2(phibuf, cap)
        ebuf = _grow1(ebuf, cap)
    tbuf[nout] = t
    for k in range(y.shape[0]):
        ybuf[nout, k] = y[k]
    for gel in range(2):
        if y.shape[0] == 6:
            phibuf[nout, gel] = y[4 + gel]
        elif modes[gel] == 2:
            a = sliding_fraction(y, p, modes, gel, tmp)
            lo1, lo2 = gel_phis(p, 0, 0)
            hi1, hi2 = gel_phis(p, 1, 1)
            lo = lo1 if gel == 0 else lo2
            hi = hi1 if gel == 0 else hi2
            phibuf[nout, gel] = (1.0 - a) * lo + a * hi
        else:
            ph1, ph2 = gel_phis(p, modes[0], modes[1])
            phibuf[nout, gel] = ph1 if gel == 0 else ph2
    ebuf[nout] = p[P_E]
    return tbuf, ybuf, phibuf, ebuf, nout + 1


@njit(cache=True)
def _log_event(t, gel, kind, merged, ev_t, ev_i, nev):
    if nev >= ev_t.shape[0]:
        cap = 2 * ev_t.shape[0]
        ev_t = _grow1(ev_t, cap)
        ev_i = _grow2(ev_i, cap)
    ev_t[nev] = t
    ev_i[nev, 0] = gel
    ev_i[nev, 1] = kind
    ev_i[nev, 2] = merged
    return ev_t, ev_i, nev + 1


@njit(cache=True)
def langevin_kick(y, p, modes, h):
    r"""Chemical Langevin increment over a step h, added after the deterministic step.

    Each Brusselator reaction j of gel i (propensity :math:`r_i a_j`: :math:`A`,
    :math:`X^2Y`, :math:`BX`, :math:`X`, stoichiometry (1,0), (1,-1), (-1,1), (-1,0)) adds
    :math:`\nu_j\,\sigma_i\sqrt{r_i a_j h}\,\xi_j` with :math:`\sigma_i = \sigma/\sqrt{a_i}`
    (``chemical_noise`` over the square root of the gel's volume: fewer molecules in a
    smaller gel). Concentrations are reflected at zero. Operator splitting with the
    deterministic step: weak order 1/2, so the step is capped at ``P_NOISEDT``.
    """
    A = p[P_A]
    B = p[P_B]
    for gel in range(2):
        m1 = modes[0] if modes[0] != 2 else 0
        m2 = modes[1] if modes[1] != 2 else 0
        if y.shape[0] == 6:
            r1, r2, w1, w2 = coefficients_for(p, y[4], y[5])
            phi = y[4 + gel]
        else:
            r1, r2, w1, w2 = _coefficients(p, m1, m2)
            ph1, ph2 = gel_phis(p, m1, m2)
            phi = ph1 if gel == 0 else ph2
        r = r1 if gel == 0 else r2
        width = 1.0 / phi if gel == 0 else 1.0 / ((1.0 - p[P_E]) * phi)
        sig = p[P_NOISE] / np.sqrt(width) * np.sqrt(h)
        X = y[2 * gel]
        Y = y[2 * gel + 1]
        s1 = np.sqrt(max(r * A, 0.0)) * np.random.normal()
        s2 = np.sqrt(max(r * X * X * Y, 0.0)) * np.random.normal()
        s3 = np.sqrt(max(r * B * X, 0.0)) * np.random.normal()
        s4 = np.sqrt(max(r * X, 0.0)) * np.random.normal()
        y[2 * gel] = abs(X + sig * (s1 + s2 - s3 - s4))
        y[2 * gel + 1] = abs(Y + sig * (s3 - s2))


@njit(cache=True)
def integrate(y0, p, seg_times, seg_E, seg_phi2lo, seg_phi2hi, rtol, atol, h0, max_steps,
              merge_tol, record, seed):
    """Integrate the reduced channel over all strain segments.

    Returns ``(status, info_t, info_var, t, y, phi, E, ev_t, ev_i, counters)`` where
    ``counters = (steps, rejected, rhs_evals, jac_evals, root_steps)``.
    With ``record`` false only event times and the final state are kept (fast sweeps).
    """
    n = y0.shape[0]
    p = p.copy()
    y = y0.copy()
    y1 = np.empty(n)
    ytry = np.empty(n)
    ys = np.empty(n)
    f = np.empty(n)
    tmp = np.empty(n)
    f0 = np.empty(n)
    ytmp = np.empty(n)
    ftmp = np.empty(n)
    K = np.empty(6 * n)
    M = np.empty((n, n))
    J = np.empty((n, n))
    piv = np.empty(n, dtype=np.int64)
    modes = np.zeros(2, dtype=np.int64)
    last_switch = np.full((2, 8), -1e300)
    n_switch = np.zeros(2, dtype=np.int64)

    cap = 4096
    tbuf = np.empty(cap)
    ybuf = np.empty((cap, n))
    phibuf = np.empty((cap, 2))
    ebuf = np.empty(cap)
    nout = 0
    ev_t = np.empty(256)
    ev_i = np.empty((256, 3), dtype=np.int64)
    nev = 0
    steps = 0
    rejected = 0
    root_steps = 0
    jac_evals = 0
    status = OK
    neg_tol = max(1e-6, 100.0 * atol)
    info_t = 0.0
    info_var = -1

    for gel in range(2):
        modes[gel] = 1 if y[1 + 2 * gel] > p[P_YS] else 0
    noisy = p[P_NOISE] > 0.0
    if noisy:
        np.random.seed(seed)

    t = seg_times[0]
    h = h0
    h_acc = 0.0
    err_acc = 1.0
    reject_streak = False
    jac_valid = False
    nseg = seg_E.shape[0]
    for seg in range(nseg):
        p[P_E] = seg_E[seg]
        p[P_PHI2LO] = seg_phi2lo[seg]
        p[P_PHI2HI] = seg_phi2hi[seg]
        fill_table(p)
        if seg > 0:
            ev_t, ev_i, nev = _log_event(t, 1, EV_STRAIN, 0, ev_t, ev_i, nev)
        # a switch in strain may start or end sliding of gel 2; re-check its field
        if modes[1] == 2:
            g1 = _event_value(y, p, modes, 1, 1, tmp)
            g2 = _event_value(y, p, modes, 1, 2, tmp)
            if g1 <= 0.0:
                modes[1] = 0
            elif g2 >= 0.0:
                modes[1] = 1
        tbuf, ybuf, phibuf, ebuf, nout = _store(t, y, p, modes, tbuf, ybuf, phibuf, ebuf,
                                                nout, tmp)
        t_end = seg_times[seg + 1]
        while t < t_end:
            if steps + rejected >= max_steps:
                return (FAIL_STEPS, t, -1, tbuf[:nout], ybuf[:nout], phibuf[:nout],
                        ebuf[:nout], ev_t[:nev], ev_i[:nev],
                        np.array([steps, rejected, 0, jac_evals, root_steps]))
            last = False
            if noisy and h > p[P_NOISEDT]:
                h = p[P_NOISEDT]
            if t + h >= t_end:
                h = t_end - t
                last = True
            if h < 1e-14 * max(1.0, abs(t)):
                return (FAIL_HMIN, t, -1, tbuf[:nout], ybuf[:nout], phibuf[:nout],
                        ebuf[:nout], ev_t[:nev], ev_i[:nev],
                        np.array([steps, rejected, 0, jac_evals, root_steps]))
            if not jac_valid:  # after a rejection y, modes and p, and so J, are unchanged
                if modes[0] != 2 and modes[1] != 2 and n == 4:
                    jac_pure(y, p, modes[0], modes[1], J)
                else:
                    jac(y, p, modes, J, f0, tmp, ytmp, ftmp)
                jac_evals += 1
            jac_valid = False
            rodas4_step(y, h, p, modes, J, y1, K, M, piv, ys, f, tmp)
            err = 0.0
            for i in range(n):
                sc = atol + rtol * max(abs(y[i]), abs(y1[i]))
                e = K[5 * n + i] / sc
                err += e * e
            err = np.sqrt(err / n)
            if not np.isfinite(err):
                err = 1e10
            if err > 1.0:
                rejected += 1
                h *= reject_factor(err)
                reject_streak = True
                jac_valid = True
                continue
            # accepted step: look for events in [t, t + h]
            first_gel = -1
            first_which = -1
            first_frac = 2.0
            for gel in range(2):
                nwhich = 1 if modes[gel] != 2 else 2
                for w in range(nwhich):
                    which = 0 if modes[gel] != 2 else w + 1
                    if which == 0:
                        ga = y[1 + 2 * gel] - p[P_YS]
                        gb = y1[1 + 2 * gel] - p[P_YS]
                    else:
                        ga = _event_value(y, p, modes, gel, which, tmp)
                        gb = _event_value(y1, p, modes, gel, which, tmp)
                    if (not _crossed(modes[gel], which, ga)) and _crossed(modes[gel], which,
                                                                          gb):
                        frac = ga / (ga - gb) if ga != gb else 1.0
                        if frac < first_frac:
                            first_frac = frac
                            first_gel = gel
                            first_which = which
            if first_gel >= 0:
                # Illinois on the exact step map h' -> g(step(y, h'))
                gel = first_gel
                which = first_which
                lo = 0.0
                glo = _event_value(y, p, modes, gel, which, tmp)
                hi = h
                ghi = _event_value(y1, p, modes, gel, which, tmp)
                for i in range(n):
                    ytry[i] = y1[i]
                side = 0
                hx = hi
                for it in range(80):
                    if glo != ghi:
                        hx = hi - ghi * (hi - lo) / (ghi - glo)
                    else:
                        hx = 0.5 * (lo + hi)
                    if not (lo < hx < hi):
                        hx = 0.5 * (lo + hi)
                    rodas4_step(y, hx, p, modes, J, ys, K, M, piv, f0, f, tmp)
                    root_steps += 1
                    gx = _event_value(ys, p, modes, gel, which, tmp)
                    crossed = _crossed(modes[gel], which, gx)
                    if crossed:
                        for i in range(n):
                            ytry[i] = ys[i]
                    lo, hi, glo, ghi, side = illinois_update(crossed, hx, gx, lo, hi, glo,
                                                             ghi, side)
                    if hi - lo <= 1e-12 * max(1.0, abs(t)) + 1e-15:
                        break
                # ytry: state integrated exactly to the event (crossed side)
                h_used = hi
                t_ev = t + h_used
                for i in range(n):
                    y[i] = ytry[i]
                t = t_ev
                steps += 1
                if record:
                    tbuf, ybuf, phibuf, ebuf, nout = _store(t, y, p, modes, tbuf, ybuf,
                                                            phibuf, ebuf, nout, tmp)
                # switch this gel and any gel whose crossing lies within merge_tol
                switched = np.zeros(2, dtype=np.int64)
                switched[gel] = 1
                other = 1 - gel
                if modes[other] != 2:
                    go = _event_value(y, p, modes, other, 0, tmp)
                    rhs(y, p, modes, f, tmp)
                    rate = f[1 + 2 * other]
                    heading = (modes[other] == 0 and rate > 0.0) or (
                        modes[other] == 1 and rate < 0.0)
                    if _crossed(modes[other], 0, go) or (
                            heading and abs(go) <= abs(rate) * merge_tol):
                        switched[other] = 1
                else:
                    for wo in range(1, 3):
                        if _crossed(2, wo, _event_value(y, p, modes, other, wo, tmp)):
                            switched[other] = 1
                for g_ in range(2):
                    if switched[g_] == 0:
                        continue
                    old = modes[g_]
                    merged = 1 if (switched[0] + switched[1] == 2 and g_ != gel) else 0
                    if old == 0:
                        modes[g_] = 1
                        kind = EV_DESWELL
                    elif old == 1:
                        modes[g_] = 0
                        kind = EV_RESWELL
                    else:
                        gslide = _event_value(y, p, modes, g_, 1, tmp)
                        modes[g_] = 0 if gslide <= 0.0 else 1
                        kind = EV_SLIDE_OUT
                    ev_t, ev_i, nev = _log_event(t, g_, kind, merged, ev_t, ev_i, nev)
                    # sliding check: new field points back across the threshold
                    if old != 2:
                        fsw = _event_value(y, p, modes, g_, 1, tmp)  # swollen field dY/dt
                        fde = _event_value(y, p, modes, g_, 2, tmp)  # deswollen field
                        if fsw > 0.0 and fde < 0.0:
                            modes[g_] = 2
                            ev_t, ev_i, nev = _log_event(t, g_, EV_SLIDE_IN, merged, ev_t,
                                                         ev_i, nev)
                    # chattering guard: 8 switches of one gel within 1e-6 tau
                    k = n_switch[g_] % 8
                    if n_switch[g_] >= 8 and t - last_switch[g_, k] < 1e-6:
                        return (FAIL_CHATTER, t, 1 + 2 * g_, tbuf[:nout], ybuf[:nout],
                                phibuf[:nout], ebuf[:nout], ev_t[:nev], ev_i[:nev],
                                np.array([steps, rejected, 0, jac_evals, root_steps]))
                    last_switch[g_, k] = t
                    n_switch[g_] += 1
                if record:
                    tbuf, ybuf, phibuf, ebuf, nout = _store(t, y, p, modes, tbuf, ybuf,
                                                            phibuf, ebuf, nout, tmp)
                # keep the trial step size: the next step starts a new smooth piece
                continue
            # no event
            for i in range(n):
                y[i] = y1[i]
            t = t_end if last else t + h
            steps += 1
            if noisy:
                langevin_kick(y, p, modes, h)
                # a kick across the threshold switches the gel at once (no bracketing:
                # the noise path has no smooth crossing to locate)
                for gel in range(2):
                    if modes[gel] == 2:
                        continue
                    g = y[1 + 2 * gel] - p[P_YS]
                    if _crossed(modes[gel], 0, g):
                        if record:
                            tbuf, ybuf, phibuf, ebuf, nout = _store(
                                t, y, p, modes, tbuf, ybuf, phibuf, ebuf, nout, tmp)
                        kind = EV_DESWELL if modes[gel] == 0 else EV_RESWELL
                        modes[gel] = 1 - modes[gel]
                        ev_t, ev_i, nev = _log_event(t, gel, kind, 0, ev_t, ev_i, nev)
            for i in range(n):
                if not np.isfinite(y[i]):
                    return (FAIL_NAN, t, i, tbuf[:nout], ybuf[:nout], phibuf[:nout],
                            ebuf[:nout], ev_t[:nev], ev_i[:nev],
                            np.array([steps, rejected, 0, jac_evals, root_steps]))
                if y[i] < -neg_tol:
                    return (FAIL_NEGATIVE, t, i, tbuf[:nout], ybuf[:nout], phibuf[:nout],
                            ebuf[:nout], ev_t[:nev], ev_i[:nev],
                            np.array([steps, rejected, 0, jac_evals, root_steps]))
            if record:
                tbuf, ybuf, phibuf, ebuf, nout = _store(t, y, p, modes, tbuf, ybuf, phibuf,
                                                        ebuf, nout, tmp)
            fac, err_acc = accept_factor(err, h, h_acc, err_acc, reject_streak)
            reject_streak = False
            h_acc = h
            h = h * fac
    if not record:
        tbuf, ybuf, phibuf, ebuf, nout = _store(t, y, p, modes, tbuf, ybuf, phibuf, ebuf,
                                                nout, tmp)
    rhs_evals = 6 * (steps + rejected + root_steps)
    return (status, info_t, info_var, tbuf[:nout], ybuf[:nout], phibuf[:nout], ebuf[:nout],
            ev_t[:nev], ev_i[:nev],
            np.array([steps, rejected, rhs_evals, jac_evals, root_steps]))
