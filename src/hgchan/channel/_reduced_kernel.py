r"""Compiled model of the reduced channel for the integrator core :mod:`hgchan.channel._rodas`.

State ``y = (X1, Y1, X2, Y2)`` (plus ``(Phi1, Phi2)`` with lumped swelling); parameters in
the float array ``p`` (indices ``P_*``); the switching state of each gel in ``modes``:
0 swollen (``Y_i`` below ``Y*``), 1 deswollen (above), 2 sliding on ``Y_i = Y*`` (Filippov).

The core integrates; this module supplies the model: right-hand side (Brusselator from
:mod:`hgchan.physics.kinetics` plus the coupling), analytic Jacobian, the 4x4 stage
matrix's inverse by 2x2 blocks (:func:`~hgchan.channel._linalg.block_inverse4`; a pivoting
LU where that is ill-conditioned, and for 6 states), the event functions and the mode
switches. A threshold crossing of gel i is a root of
:math:`Y_i - Y^*` in the direction its mode watches. Crossings of the other gel within
``merge_tol`` of the first are switched together. After a switch the new vector field is
checked: if it points back across the threshold while the old one pointed forward, the gel
enters a Filippov sliding mode (convex combination of both fields with
:math:`\dot Y_i = 0`), left when either field stops pointing at the threshold.
"""

from __future__ import annotations

import sys
from typing import Any

import numpy as np
from numba import njit

from hgchan.channel import _rodas as core
from hgchan.channel._cache import stamp_cached
from hgchan.channel._linalg import block_inverse4, lu_factor, lu_solve, matvec4
from hgchan.physics import kinetics

# parameter vector layout: one name per scalar, in this order, then the table. A new
# effect's parameter is one more name here (its index follows; nothing is shifted by hand)
# and its value set in ReducedChannel.parameters
PARAMETERS = ("A", "B", "Q", "YS", "K1", "K2", "PHIINF", "PHI2LO", "PHI2HI", "E",
              "RATELAW", "GAP", "ELL", "STORAGE", "INVDA", "NOISE", "NOISEDT")
(P_A, P_B, P_Q, P_YS, P_K1, P_K2, P_PHIINF, P_PHI2LO, P_PHI2HI, P_E,
 P_RATELAW, P_GAP, P_ELL, P_STORAGE, P_INVDA, P_NOISE, P_NOISEDT) = range(len(PARAMETERS))
P_TABLE = len(PARAMETERS)  # (r1, r2, w1, w2) for modes (0,0), (0,1), (1,0), (1,1): fill_table
N_PARAMS = P_TABLE + 16

# statuses and event kinds: the core's
OK, FAIL_HMIN, FAIL_NAN, FAIL_NEGATIVE, FAIL_CHATTER = (core.OK, core.FAIL_HMIN, core.FAIL_NAN,
                                                        core.FAIL_NEGATIVE, core.FAIL_CHATTER)
EV_DESWELL, EV_RESWELL, EV_SLIDE_IN, EV_SLIDE_OUT, EV_STRAIN = (
    core.EV_DESWELL, core.EV_RESWELL, core.EV_SLIDE_IN, core.EV_SLIDE_OUT, core.EV_STRAIN)

N_WHICH = 3  # event 0: the threshold; 1, 2: the exits of a sliding gel
FAST_STATES = 4  # the state size of the fast path (the batch kernel's core is fixed at it)
I0, I1, I2 = np.int64(0), np.int64(1), np.int64(2)


# integer arguments are passed as int64 values (I0, I1, I2), never as literals: numba
# compiles a separate copy of a function for each literal integer it is called with
_rates = njit(cache=True, inline="always")(kinetics.brusselator_rates)
_jac_entries = njit(cache=True, inline="always")(kinetics.brusselator_jacobian_entries)
_propensities = njit(cache=True, inline="always")(kinetics.propensities)
_langevin = njit(cache=True, inline="always")(kinetics.langevin_kick)


@njit(cache=True, inline="always")
def gel_phis(p, m1, m2):
    """Polymer fractions (Phi1, Phi2) of the two gels in the pure modes m1, m2 (0 or 1)."""
    phi1 = p[P_PHIINF] if m1 == 1 else 1.0
    phi2 = p[P_PHI2HI] if m2 == 1 else p[P_PHI2LO]
    return phi1, phi2


