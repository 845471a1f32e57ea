r"""The one integrator core of hgchan's channels: RODAS4 with step control and events.

Both channel kernels (:mod:`hgchan.channel._reduced_kernel`, 4 or 6 states, dense algebra;
:mod:`hgchan.channel._full_kernel`, ~10^2-10^3 states, block-tridiagonal + Woodbury) are this
integrator with their own right-hand side, Jacobian, linear solve, event functions and mode
switches. The method is :mod:`hgchan.channel._rodas4` (linearly implicit: one factorisation
per step, no Newton iteration, so a restart after an event costs nothing).

What the core does, for every model:

- **Step control**: weighted RMS error of the embedded estimate, rejection with
  :math:`h \leftarrow h \max(0.2, 0.9\,\mathrm{err}^{-1/4})`, Gustafsson's predictive
  controller on acceptance (as in Hairer's RODAS), no growth right after a rejection, the
  Jacobian reused across rejections (same state, same matrix).
- **Events**: an event function :math:`g` fires where it becomes non-negative. The first
  crossing in an accepted step is located on the *exact step map*
  :math:`h' \mapsto g(\Phi_{h'}(y_0))` by the Illinois method, and a state on the crossed
  side is kept, so the solver restarts from a state integrated exactly to the event (never
  interpolated) and cannot fire the same crossing again. The location ends when a trial
  state has :math:`0 \le g \le g_{tol} =` ``root_g`` :math:`(g(y_1) - g(y_0))` (default
  ``1e-4 rtol``: far inside the integration's own error), or at the step's resolution. The
  iteration aims at :math:`g = g_{tol}/2`, the middle of that window, so that an iterate
  close to the root ends it from either side. Its first trial is the root of the cubic
  Hermite interpolant of g over the step (:func:`hermite_root`, from g and its rate along
  the flow at both ends), the second a Newton step with that interpolant's slope, then
  secants, each kept inside the Illinois bracket (:func:`next_trial`). Measured on the
  reduced model: 2.5 exact steps per event at rtol 1e-2 and 1.9 at 1e-5, where the Illinois
  iteration from the whole step took 4.6 and 4.8. The
  model then switches its modes (and merges coincident crossings, enters sliding, ...).
- **Chatter guard**: eight switches of one gel within :math:`10^{-6}` is a failure, not a hang.
- **Noise**: with chemical noise on, the step is capped at ``noise_dt`` and the model's
  Langevin increment is added after each accepted step (operator splitting, strong order 1/2 (Euler-Maruyama));
  a kick across a threshold switches the gel at once.
- **Checks**: after every accepted step the model checks for NaN, negative concentrations
  and broken geometry; a failure stops the run with the time and the variable.
- **Chunks**: :func:`advance` integrates until the schedule ends, a stop time, a step budget
  or a full record/event buffer, then returns to Python with its whole state in the
  arrays it was given, so the next call continues exactly where it stopped (the step
  sequence does not depend on the chunking). Python checks for Ctrl-C and reports progress
  between chunks; there is no global step cap.

How to write a model kernel for this core (the two kernels are worked examples): write these
``njit`` functions and one ``njit`` entry point that passes them to :func:`advance`.

=====================================================  ============================================
``rhs(y, p, modes, out, ws)``                           :math:`f(y)` into ``out``
``jacobian(y, p, modes, ws)``                           :math:`J` (any storage) into the workspace
``factor(ws, fac)``                                     factor :math:`M = \mathrm{fac}\,I - J`
``solve(ws, b, o, fac)``                                :math:`b_{o:o+n} \leftarrow M^{-1} b_{o:o+n}`
``error_norm(y, y1, K, o, rtol, atol, p)``              weighted RMS of the estimate ``K[o:o+n]``
``event(y, p, modes, gel, which, ws)``                  event ``which`` of one gel; a negative
                                                        constant where it is not active
``switch(y, p, modes, gel, which, t, merge_tol, ws,``   the model's mode change after an event;
``f, swt, swn, evt, evi, nev) -> (nev, status, var)``   logs events with :func:`log_event`
``begin_segment(y, p, modes, E, lo, hi, first, ws)``    apply a strain level (and its step)
``-> (status, var, strain_event)``
``kick(y, p, modes, h, ws)``                            Langevin increment over ``h``
``check(y, p, atol) -> (status, var)``                  NaN / negative / geometry
``record(t, y, p, modes, ws, rec, i)``                  row ``i`` of the trace
``fast(y, modes)``                                      True where the fast path below applies
``rhs_fast(y, p, modes, out)``,                         the same as ``rhs``, ``event`` and
``event_fast(y, p, modes, gel, which)``,                ``jacobian`` there, straight-line code
``jacobian_fast(y, p, modes, ws)``                      with no calls
=====================================================  ============================================

Optional too: ``rhs_start(y, p, modes, out, ws)``, :math:`f(y_0)` for the first stage, for a
model whose Jacobian computes it anyway (the core evaluates the Jacobian at the start of
every step and reuses it only for retries and event-location steps from the same state).

The fast path exists because a call the compiler cannot see through (the general ``rhs``,
``event``, ``jacobian``, with their mode branches and sliding combinations) costs far more than
the 4-state model's arithmetic. A model without a fast path defines none of the four: its
branches test a compile-time constant and are not compiled.

:func:`advance` works on *borrowed* views of its arrays (:mod:`hgchan.channel._borrow`):
numba's reference counting, an atomic increment and decrement per array at every call and
inlined helper, cost about as much as the arithmetic of a 4-state step before.

``ws`` is the model's tuple of scratch arrays; ``N_WHICH`` (a module constant) the number of
event functions per gel; ``FAST_STATES`` (optional) the state size of the fast path, which
the batch variant below fixes at compile time. The model module ends with
``step, advance, advance_noisy = _rodas.specialise(sys.modules[__name__])``: one source for
the core, bound to the model's functions as globals, so numba calls them statically and
caches each specialisation on disk. ``advance`` is compiled without the noise code (a scene
without chemical noise compiles no Langevin kick), ``advance_noisy`` with it, and
``advance_noisy.inlined`` (the batch kernel's) with the step and the event location inlined
and the state size fixed: the same numbers, faster, more to compile.

``CORE_NO_NRT = True`` (optional) compiles the core for the model without numba's
reference counting (``_nrt=False``), and ``advance`` then takes its scratch (``11 n``
floats) from the workspace's last array instead of allocating it. Borrowing stops the
counting at run time, but numba still emits it: an increment and a decrement of every
array of the workspace tuple wherever the tuple is bound, so for the full row kernel's 25
arrays about 60 % of ``advance``'s LLVM IR was ``extractvalue`` and ``NRT_incref``/
``NRT_decref`` (1 217 calls; December 2026). The model's own functions must then allocate
nothing either (numba refuses ``np.empty`` without it; callees compiled from such a caller
inherit the setting, as they inherit the error model).
:class:`hgchan.channel.integrator.ChunkedRun` is the Python side: it allocates the state
arrays, calls the entry point chunk by chunk and collects the records.
"""

