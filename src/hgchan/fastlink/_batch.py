r"""Compiled batch path of the reduced channel: many messages, one call, counts out.

:func:`run_messages` sends a batch of independent messages through the whole link in
compiled code: per message it builds the strain table (one segment per slot), integrates it
with the integrator core specialised for the reduced model
(``advance_noisy`` of :mod:`hgchan.channel.kernels` in its variant with the step inlined;
record off: no trace), turns gel 1's events into the zero-crossing receiver's crossings,
measures the window periods and decides each window, and adds the outcome to the counts.
Nothing per symbol runs in Python.

Why the events are the receiver's crossings. With instant swelling, gel 1's width is
:math:`1/\Phi_1` with :math:`\Phi_1 \in \{1, \Phi_\infty\}`: piecewise constant, high while
swollen, low while deswollen, jumping at its deswell and reswell events. The
:mod:`~hgchan.receiver.zero_crossing` receiver counts upward crossings of the running mean
:math:`\bar w`; its window, of any length, centred (or shifted inward) on a jump time
:math:`t_e` contains a stretch of both levels, so :math:`w^- < \bar w(t_e) < w^+` and the
jump pair is an upward zero crossing of :math:`d = w - \bar w` located exactly at
:math:`t_e`. The trigger arms on the low sample of every deswell and confirms on the high
sample of the next reswell (the bands are fractions < 1/2 of the distance to each level),
and within a constant stretch :math:`d` never rises through zero then reaches the high band.
So the crossings are exactly the reswell times (kind ``EV_RESWELL``) of gel index 0, the
same floating-point numbers the per-message path interpolates to. A gel 1 that *slides*
(Filippov mode: its width is a mixture) breaks this; the kernel then stops before tallying
that message and reports it (the wrapper sends it through the per-message path).

Window periods and decision are the zero-crossing receiver's and a formula decoder's:
crossings in ``[k s + g, (k+1) s)`` (slot ``s``, guard ``g``), periods their differences,
the median of those from index ``settle_periods`` on (all of them when none is settled,
``nan`` with fewer than two crossings); the symbol is the level whose strain interval
(bounded by the midpoints between sorted levels) holds :math:`T^{-1}(T_k)`, decided by
comparing :math:`T_k` with the formula period at the midpoints (``thresholds``), the strain
estimate for the statistics is interpolated in a table of the formula.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from hgchan.channel.kernels import core, reduced_kernel, stamp_cached

_advance = reduced_kernel.advance_noisy.inlined  # the same numbers as advance_noisy, the step inlined

# counts[] layout
K_MESSAGES, K_SYMBOLS, K_ERRORS, K_BIT_ERRORS, K_STRAIN_N, K_PERIOD_N = range(6)
K_STATUS, K_FAIL_MSG, K_FAIL_VAR, K_FALLBACK = 6, 7, 8, 9
N_COUNTS = 10
# sums[] layout
S_STRAIN, S_STRAIN_SQ, S_PERIOD, S_FAIL_T = range(4)
N_SUMS = 4

_EVENT_ROOM = 512


@njit(cache=True)
def _window_period(cross, m, settle_periods, start, settle_time):
    """The zero-crossing receiver's estimate from the ``m`` crossings of one window."""
    if m < 2:
        return np.nan
    per = np.empty(m - 1)
    n_settled = 0
    for i in range(m - 1):
        if i >= settle_periods and cross[i] >= start + settle_time:
            per[n_settled] = cross[i + 1] - cross[i]
            n_settled += 1
    if n_settled == 0:
        for i in range(m - 1):
            per[i] = cross[i + 1] - cross[i]
        return np.median(per)
    return np.median(per[:n_settled])