@njit(cache=True)
def coefficients_for(p, phi1, phi2):
    """Reaction multipliers and coupling weights ``(r1, r2, w1, w2)`` at given fractions."""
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
    """Tabulate the coefficients of the four pure modes in ``p`` (after E or Phi2 change),
    so the right-hand side reads them instead of recomputing four divisions per call."""
    for m1 in range(2):
        for m2 in range(2):
            phi1, phi2 = gel_phis(p, m1, m2)
            r1, r2, w1, w2 = coefficients_for(p, phi1, phi2)
            base = P_TABLE + 4 * (2 * m1 + m2)
            p[base] = r1
            p[base + 1] = r2
            p[base + 2] = w1
            p[base + 3] = w2


@njit(cache=True, inline="always")
def _species(y, p, r1, r2, w1, w2, out):
    """Brusselator kinetics plus coupling of both gels into ``out[0:4]``."""
    A = p[P_A]
    B = p[P_B]
    rx1, ry1 = _rates(y[0], y[1], A, B)
    rx2, ry2 = _rates(y[2], y[3], A, B)
    out[0] = r1 * rx1 + w1 * (y[2] - y[0])
    out[1] = r1 * ry1 + w1 * (y[3] - y[1])
    out[2] = r2 * rx2 + w2 * (y[0] - y[2])
    out[3] = r2 * ry2 + w2 * (y[1] - y[3])


@njit(cache=True)
def rhs_pure(y, p, m1, m2, out):
    """Right-hand side with both gels in pure (non-sliding) modes."""
    if y.shape[0] == 6:
        # lumped swelling: (Phi1, Phi2) relax to the mode's equilibrium at rate 1/Da
        r1, r2, w1, w2 = coefficients_for(p, y[4], y[5])
        eq1, eq2 = gel_phis(p, m1, m2)
        out[4] = (eq1 - y[4]) * p[P_INVDA]
        out[5] = (eq2 - y[5]) * p[P_INVDA]
    else:
        base = P_TABLE + 4 * (2 * m1 + m2)
        r1, r2, w1, w2 = p[base], p[base + 1], p[base + 2], p[base + 3]
    _species(y, p, r1, r2, w1, w2, out)


@njit(cache=True)
def _pure_dY(y, p, m1, m2, gel, tmp):
    """dY/dtau of one gel with both gels in the given pure modes."""
    rhs_pure(y, p, m1, m2, tmp)
    return tmp[1 + 2 * gel]


@njit(cache=True)
def sliding_fraction(y, p, modes, gel, tmp):
    """Filippov weight alpha of the deswollen field for a sliding gel (dY_gel/dt = 0)."""
    m1 = modes[0] if modes[0] != 2 else 0
    m2 = modes[1] if modes[1] != 2 else 0
    if gel == 0:
        f0 = _pure_dY(y, p, I0, m2, I0, tmp)
        f1 = _pure_dY(y, p, I1, m2, I0, tmp)
    else:
        f0 = _pure_dY(y, p, m1, I0, I1, tmp)
        f1 = _pure_dY(y, p, m1, I1, I1, tmp)
    d = f0 - f1
    if d == 0.0:
        return 0.5
    return min(1.0, max(0.0, f0 / d))


@njit(cache=True)
def rhs_modes(y, p, modes, out, tmp):
    """Right-hand side for any modes; a sliding gel uses the Filippov combination (one
    sliding gel at a time is combined; a second sliding gel is frozen at its alpha)."""
    if modes[0] != 2 and modes[1] != 2:
        rhs_pure(y, p, modes[0], modes[1], out)
        return
    gel = 0 if modes[0] == 2 else 1
    alpha = sliding_fraction(y, p, modes, gel, tmp)
    other = modes[1 - gel] if modes[1 - gel] != 2 else 0
    if gel == 0:
        rhs_pure(y, p, I0, other, out)
        rhs_pure(y, p, I1, other, tmp)
    else:
        rhs_pure(y, p, other, I0, out)
        rhs_pure(y, p, other, I1, tmp)
    for k in range(out.shape[0]):
        out[k] = (1.0 - alpha) * out[k] + alpha * tmp[k]