from __future__ import annotations

import types
from typing import Any

import numpy as np
from numba import njit

from hgchan.channel import _rodas4 as T
from hgchan.channel._borrow import borrowed
from hgchan.channel._cache import stamp, stamp_cached
from hgchan.channel._jit import internal, unlinked

# statuses
(OK, FAIL_STEPS, FAIL_HMIN, FAIL_NAN, FAIL_NEGATIVE, FAIL_CHATTER, FAIL_GEOMETRY,
 FAIL_NOISE) = range(8)
# what advance returned
DONE, MORE, FAILED = 0, 1, 2
# event kinds in the event log
EV_RESWELL, EV_DESWELL, EV_SLIDE_IN, EV_SLIDE_OUT, EV_STRAIN = 0, 1, 2, 3, 4

# float state (ctl)
C_T, C_H, C_HACC, C_ERRACC, C_INFO_T = range(5)
N_CTL = 5
# integer state (ictl)
(I_SEG, I_BEGUN, I_STATUS, I_VAR, I_STEPS, I_REJECTED, I_ROOT, I_JAC, I_STREAK, I_JACOK,
 I_NREC, I_NEV, I_SEEDED, I_RATES) = range(14)
N_ICTL = 14  # I_RATES: right-hand sides of the event location's rates (2 per Hermite start)
# options (opts)
O_RTOL, O_ATOL, O_MERGE, O_NOISEDT, O_HMIN, O_ROOT_G, O_ROOT_ABS = range(7)
N_OPTS = 7
# flags
F_RECORD, F_JUMPS, F_NOISY = 1, 2, 4

ROOT_ITERS = 80
ROOT_RATE_STEP = 1e-7  # the difference along f for g's rate, as a fraction of the step
CHATTER_SWITCHES = 8
CHATTER_WINDOW = 1e-6
BUFFER_MARGIN = 8  # rows / events one step can add at most, beyond two per gel (advance)


@njit(cache=True, inline="always")
def reject_factor(err):
    """Step-size factor after a rejected step: 0.9 err^(-1/4), at least 0.2."""
    return max(0.2, 0.9 / np.sqrt(np.sqrt(err)))