# run_messages is one function on purpose: split into njit helpers (the message's strain
# table, the core's restart, the window decisions, the totals; the tallies in small arrays)
# it gave the same numbers bit for bit, but on 2026-12-23 (2 shared cores, load 2-4) it
# compiled ~6 % slower with the helpers compiled apart (12.75 s CPU against 12.0, median of
# 3 cold compiles each) and ran 2-3 % slower with them inlined (inline="always"), against
# within 1 % at run time for the former.
@njit(cache=True)
def run_messages(symbols, starts, seeds, lv_E, lv_lo, lv_hi, slot, guard, settle_periods,
                 settle_time, p0, y0, modes0, opts, h0, flags, thresholds, direction,
                 order, tab_T, tab_E, labels, stop_errors, confusion, counts, sums,
                 decided, periods_out, ws):
    """Send messages ``starts[m]:starts[m+1]`` of ``symbols`` and add to the counts.

    Stops after the message at which ``counts[K_ERRORS]`` reaches ``stop_errors``, before a
    message whose gel 1 slides (``counts[K_FALLBACK]`` = its index + 1) and at a numerical
    failure (``counts[K_STATUS]``, ``K_FAIL_MSG``, ``K_FAIL_VAR``, ``sums[S_FAIL_T]``).
    Returns the index of the first message not tallied. ``decided`` / ``periods_out`` (the
    per-window decisions and periods, for tests) are filled when they have room. ``ws``: the
    core's scratch (``reduced_kernel.workspace`` of :mod:`hgchan.channel.kernels`).
    """
    radix = lv_E.shape[0]
    bits = labels.shape[1]
    n_thr = thresholds.shape[0]
    keep = decided.shape[0] >= symbols.shape[0]
    n_state = y0.shape[0]
    y = np.empty(n_state)
    p = np.empty(p0.shape[0])
    modes = np.empty(2, dtype=np.int64)
    ctl = np.zeros(core.N_CTL)
    ictl = np.zeros(core.N_ICTL, dtype=np.int64)
    swt = np.empty((2, core.CHATTER_SWITCHES))
    swn = np.zeros(2, dtype=np.int64)
    rec = np.empty((core.BUFFER_MARGIN + 8, n_state + 4))
    evt = np.empty(_EVENT_ROOM + core.BUFFER_MARGIN)
    evi = np.empty((_EVENT_ROOM + core.BUFFER_MARGIN, 3), dtype=np.int64)
    cross = np.empty(64)
    n_msg = starts.shape[0] - 1
    for msg in range(n_msg):
        a, b = starts[msg], starts[msg + 1]
        n = b - a
        seg_t = slot * np.arange(n + 1).astype(np.float64)
        seg_E = np.empty(n)
        seg_lo = np.empty(n)
        seg_hi = np.empty(n)
        for k in range(n):
            s = symbols[a + k]
            seg_E[k] = lv_E[s]
            seg_lo[k] = lv_lo[s]
            seg_hi[k] = lv_hi[s]
        y[:] = y0
        p[:] = p0
        modes[:] = modes0
        ctl[:] = 0.0
        ctl[core.C_H] = h0
        ctl[core.C_ERRACC] = 1.0
        ictl[:] = 0
        swt[:, :] = -1e300
        swn[:] = 0
        # message tallies (added to the totals only when the message completes)
        m_conf = np.zeros((radix, radix + 1), dtype=np.int64)
        m_err = 0
        m_bits = 0
        m_sn = 0
        m_pn = 0
        m_ss = 0.0
        m_sq = 0.0
        m_ps = 0.0
        win = 0          # the window the crossings are collected for
        nc = 0           # crossings collected in it
        slides = False
        failed = False
        while True:
            ictl[core.I_NREC] = 0
            ictl[core.I_NEV] = 0
            # the variant with the noise code: one kernel for cells with and without noise
            result = _advance(y, p, modes, ws, ctl, ictl, opts, swt, swn, seg_t, seg_E,
                              seg_lo, seg_hi, np.inf, 1 << 40, rec, evt, evi, flags, seeds[msg])
            # gel index 0 is the receiver: its reswells are the crossings; the windows
            # before a crossing's window are complete
            for e in range(ictl[core.I_NEV]):
                if evi[e, 0] != 0:
                    continue
                kind = evi[e, 1]
                if kind == core.EV_SLIDE_IN:
                    slides = True
                    break
                if kind != core.EV_RESWELL:
                    continue
                c = evt[e]
                k = int(c / slot)
                while k + 1 < n and c >= slot * (k + 1):
                    k += 1
                while k > 0 and c < slot * k:
                    k -= 1
                if k >= n or c >= slot * (k + 1):
                    continue  # at or after the end of the last window
                while win < k:
                    # window ``win`` is complete: decide it
                    T = _window_period(cross, nc, settle_periods, slot * win + guard,
                                       settle_time)
                    sent = symbols[a + win]
                    m_err, m_bits, m_sn, m_ss, m_sq, m_pn, m_ps = _tally(
                        T, sent, thresholds, direction, order, n_thr, radix, bits, labels,
                        tab_T, tab_E, lv_E, m_conf, m_err, m_bits, m_sn, m_ss, m_sq, m_pn,
                        m_ps, keep, decided, periods_out, a + win)
                    win += 1
                    nc = 0
                if c < slot * k + guard:
                    continue  # in the guard time
                if nc == cross.shape[0]:
                    grown = np.empty(2 * nc)
                    grown[:nc] = cross
                    cross = grown
                cross[nc] = c
                nc += 1
            if slides:
                break
            if result == core.FAILED:
                failed = True
                break
            if result == core.DONE:
                break
        if slides:
            counts[K_FALLBACK] = msg + 1
            return msg
        if failed:
            counts[K_STATUS] = ictl[core.I_STATUS]
            counts[K_FAIL_MSG] = msg
            counts[K_FAIL_VAR] = ictl[core.I_VAR]
            sums[S_FAIL_T] = ctl[core.C_INFO_T]
            return msg
        while win < n:
            T = _window_period(cross, nc, settle_periods, slot * win + guard, settle_time)
            sent = symbols[a + win]
            m_err, m_bits, m_sn, m_ss, m_sq, m_pn, m_ps = _tally(
                T, sent, thresholds, direction, order, n_thr, radix, bits, labels, tab_T,
                tab_E, lv_E, m_conf, m_err, m_bits, m_sn, m_ss, m_sq, m_pn, m_ps, keep,
                decided, periods_out, a + win)
            win += 1
            nc = 0
        for i in range(radix):
            for j in range(radix + 1):
                confusion[i, j] += m_conf[i, j]
        counts[K_MESSAGES] += 1
        counts[K_SYMBOLS] += n
        counts[K_ERRORS] += m_err
        counts[K_BIT_ERRORS] += m_bits
        counts[K_STRAIN_N] += m_sn
        counts[K_PERIOD_N] += m_pn
        sums[S_STRAIN] += m_ss
        sums[S_STRAIN_SQ] += m_sq
        sums[S_PERIOD] += m_ps
        if counts[K_ERRORS] >= stop_errors:
            return msg + 1
    return n_msg


@njit(cache=True)
def _tally(T, sent, thresholds, direction, order, n_thr, radix, bits, labels, tab_T, tab_E,
           lv_E, m_conf, m_err, m_bits, m_sn, m_ss, m_sq, m_pn, m_ps, keep, decided,
           periods_out, idx):
    """Decide one window of period ``T`` and add it to the message's tallies."""
    if np.isfinite(T):
        k = 0
        for j in range(n_thr):
            if direction * (T - thresholds[j]) > 0.0:
                k += 1
        dec = order[k]
        m_conf[sent, dec] += 1
        for q in range(bits):
            if labels[sent, q] != labels[dec, q]:
                m_bits += 1
        diff = abs(np.interp(T, tab_T, tab_E) - lv_E[sent])
        m_sn += 1
        m_ss += diff
        m_sq += diff * diff
        m_pn += 1
        m_ps += T
    else:
        dec = -1
        m_conf[sent, radix] += 1
        m_bits += bits
    if dec != sent:
        m_err += 1
    if keep:
        decided[idx] = dec
        periods_out[idx] = T
    return m_err, m_bits, m_sn, m_ss, m_sq, m_pn, m_ps


stamp_cached(globals())  # recompiled when any channel kernel source changes (see kernels)