@njit(cache=True, inline="always")
def jac_pure(y, p, m1, m2, J):
    """Analytic Jacobian of :func:`rhs_pure` (4 states)."""
    base = P_TABLE + 4 * (2 * m1 + m2)
    r1, r2, w1, w2 = p[base], p[base + 1], p[base + 2], p[base + 3]
    A = p[P_A]
    B = p[P_B]
    J[:, :] = 0.0
    a, b, c, d = _jac_entries(y[0], y[1], A, B)
    J[0, 0] = r1 * a - w1
    J[0, 1] = r1 * b
    J[1, 0] = r1 * c
    J[1, 1] = r1 * d - w1
    a, b, c, d = _jac_entries(y[2], y[3], A, B)
    J[2, 2] = r2 * a - w2
    J[2, 3] = r2 * b
    J[3, 2] = r2 * c
    J[3, 3] = r2 * d - w2
    J[0, 2] = w1
    J[1, 3] = w1
    J[2, 0] = w2
    J[3, 1] = w2


# ------------------------------------------------------------------ the core's interface
# workspace: (J, M, piv, tmp, f0, ytmp, ftmp, W). Functions the core calls from one place are
# inlined into it (one compiled unit less each: cold compile time); ``event`` and ``record``,
# called from several places, are compiled once and called.

@njit(cache=True)
def rhs(y, p, modes, out, ws):
    rhs_modes(y, p, modes, out, ws[3])


@njit(cache=True, inline="always")
def fast(y, modes):
    """Four states and both gels in pure modes: the hot case."""
    return y.shape[0] == 4 and modes[0] != 2 and modes[1] != 2


@njit(cache=True, inline="always")
def rhs_fast(y, p, modes, out):
    base = P_TABLE + 4 * (2 * modes[0] + modes[1])
    _species(y, p, p[base], p[base + 1], p[base + 2], p[base + 3], out)


@njit(cache=True, inline="always")
def event_fast(y, p, modes, gel, which):
    """:func:`event` in pure modes: the threshold only."""
    if which != 0:
        return -1.0
    g = y[1 + 2 * gel] - p[P_YS]
    return g if modes[gel] == 0 else -g


@njit(cache=True, inline="always")
def jacobian_fast(y, p, modes, ws):
    """:func:`jacobian` in the hot case (:func:`fast`): the analytic one."""
    jac_pure(y, p, modes[0], modes[1], ws[0])


@njit(cache=True)
def jacobian(y, p, modes, ws):
    """Analytic in pure modes, forward differences while a gel slides or when the state
    carries the polymer fractions (lumped swelling)."""
    J, tmp, f0, ytmp, ftmp = ws[0], ws[3], ws[4], ws[5], ws[6]
    n = y.shape[0]
    if modes[0] != 2 and modes[1] != 2 and n == 4:
        jac_pure(y, p, modes[0], modes[1], J)
        return
    rhs_modes(y, p, modes, f0, tmp)
    for k in range(n):
        ytmp[k] = y[k]
    for k in range(n):
        dk = 1e-7 * max(1.0, abs(y[k]))
        ytmp[k] = y[k] + dk
        rhs_modes(ytmp, p, modes, ftmp, tmp)
        for i in range(n):
            J[i, k] = (ftmp[i] - f0[i]) / dk
        ytmp[k] = y[k]


@njit(cache=True, inline="always")
def factor(ws, fac):
    factor_matrix(ws[0], ws[1], ws[7], ws[2], fac)


@njit(cache=True)
def factor_matrix(J, M, W, piv, fac):
    r"""Prepare solves with the stage matrix :math:`\mathrm{fac}\,I - J`, built in ``W``
    (one call per step, not inlined: it compiles once). ``M`` receives what the solves use:
    for four states the explicit inverse by 2x2 blocks (``piv[0] = -1`` marks it), or a
    pivoting LU where that elimination would be ill-conditioned; for six states the LU."""
    n = J.shape[0]
    for i in range(n):
        for j in range(n):
            W[i, j] = -J[i, j]
        W[i, i] += fac
    if n == 4 and block_inverse4(W, M):
        piv[0] = -1
        return
    for i in range(n):
        for j in range(n):
            M[i, j] = W[i, j]
    lu_factor(M, piv, n)