@njit(cache=True, inline="always")
def accept_factor(err, h, h_acc, err_acc, after_reject):
    """Step-size factor after an accepted step: Gustafsson's predictive controller (as in
    Hairer's RODAS), in [0.2, 6], not growing right after a rejection.

    Returns ``(factor, err_acc)``: ``err_acc`` is the error to remember for the next
    prediction (``h_acc`` is the caller's previous accepted ``h``).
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


@internal
def hermite_root(g0, g1, m0, m1):
    r"""Root in (0, 1] of the cubic Hermite interpolant of g on the step, and its slope there.

    :math:`p(\theta) = H_{00} g_0 + H_{10} m_0 + H_{01} g_1 + H_{11} m_1` with the Hermite basis
    :math:`H_{00} = 2\theta^3 - 3\theta^2 + 1`, :math:`H_{10} = \theta^3 - 2\theta^2 + \theta`,
    :math:`H_{01} = 3\theta^2 - 2\theta^3`, :math:`H_{11} = \theta^3 - \theta^2`, so that
    :math:`p(0) = g_0 < 0 \le p(1) = g_1`, and :math:`p'(0) = m_0`, :math:`p'(1) = m_1` (the
    rates times the step). Found by the Illinois method on :math:`[0, 1]` to 1e-9 (a few
    dozen flops; the exact steps it saves cost a few hundred each). Returns
    ``(theta, p'(theta))`` with :math:`p(\theta) \ge 0`.

    >>> th, dp = hermite_root(-1.0, 1.0, 2.0, 2.0)  # p = 2 theta - 1: root 1/2, slope 2
    >>> round(th, 9), round(dp, 9)
    (0.5, 2.0)
    """
    lo, hi, plo, phi = 0.0, 1.0, g0, g1
    side = 0
    th = 0.5
    for _ in range(60):
        th = hi - phi * (hi - lo) / (phi - plo) if phi != plo else 0.5 * (lo + hi)
        if not (lo < th < hi):
            th = 0.5 * (lo + hi)
        t2 = th * th
        t3 = t2 * th
        pv = ((2.0 * t3 - 3.0 * t2 + 1.0) * g0 + (t3 - 2.0 * t2 + th) * m0
              + (3.0 * t2 - 2.0 * t3) * g1 + (t3 - t2) * m1)
        lo, hi, plo, phi, side = illinois_update(pv >= 0.0, th, pv, lo, hi, plo, phi, side)
        if pv == 0.0 or hi - lo <= 1e-9:
            break
    th = hi  # the end where p >= 0
    t2 = th * th
    dp = ((6.0 * t2 - 6.0 * th) * (g0 - g1) + (3.0 * t2 - 4.0 * th + 1.0) * m0
          + (3.0 * t2 - 2.0 * th) * m1)
    return th, dp


@njit(cache=True, inline="always")
def next_trial(it, th, dp, h, hx1, gx1, hx0, gx0, lo, hi, glo, ghi):
    """Trial step of event-location iteration ``it``: the Hermite root (``th h``), then one
    Newton step with the Hermite slope ``dp`` (per unit ``theta``), then secants through the
    last two trials (``hx1, gx1`` the latest); any of them outside the bracket
    ``(lo, hi)`` gives the Illinois point, and that outside it the bisection."""
    if it == 0:
        hx = th * h
    elif it == 1:
        hx = hx1 - gx1 * h / dp if dp != 0.0 else -1.0
    elif gx1 != gx0:
        hx = hx1 - gx1 * (hx1 - hx0) / (gx1 - gx0)
    else:
        hx = -1.0
    if not (lo < hx < hi):
        hx = hi - ghi * (hi - lo) / (ghi - glo) if glo != ghi else -1.0
        if not (lo < hx < hi):
            hx = 0.5 * (lo + hi)
    return hx


@njit(cache=True, inline="always")
def log_event(evt, evi, nev, t, gel, kind, merged):
    """Append one event (the caller's buffer always has room: see ``BUFFER_MARGIN``)."""
    evt[nev] = t
    evi[nev, 0] = gel
    evi[nev, 1] = kind
    evi[nev, 2] = merged
    return nev + 1


@njit(cache=True, inline="always")
def note_switch(swt, swn, gel, t):
    """Remember a switch of ``gel`` at ``t``; True if it is the 8th within 1e-6 (chatter)."""
    k = swn[gel] % CHATTER_SWITCHES
    chatter = swn[gel] >= CHATTER_SWITCHES and t - swt[gel, k] < CHATTER_WINDOW
    swt[gel, k] = t
    swn[gel] += 1
    return chatter


@njit(cache=True, inline="always")
def last_switch(swt, swn, gel):
    """Time of the gel's previous switch (-1e300 before the first)."""
    if swn[gel] == 0:
        return -1e300
    return swt[gel, (swn[gel] - 1) % CHATTER_SWITCHES]


@njit(cache=True, inline="always")
def rms_error_norm(y, y1, K, o, rtol, atol, p):
    """The weighted RMS norm of the error estimate ``K[o:o+n]`` (a model's ``error_norm``
    where it needs no other: both reduced kernels use it)."""
    n = y.shape[0]
    err = 0.0
    for i in range(n):
        e = K[o + i] / (atol + rtol * max(abs(y[i]), abs(y1[i])))
        err += e * e
    return np.sqrt(err / n)


@njit(cache=True, inline="always")
def check_concentrations(y, p, atol):
    """A model's ``check`` for a state of concentrations only: the first non-finite
    entry, or the first below ``-max(1e-6, 100 atol)``, is a failure in that variable."""
    neg_tol = max(1e-6, 100.0 * atol)
    for i in range(y.shape[0]):
        if not np.isfinite(y[i]):
            return FAIL_NAN, i
        if y[i] < -neg_tol:
            return FAIL_NEGATIVE, i
    return OK, -1


# the tableau as constant arrays (numba freezes global arrays into the code): row s holds
# stage s's a_sj / c_sj, j < s; row 5 of A is unused (stage 6's input is stage 5's plus K_5)
A_TAB = np.array([[0.0] * 5, [T.A21] + [0.0] * 4, [T.A31, T.A32] + [0.0] * 3,
                  [T.A41, T.A42, T.A43, 0.0, 0.0], [T.A51, T.A52, T.A53, T.A54, 0.0],
                  [T.A51, T.A52, T.A53, T.A54, 1.0]])
C_TAB = np.array([[0.0] * 5, [T.C21] + [0.0] * 4, [T.C31, T.C32] + [0.0] * 3,
                  [T.C41, T.C42, T.C43, 0.0, 0.0], [T.C51, T.C52, T.C53, T.C54, 0.0],
                  [T.C61, T.C62, T.C63, T.C64, T.C65]])


def _templates():
    """The core's compiled functions as plain Python; :func:`specialise` binds the
    ``model_*`` names to one model's functions."""

    def rodas_step(y0, h, p, modes, ws, K, ys, f, y1):
        """One RODAS4 step of size h from y0 (the model's Jacobian already in ``ws``).

        Writes y1; ``K`` is flat, stage s in ``K[s n:(s+1) n]``, the last stage the error.
        """
        if fixed_states:  # a compile-time constant: the loops unroll (the batch variant)
            n = fixed_states
        else:
            n = y0.shape[0]
        fac = 1.0 / (h * T.GAMMA)
        model_factor(ws, fac)
        c = 1.0 / h
        fast = model_has_fast and model_fast(y0, modes)
        # stage s: ys = y0 + sum_j a_sj K_j, then K_s = M^-1 (f(ys) + sum_j c_sj/h K_j). The
        # loops are written out here rather than in helpers: numba counts references to the
        # arrays an inlined helper receives, an atomic operation each, which cost more
        # than the 4-state step's arithmetic
        for s in range(6):
            for i in range(n):
                acc = y0[i]
                for j in range(s):
                    acc += A_TAB[s, j] * K[j * n + i]
                ys[i] = acc
            if model_has_start and s == 0:
                model_rhs_start(ys, p, modes, f, ws)  # f(y0), kept by the Jacobian
            elif model_has_fast and fast:
                model_rhs_fast(ys, p, modes, f)
            else:
                model_rhs(ys, p, modes, f, ws)
            o = s * n
            for i in range(n):
                acc = 0.0
                for j in range(s):
                    acc += C_TAB[s, j] * K[j * n + i]
                K[o + i] = f[i] + c * acc
            model_solve(ws, K, o, fac)
        for i in range(n):
            y1[i] = ys[i] + K[5 * n + i]

    def locate(y, y1, h, gel, which, fast, p, modes, ws, K, ys, f, ytry, yr, opts):
        """Locate the first event (``gel``, ``which``) of the step ``y -> y1`` of size ``h``
        (module docstring): the state on the crossed side into ``ytry``, and
        ``(its step, the exact steps taken, the right-hand sides of g's rates)``. Compiled once per model, for every variant
        of :func:`advance` but the batch kernel's. Without ``locate_fast`` (a compile-time
        constant) only through the model's general ``rhs`` and ``event``: less to compile,
        about 0.6 us more per event on the reduced model."""
        n = y.shape[0]
        root_steps = 0
        rates = 0
        lo = 0.0
        # locate_fast: a compile-time constant (the model has a fast path and this variant
        # takes it); where it is False the fast branches are not compiled
        if locate_fast and fast:
            glo = model_event_fast(y, p, modes, gel, which)
            ghi = model_event_fast(y1, p, modes, gel, which)
        else:
            glo = model_event(y, p, modes, gel, which, ws)
            ghi = model_event(y1, p, modes, gel, which, ws)
        hi = h
        # done when the state on the crossed side lies within root_g of the
        # change of g over the step (the switch state is then that close to
        # the threshold, whatever the time: a tolerance on the time, scaled
        # with t, left switch states 1e-3 off late in long runs), or when the
        # bracket is down to the resolution of the step
        g_tol = opts[O_ROOT_G] * (ghi - glo)
        # the iteration aims at the middle of the window [0, g_tol]
        target = 0.5 * g_tol
        for i in range(n):
            ytry[i] = y1[i]
        h_try = hi
        if ghi > g_tol:
            glo -= target
            ghi -= target
            # g's rate along the flow at both ends (a difference along f: one
            # rhs and one event each) for the Hermite model of the first trials
            m0 = 0.0
            m1 = 0.0
            for end in range(2):
                src = y if end == 0 else ytry
                if locate_fast and fast:
                    model_rhs_fast(src, p, modes, f)
                else:
                    model_rhs(src, p, modes, f, ws)
                for i in range(n):
                    ys[i] = src[i] + ROOT_RATE_STEP * h * f[i]
                if locate_fast and fast:
                    ge = model_event_fast(ys, p, modes, gel, which)
                else:
                    ge = model_event(ys, p, modes, gel, which, ws)
                if end == 0:
                    m0 = (ge - target - glo) / ROOT_RATE_STEP
                else:
                    m1 = (ge - target - ghi) / ROOT_RATE_STEP
            rates += 2
            th, dp = hermite_root(glo, ghi, m0, m1)
            side = np.int64(0)
            hx1, gx1, hx0, gx0 = 0.0, 0.0, 0.0, 0.0
            for it in range(ROOT_ITERS):
                hx = next_trial(it, th, dp, h, hx1, gx1, hx0, gx0, lo, hi, glo, ghi)
                model_step(y, hx, p, modes, ws, K, ys, f, yr)
                root_steps += 1
                if locate_fast and fast:
                    gx = model_event_fast(yr, p, modes, gel, which)
                else:
                    gx = model_event(yr, p, modes, gel, which, ws)
                done = 0.0 <= gx <= g_tol
                crossed = gx >= target
                if done or crossed:  # on the crossed side: kept
                    for i in range(n):
                        ytry[i] = yr[i]
                    h_try = hx
                if done:
                    break
                hx0, gx0, hx1, gx1 = hx1, gx1, hx, gx - target
                lo, hi, glo, ghi, side = illinois_update(crossed, hx, gx - target, lo,
                                                         hi, glo, ghi, side)
                if hi - lo <= 4e-16 * hi + opts[O_ROOT_ABS]:
                    break
        return h_try, root_steps, rates

    def advance(y, p, modes, ws, ctl, ictl, opts, swt, swn, seg_times, seg_E, seg_lo, seg_hi,
                t_stop, max_steps, rec, evt, evi, flags, seed):
        """Integrate from the state in the arrays until done, ``t_stop``, ``max_steps`` steps in
        this call, or a full buffer (module docstring). Returns ``DONE``, ``MORE`` or ``FAILED``
        (the status and the failing time and variable are in ``ictl``/``ctl``).

        ``rec`` rows and ``evt``/``evi`` events are filled from ``ictl[I_NREC]``,
        ``ictl[I_NEV]``; the caller empties them (resets the counters) between calls.
        """
        n = y.shape[0]
        if fixed_states and n != fixed_states:
            raise ValueError("this variant of the core is compiled for another state size")
        # one switching mode per gel: two for the two-gel models, N for a network. The
        # fixed-size variant (the two-gel batch kernel) keeps the constant, so its loop
        # over the gels unrolls as before
        if fixed_states:
            n_gels = 2
        else:
            n_gels = modes.shape[0]
        # K (6 stages), ys, y1, ytry, yr, f; referenced to the end
        if model_no_nrt:  # a compile-time constant: the workspace's last array (CORE_NO_NRT)
            scratch = ws[-1]
            if scratch.shape[0] < 11 * n:  # the views below would run past its end
                raise ValueError("the workspace's last array is shorter than 11 n")
        else:
            scratch = np.empty(11 * n)
        # the hot loop works on borrowed arrays: no reference counting (see _borrow)
        y, p, modes, ws = borrowed(y), borrowed(p), borrowed(modes), borrowed(ws)
        swt, swn, rec = borrowed(swt), borrowed(swn), borrowed(rec)
        evt, evi = borrowed(evt), borrowed(evi)
        seg_times, seg_E = borrowed(seg_times), borrowed(seg_E)
        seg_lo, seg_hi = borrowed(seg_lo), borrowed(seg_hi)
        work = borrowed(scratch)
        K = work[:6 * n]
        ys = work[6 * n:7 * n]
        y1 = work[7 * n:8 * n]
        ytry = work[8 * n:9 * n]
        yr = work[9 * n:10 * n]
        f = work[10 * n:]
        rtol = opts[O_RTOL]
        atol = opts[O_ATOL]
        merge_tol = opts[O_MERGE]
        noise_dt = opts[O_NOISEDT]
        record_all = (flags & F_RECORD) != 0
        jumps = (flags & F_JUMPS) != 0 and record_all
        noisy = (flags & F_NOISY) != 0
        if model_noisy and noisy and ictl[I_SEEDED] == 0:
            np.random.seed(seed)
            ictl[I_SEEDED] = 1
        if noisy and not model_noisy:  # this variant has no noise code: never silent
            ictl[I_STATUS] = FAIL_NOISE
            ctl[C_INFO_T] = ctl[C_T]
            return np.int64(FAILED)
        t, h, h_acc, err_acc = ctl[C_T], ctl[C_H], ctl[C_HACC], ctl[C_ERRACC]
        streak, jac_ok = ictl[I_STREAK] != 0, ictl[I_JACOK] != 0
        nrec, nev = ictl[I_NREC], ictl[I_NEV]
        steps, rejected = ictl[I_STEPS], ictl[I_REJECTED]
        root_steps, jac_evals, rate_evals = ictl[I_ROOT], ictl[I_JAC], ictl[I_RATES]
        # room for one step: a located switch merges up to n_gels events (and a row), and
        # with chemical noise a kick may switch every gel once more (an event and a row
        # each); the two-gel batch variant's buffers are sized for its margin alone
        reserve = BUFFER_MARGIN if fixed_states else BUFFER_MARGIN + 2 * n_gels
        rec_cap = rec.shape[0] - reserve
        ev_cap = evt.shape[0] - reserve
        nseg = seg_E.shape[0]
        budget = max_steps
        result = np.int64(MORE)  # int64 values, not literals (literal_unroll types them)
        status = np.int64(OK)
        var = np.int64(-1)
        while True:
            seg = ictl[I_SEG]
            if seg >= nseg:
                result = np.int64(DONE)
                break
            if ictl[I_BEGUN] == 0:
                status, var, strain_event = model_begin_segment(y, p, modes, seg_E[seg], seg_lo[seg],
                                                          seg_hi[seg], seg == 0, ws)
                if status != OK:
                    break
                if strain_event:
                    nev = log_event(evt, evi, nev, t, 1, EV_STRAIN, 0)
                ictl[I_BEGUN] = 1
                jac_ok = False
                if record_all:
                    model_record(t, y, p, modes, ws, rec, nrec)
                    nrec += 1
            t_end = seg_times[seg + 1]
            t_lim = min(t_end, t_stop)
            while t < t_lim and status == OK:
                if budget <= 0 or nrec >= rec_cap or nev >= ev_cap:
                    break
                last = False
                if noisy and h > noise_dt:
                    h = noise_dt
                if t + h >= t_lim:
                    h = t_lim - t
                    last = True
                if h < opts[O_HMIN] * max(1.0, abs(t)):
                    status = np.int64(FAIL_HMIN)
                    break
                if not jac_ok:
                    if model_has_fast and model_fast(y, modes):
                        model_jacobian_fast(y, p, modes, ws)
                    else:
                        model_jacobian(y, p, modes, ws)
                    jac_evals += 1
                jac_ok = False
                model_step(y, h, p, modes, ws, K, ys, f, y1)
                err = model_error_norm(y, y1, K, 5 * n, rtol, atol, p)
                if not np.isfinite(err):
                    err = 1e10
                if err > 1.0:
                    rejected += 1
                    budget -= 1
                    h *= reject_factor(err)
                    streak = True
                    jac_ok = True  # same state and modes: the same Jacobian
                    continue
                budget -= 1
                # the first event in [t, t + h]
                first_gel = np.int64(-1)  # int64, not a literal: one compiled switch
                first_which = np.int64(-1)
                first_frac = 2.0
                fast = model_has_fast and model_fast(y, modes)
                for gel in range(n_gels):
                    for which in range(model_n_which):
                        if model_has_fast and fast:
                            ga = model_event_fast(y, p, modes, gel, which)
                        else:
                            ga = model_event(y, p, modes, gel, which, ws)
                        if ga >= 0.0:
                            continue
                        if model_has_fast and fast:
                            gb = model_event_fast(y1, p, modes, gel, which)
                        else:
                            gb = model_event(y1, p, modes, gel, which, ws)
                        if gb >= 0.0:
                            frac = ga / (ga - gb)
                            if frac < first_frac:
                                first_frac = frac
                                first_gel = gel
                                first_which = which
                if first_gel >= 0:
                    gel = first_gel
                    which = first_which
                    h_loc, taken, rated = model_locate(y, y1, h, gel, which, fast, p, modes, ws,
                                                       K, ys, f, ytry, yr, opts)
                    root_steps += taken
                    rate_evals += rated
                    hi = h_loc
                    # ytry: the state integrated exactly to the event, on the crossed side
                    for i in range(n):
                        y[i] = ytry[i]
                    t = t + hi
                    steps += 1
                    if jumps:
                        model_record(t, y, p, modes, ws, rec, nrec)
                        nrec += 1
                    nev, status, var = model_switch(y, p, modes, gel, which, t, merge_tol, ws, f, swt,
                                              swn, evt, evi, nev)
                    if status != OK:
                        break
                    if record_all:
                        model_record(t, y, p, modes, ws, rec, nrec)
                        nrec += 1
                    # keep the trial step size: the next step starts a new smooth piece
                    continue
                for i in range(n):
                    y[i] = y1[i]
                t = t_lim if last else t + h
                steps += 1
                if model_noisy and noisy:  # model_noisy: a compile-time constant
                    model_kick(y, p, modes, h, ws)
                    # a kick across a threshold switches the gel at once (the noise path has
                    # no smooth crossing to locate)
                    for gel in range(n_gels):
                        if modes[gel] != 2 and model_event(y, p, modes, gel, np.int64(0), ws) >= 0.0:
                            if jumps:
                                model_record(t, y, p, modes, ws, rec, nrec)
                                nrec += 1
                            kind = EV_DESWELL if modes[gel] == 0 else EV_RESWELL
                            modes[gel] = 1 - modes[gel]
                            nev = log_event(evt, evi, nev, t, gel, kind, 0)
                status, var = model_check(y, p, atol)
                if status != OK:
                    break
                if record_all:
                    model_record(t, y, p, modes, ws, rec, nrec)
                    nrec += 1
                fac, err_acc = accept_factor(err, h, h_acc, err_acc, streak)
                streak = False
                h_acc = h
                h = h * fac
            if status != OK:
                result = np.int64(FAILED)
                break
            if t >= t_end:
                ictl[I_SEG] = seg + 1
                ictl[I_BEGUN] = 0
                continue
            break  # t_stop reached, step budget spent or a buffer full
        if result == DONE and not record_all:
            model_record(t, y, p, modes, ws, rec, nrec)
            nrec += 1
        if status != OK:
            ctl[C_INFO_T] = t
        # the whole state goes back into the arrays: the next call continues from it
        ctl[C_T], ctl[C_H], ctl[C_HACC], ctl[C_ERRACC] = t, h, h_acc, err_acc
        ictl[I_STATUS], ictl[I_VAR] = status, var
        ictl[I_STREAK], ictl[I_JACOK] = (1 if streak else 0), (1 if jac_ok else 0)
        ictl[I_NREC], ictl[I_NEV] = nrec, nev
        ictl[I_STEPS], ictl[I_REJECTED] = steps, rejected
        ictl[I_ROOT], ictl[I_JAC], ictl[I_RATES] = root_steps, jac_evals, rate_evals
        scratch[0] = scratch[0]  # the borrowed views' memory lives until here
        return result

    return rodas_step, locate, advance


MODEL_FUNCTIONS = ("rhs", "jacobian", "factor", "solve", "error_norm", "event", "switch",
                   "begin_segment", "kick", "check", "record")
"""What a model module defines for the core (module docstring), plus ``N_WHICH``."""
FAST_FUNCTIONS = ("fast", "rhs_fast", "event_fast", "jacobian_fast")
"""The optional fast path: all four or none (its branches are then not compiled)."""


def specialise(model: Any) -> Any:
    """The core compiled for one model module: ``(step, advance, advance_noisy)``, numba
    dispatchers.

    The templates' code is rebound to globals where ``model_rhs`` ... are the model's
    functions, so numba sees them as ordinary global functions (static calls, inlinable,
    and cacheable on disk: functions passed as arguments are not cached across processes).
    One source, one specialisation per model. ``advance`` has no chemical-noise code (the
    branches are removed at compile time: a scene without noise does not compile the
    Langevin kick) and fails with ``FAIL_NOISE`` if asked for noise; ``advance_noisy`` has
    it. Without noise the two compute the same numbers. ``advance_noisy.inlined`` is
    ``advance_noisy`` with the step inlined and, if the model defines ``FAST_STATES``, the
    state size fixed at that (the same numbers, faster, more to compile: for the batch
    kernel; any other size raises ``ValueError``).
    """
    name = model.__name__.rsplit(".", 1)[-1].strip("_")
    step_t, locate_t, advance_t = _templates()
    g = dict(globals())
    for fn in MODEL_FUNCTIONS:
        g["model_" + fn] = getattr(model, fn)
    g["model_n_which"] = int(model.N_WHICH)
    present = [fn for fn in FAST_FUNCTIONS if hasattr(model, fn)]
    if present and len(present) != len(FAST_FUNCTIONS):
        raise TypeError(f"{model.__name__}: a fast path is all of {', '.join(FAST_FUNCTIONS)} "
                        f"or none (it defines only {', '.join(present)})")
    g["model_has_fast"] = bool(present)
    for fn in FAST_FUNCTIONS:  # a model without them: the pruned branches never name them
        g["model_" + fn] = getattr(model, fn, None)
    g["fixed_states"] = 0
    g["model_has_start"] = hasattr(model, "rhs_start")
    g["model_rhs_start"] = getattr(model, "rhs_start", None)
    unlink = bool(getattr(model, "UNLINKED_CORE", False))
    # without numba's reference counting (module docstring, "CORE_NO_NRT"); set explicitly,
    # so that a helper process compiling the step alone compiles the same code
    no_nrt = bool(getattr(model, "CORE_NO_NRT", False))
    g["model_no_nrt"] = no_nrt
    nrt = {"_nrt": False} if no_nrt else {}

    def compiled(tmpl: Any, qualname: str, noisy: bool, inline: str = "never",
                 **extra: Any) -> Any:
        glb = dict(g, model_noisy=noisy, **extra)
        f = types.FunctionType(tmpl.__code__, glb, tmpl.__name__, tmpl.__defaults__,
                               tmpl.__closure__)
        f.__qualname__ = f"{qualname}_{name}"
        f.__doc__ = tmpl.__doc__
        f.__module__ = __name__
        # the step and the event location are called from compiled code only: no
        # wrappers for Python (_jit); the entry points keep the CPython one (not the C one)
        if qualname.startswith("advance"):
            disp = njit(cache=True, inline=inline, no_cfunc_wrapper=True, **nrt)(f)
        elif unlink and inline == "never":  # called by its symbol, not linked in (_jit)
            disp = unlinked(f, home=model.__name__, cache=True, **nrt)
        else:
            disp = internal(f, cache=True, inline=inline, **nrt)
        stamp(disp)  # recompiled when any kernel source changes (the model's too: _cache)
        return disp

    # in advance and advance_noisy the step is a call: inlined at its two call sites (the
    # step and the event location) it doubles the reduced model's cold compile (10 -> 21
    # s). The inlined variant is 1.33x faster per step on the 4-state model (295 -> 222 ns
    # per step: the step's scratch arrays are then known to be advance's own, so nothing
    # is reloaded after each store). It is for the batch kernel, whose compilation is once
    # per installation (19 s measured with the send kernels cached; inlined at the step's
    # call site only it was 117 instead of 107 us per symbol). Dispatchers compile on first
    # use, so a model that never uses it never compiles it.
    step = compiled(step_t, "rodas_step", False)
    g["model_step"] = step
    # the event location, compiled once for both variants below (in advance it added a
    # second of compilation to each)
    g["model_locate"] = compiled(locate_t, "locate", False, locate_fast=False)
    quiet = compiled(advance_t, "advance", False)
    noisy = compiled(advance_t, "advance_noisy", True)
    quiet.with_noise = noisy  # ChunkedRun(noisy=True) switches to it
    # ... and, where the model names the state size of its fast path (FAST_STATES), with
    # that size a compile-time constant in the step (the stage loops unroll: 7 % faster)
    fixed = {"fixed_states": int(getattr(model, "FAST_STATES", 0))}
    inlined_step = compiled(step_t, "rodas_step_inlined", False, inline="always", **fixed)
    noisy.inlined = compiled(advance_t, "advance_inlined", True, model_step=inlined_step,
                             model_locate=compiled(locate_t, "locate_inlined", False,
                                                   inline="always",
                                                   locate_fast=g["model_has_fast"],
                                                   model_step=inlined_step),
                             **fixed)
    return step, quiet, noisy

stamp_cached(globals())