@njit(cache=True, inline="always")
def solve(ws, b, o, fac):
    M, piv = ws[1], ws[2]
    if piv[0] < 0:
        matvec4(M, b, o)  # M holds the inverse (factor_matrix)
    else:
        lu_solve(M, piv, b, o, M.shape[0])


error_norm = core.rms_error_norm


@njit(cache=True)
def event(y, p, modes, gel, which, ws):
    """which 0: the threshold, in the direction the gel's mode watches; 1, 2: a sliding
    gel's exits (the swollen field stops pushing Y up; the deswollen one stops pushing it
    down). Fires where non-negative; -1 where not active."""
    mode = modes[gel]
    if which == 0:
        if mode == 2:
            return -1.0
        g = y[1 + 2 * gel] - p[P_YS]
        return g if mode == 0 else -g
    if mode != 2:
        return -1.0
    return slide_exit(y, p, modes, gel, which, ws[3])


@njit(cache=True)
def slide_exit(y, p, modes, gel, which, tmp):
    """Exit ``which`` (1 or 2) of a sliding gel: -dY/dtau under the swollen field (1),
    dY/dtau under the deswollen one (2)."""
    dY = _slide_field(y, p, modes, gel, which, tmp)
    return -dY if which == 1 else dY


@njit(cache=True)
def _slide_field(y, p, modes, gel, which, tmp):
    """dY/dtau of ``gel`` under the swollen (which 1) or deswollen (2) field."""
    m = 0 if which == 1 else 1
    m1 = modes[0] if modes[0] != 2 else 0
    m2 = modes[1] if modes[1] != 2 else 0
    if gel == 0:
        return _pure_dY(y, p, m, m2, I0, tmp)
    return _pure_dY(y, p, m1, m, I1, tmp)


@njit(cache=True, inline="always")
def switch(y, p, modes, gel, which, t, merge_tol, ws, f, swt, swn, evt, evi, nev):
    """Switch ``gel`` and the other gel if its crossing lies within ``merge_tol``; enter
    sliding where the new field points back across the threshold."""
    tmp = ws[3]
    switched = np.zeros(2, dtype=np.int64)
    switched[gel] = 1
    other = 1 - gel
    if modes[other] != 2:
        go = y[1 + 2 * other] - p[P_YS]
        rhs_modes(y, p, modes, f, tmp)
        rate = f[1 + 2 * other]
        heading = (modes[other] == 0 and rate > 0.0) or (modes[other] == 1 and rate < 0.0)
        if event(y, p, modes, other, I0, ws) >= 0.0 or (
                heading and abs(go) <= abs(rate) * merge_tol):
            switched[other] = 1
    else:
        for wo in range(1, 3):
            if event(y, p, modes, other, wo, ws) >= 0.0:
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
            modes[g_] = 0 if _slide_field(y, p, modes, g_, I1, tmp) <= 0.0 else 1
            kind = EV_SLIDE_OUT
        nev = core.log_event(evt, evi, nev, t, g_, kind, merged)
        if old != 2:
            fsw = _slide_field(y, p, modes, g_, I1, tmp)
            fde = _slide_field(y, p, modes, g_, I2, tmp)
            if fsw > 0.0 and fde < 0.0:
                modes[g_] = 2
                nev = core.log_event(evt, evi, nev, t, g_, EV_SLIDE_IN, merged)
        if core.note_switch(swt, swn, g_, t):
            return nev, FAIL_CHATTER, 1 + 2 * g_
    return nev, OK, -1


@njit(cache=True, inline="always")
def begin_segment(y, p, modes, E, lo, hi, first, ws):
    """A new strain level: the sender's equilibria change; a sliding gel 2 may stop."""
    p[P_E] = E
    p[P_PHI2LO] = lo
    p[P_PHI2HI] = hi
    fill_table(p)
    if modes[1] == 2:
        if event(y, p, modes, I1, I1, ws) >= 0.0:
            modes[1] = 0
        elif event(y, p, modes, I1, I2, ws) >= 0.0:
            modes[1] = 1
    return OK, -1, not first


@njit(cache=True, inline="always")
def kick(y, p, modes, h, ws):
    r"""Chemical Langevin increment over a step h, added after the deterministic step.

    Each Brusselator reaction j of gel i (propensity :math:`r_i a_j`, stoichiometry
    :data:`hgchan.physics.kinetics.STOICHIOMETRY`) adds
    :math:`\nu_j\,\sigma_i\sqrt{r_i a_j h}\,\xi_j` with :math:`\sigma_i = \sigma/\sqrt{a_i}`
    (``chemical_noise`` over the square root of the gel's volume: fewer molecules in a
    smaller gel). Concentrations are reflected at zero.
    """
    A = p[P_A]
    B = p[P_B]
    m1 = modes[0] if modes[0] != 2 else 0
    m2 = modes[1] if modes[1] != 2 else 0
    for gel in range(2):
        if y.shape[0] == 6:
            r1, r2, w1, w2 = coefficients_for(p, y[4], y[5])
            phi = y[4 + gel]
        else:
            base = P_TABLE + 4 * (2 * m1 + m2)
            r1, r2 = p[base], p[base + 1]
            ph1, ph2 = gel_phis(p, m1, m2)
            phi = ph1 if gel == 0 else ph2
        r = r1 if gel == 0 else r2
        width = 1.0 / phi if gel == 0 else 1.0 / ((1.0 - p[P_E]) * phi)
        sig = p[P_NOISE] / np.sqrt(width) * np.sqrt(h)
        X = y[2 * gel]
        Y = y[2 * gel + 1]
        a1, a2, a3, a4 = _propensities(X, Y, A, B)
        y[2 * gel], y[2 * gel + 1] = _langevin(X, Y, a1, a2, a3, a4, r, sig)


check = core.check_concentrations


@njit(cache=True)
def record(t, y, p, modes, ws, rec, i):
    """Row ``(t, y..., Phi1, Phi2, E)``; a sliding gel's Phi is its Filippov mixture."""
    n = y.shape[0]
    rec[i, 0] = t
    for k in range(n):
        rec[i, 1 + k] = y[k]
    for gel in range(2):
        if n == 6:
            phi = y[4 + gel]
        elif modes[gel] == 2:
            a = sliding_fraction(y, p, modes, gel, ws[3])
            lo1, lo2 = gel_phis(p, I0, I0)
            hi1, hi2 = gel_phis(p, I1, I1)
            lo = lo1 if gel == 0 else lo2
            hi = hi1 if gel == 0 else hi2
            phi = (1.0 - a) * lo + a * hi
        else:
            ph1, ph2 = gel_phis(p, modes[0], modes[1])
            phi = ph1 if gel == 0 else ph2
        rec[i, 1 + n + gel] = phi
    rec[i, 3 + n] = p[P_E]


def workspace(n: int) -> tuple:
    """Scratch arrays of :func:`advance` for ``n`` states (the batch kernel is given the
    same tuple: plain Python, nothing to compile)."""
    return (np.empty((n, n)), np.empty((n, n)), np.empty(n, dtype=np.int64), np.empty(n),
            np.empty(n), np.empty(n), np.empty(n), np.empty((n, n)))


step, advance, advance_noisy = core.specialise(sys.modules[__name__])
"""The core (:mod:`hgchan.channel._rodas`) compiled with this model."""


def ahead_plan() -> list[tuple[Any, tuple]]:
    """What a helper process compiles while the first run compiles :func:`advance`
    (:mod:`hgchan.channel._ahead`): the step, with the argument types of its call in the
    core. ``advance`` reaches it after the event functions, the trace row and the
    Jacobian (about 3 s); the event location comes right after it and calls it, so it
    stays here. test_ahead checks the signature against a run.
    """
    from numba import typeof, types

    n = 4
    vec, ivec = typeof(np.zeros(n)), typeof(np.zeros(2, dtype=np.int64))
    return [(step, (vec, types.float64, vec, ivec, typeof(workspace(n)), vec, vec, vec, vec))]


stamp_cached(globals())  # recompiled when any kernel source changes (see _cache)
