"""What a run will cost, estimated before it starts, and the limits it must stay within.

Every command that simulates checks its cost here first and refuses, with exit 2, what
would exceed a limit: one line naming the field, what the run would take, and the limit.

Limits (each can be raised or lowered with an environment variable):

==========================  ===================================  ======================
limit                       default                              variable
==========================  ===================================  ======================
memory of one run           half the machine's memory, at most   ``HGCHAN_MEMORY_LIMIT``
                            8 GiB (``"4G"``, ``"500M"``, bytes)
simulated time of one run   :data:`hgchan.numeric.MAX_DURATION`  (fixed)
integrator steps of one     :data:`MAX_STEPS` (estimated before  (fixed)
noisy full-model run        it starts: :func:`check_steps`)
relative tolerance          >= :data:`MIN_RTOL` (100 eps)        (fixed)
worker processes            the usable cores, and memory /       ``-j`` is capped
                            :data:`WORKER_BYTES`
==========================  ===================================  ======================

The memory model of a recorded reduced or network run, measured on the reduced model (a
300-letter message, 2.25e5 tau at the default rtol 1e-5, peaked 350 MB above a one-letter
message's run; tests/faults/test_bounds.py repeats the measurement):

* rows per tau: ``ROWS_PER_TAU * (1e-5 / rtol) ** RTOL_EXPONENT`` (7.1 rows per tau at
  1e-5, 45 at 1e-8: RODAS4's step count grows as about rtol^-0.27 here);
* a network of N gels (:func:`rows_per_tau`) adds ``ROWS_PER_TAU_PER_GEL`` (0.6) per tau
  for each gel beyond two: each gel's switch is an event after which the step restarts
  small. Measured on rows of N gels, Q = 40 per 25-a0 gap, paper-ternary, rtol 1e-5
  (2026-12-24, load average 5-12): 7.42, 10.0, 14.4, 22.8 and 38.2 rows per tau at N =
  3, 8, 16, 32, 64 with PRR; 9.7, 14.1, 22.4 at N = 8, 16, 32 with "HELLO WORLD ABC";
  7.63, 12.3 and 18.7 at N = 3, 12, 24 with "P" (1500 tau, more of it the start's
  transient). The estimate gives 7.7, 10.7, 15.5, 25.1, 44.3 (and 13.1, 20.3). With the
  two-gel rate alone, row64 with "HELLO WORLD ABC" was estimated at 762 MiB and peaked
  at 2.45 GB (found by review);
* those gels are locked (Q = 40): neighbours switch close together. Weaker links unlock
  them, and each gel's switches then restart the step on their own: PRR on rows of 3, 6
  and 16 gels gave 7.42, 8.92, 14.4 rows per tau at Q = 40; 8.19, 10.8, 19.6 at Q = 10;
  8.88, 12.4, 22.9 at 3; 10.1, 14.6, 28.8 at 0.3; 12.9, 17.9, 34.6 at 0.003-0.03
  (relay-row, whose weak links are 0.003: 15.2 at N = 6; a row of 32 at Q = 0.01:
  54.9). So the rate is multiplied by ``1 + (WEAK_FACTOR - 1) (1 - ln q / ln
  LOCKED_COUPLING)`` for the network's weakest coupling q clipped to [1, 40]
  (``WEAK_FACTOR`` = 2.3 at q <= 1, 1 at q >= 40): 1.49 at 10 and 1.91 at 3, against
  1.27 and 1.48 measured at N = 16, the worst;
* bytes per row: ``COPIES * 8 * (columns + 6)``: the stored rows, the trace's arrays and
  the receiver's views of them (2.0 copies measured; ``COPIES`` = 3 leaves a margin of
  1.5, so the estimate is an upper bound that does not refuse runs that fit);
* camera frames: 8 bytes times ``COPIES`` per frame and gel;
* a scene whose fastest gel oscillates faster on its own than the default scene's gels
  (a larger ``kappa``, ``A``, a smaller ``B``) switches more often, and each switch is
  an event: every rate above is multiplied by :func:`speed_factor`, the ratio of the
  single-oscillator periods (1+B)^2/(4 kappa A^2) of the default scene (64 tau)
  and of the fastest gel, at least 1. Measured on ``send PRR`` (paper-send-signal, rtol
  1e-5, 2026-12-24, load 1): 7.0 rows per tau at the default; 37.6, 360 at ``kappa1`` =
  10, 100 (estimate 71, 710); 1021 at ``kappa2 = 100`` (the squeezed sender is the
  faster gel: 1.44 times the estimate); 857 at both 100; 34.8 at ``A = 3`` (64); 19.3 at
  ``B = 5`` (50); 11.1 at ``A = 3, B = 40`` (9.7, 1.15 times). Before this factor
  ``kappa1 = 1e3`` was estimated at 7.1 rows per tau and peaked at 4.3 GB; ``gels[rx].kappa
  = 1e3`` on chain-3 at 7.7 GB.

The estimate can be low (1.44 times at a fast sender, above), so a recording run also
stops itself (:class:`hgchan.channel.integrator.ChunkedRun`, ``max_bytes``): once the rows
it has kept, times ``COPIES``, pass the limit, it raises the same :class:`InputError` on
the duration, saying how far it got. The memory a run uses is bounded either way.

With chemical noise a reduced or network run keeps every step, and its steps follow the
noise's kicks: measured (PRR or P, paper-ternary, rtol 1e-5, 2026-12-24) 164, 288 and 500
rows per tau at sigma = 0.001, 0.01 and 0.1 on the two-gel scene (a review: 317 and 547 at
0.01 and 0.1 with another message), 361 and 640 on chain-3 at 0.01 and 0.1, 385 on chain-8
at 0.01. They grow as sigma^(1/4), like the full model's (:func:`noisy_steps_per_tau`), so
:func:`rows_per_tau` adds ``NOISY_ROWS_RATE sigma^(1/4) (1 + NOISY_ROWS_PER_GEL (N -
2))`` beside the quiet rate: 212, 371 and 654 rows per tau at N = 2;
376 and 663 at N = 3 (0.01, 0.1); 403 at N = 8 (0.01). Before, a noisy run was estimated at the quiet 7.1 rows per tau: a 96 kB
message at sigma = 0.1 was accepted for about 13 hours, and a short noisy message was
stopped by the run's own guard where a longer one, which kept the receiver's record, ran.

Time: a reduced or network run is refused (on the duration) when its estimated work, the
rows per tau above times the duration times ``max(1, N / 2)``, exceeds
:data:`MAX_FAST_STEPS` two-gel steps, about an hour.

A long ``send`` keeps the receiver's record instead (``record="receiver"`` of the reduced
model, chosen by :func:`receiver_record` when the full record's estimate exceeds
:data:`FULL_RECORD_UP_TO`): the rows where a polymer fraction or the strain changes, and
at least :data:`hgchan.channel.integrator.MIN_KEPT_ROWS` others. Its rows are
``RECEIVER_ROWS_PER_TAU`` per tau plus ``2 MIN_KEPT_ROWS`` (never more than the full
record's), at the same bytes per row. Measured on the paper's scene: 0.095 rows per tau
(two per switch of the receiver gel, whose period is 32-57 tau; the squeezed sender's
switches leave its fraction unchanged); 0.25 is two rows for each switch of both gels
at the paper's shortest period, 32.5 tau. A scene whose gels oscillate much faster keeps
more rows than this estimate (benchmarks/memory.py measures the peaks).

The full models (:class:`~hgchan.channel.full.FullChannel`, the row model) keep a summary
row of ``columns`` (14 for two gels, ``1 + 6 N`` for a row of N) per accepted step when
quiet, and one per :data:`hgchan.channel.full.NOISY_SPACING` tau (0.01) plus every
event's row when noisy (:func:`full_rows_per_tau`), at the same bytes per row:

==========================  ===================================  ======================
full-model run              rows per tau (estimate)              measured
==========================  ===================================  ======================
quiet                       :data:`FULL_ROWS_PER_TAU` (3) per    PRR: 1.0 (paper-send-
                            gel, times the rtol factor above     signal-full), 3.8
                                                                 (short-gap-full), 5.9
                                                                 (chain-3-full, 3 gels)
noisy                       ``1 / NOISY_SPACING`` + one event    short-gap-full, 1 tau:
                            per tau and gel                      103 kept of 3290 steps
                            (:data:`NOISY_EVENTS_PER_TAU`)       (estimate 104); 300
                                                                 tau: 30016 of 1.37e6
==========================  ===================================  ======================

Peak resident memory measured (2026-12-24, load average ~9; ``/usr/bin/time -v hgchan
simulate --scene short-gap-full --set X0=1 --set Y0=4 --cells 8``): quiet, 300 tau, 203
MB; with ``chemical_noise = 0.01``, 20 tau (2 000 rows kept of ~7e4 steps), 203 MB: the
process's own (:data:`BASE_BYTES`). The same noisy scene over 300 tau keeping every step
(the record before the spacing; ``record_spacing = 0``) peaked at 520 MB: 1.37e6 rows of
14 columns, 2.1 copies above the process's memory, so ``COPIES`` bounds the full models'
records too. ``network send PRR --scene chain-3-full --set chemical_noise=0.01`` under
``HGCHAN_MEMORY_LIMIT=500M`` (estimate 177 MiB) held 291 MB resident from its 60th to its
300th second; before the spacing it reached 1.4 GB at 900 s and was still growing. ``send
PRR --scene paper-send-signal-full --set chemical_noise=0.01`` (estimate 105 MiB) went
from 207.7 to 208.1 MB between its 20th and 180th second (tau 97.6 of 2250; every step
would have added ~30 MB by then).

Time: a noisy full-model step is a few hundred microseconds and the error control takes
thousands per tau (docs/design.md §3.2: it resolves the decay of every cell's kick at the
gels' finest diffusive rate D/dx^2, D = 1/Da, dx = 1/cells). Measured steps per tau
against ``c D / dx^2``: c = 2.6 at sigma = 0.001 (24 cells), 4.7-7.3 at 0.01, 9.4-10.9 at
0.05 (8-24 cells), so :func:`noisy_steps_per_tau` takes ``c = NOISY_STEP_RATE sigma^(1/4)``
(3.6, 6.3, 9.5; short-gap-full at 8 cells, 300 tau at 0.01: 4565 measured, 4048
estimated; paper-send-signal-full's first tau at 12 and 24 cells: 889 and 3123 against
910 and 3640; the worst, short-gap-full's first tau at 24 cells: 2.3e4 against 3.6e4, a
factor 1.6). CPU per accepted step, measured (``time.process_time``, load average ~8):
34, 50 and 90 us at 8, 12 and 24 cells of two gels, ``STEP_SECONDS +
STEP_SECONDS_PER_CELL cells gels``; the wall time is longer by the machine's load (5x
then). Before such a run starts the user sees the steps and a rough CPU time
(:func:`step_seconds`; one status line when it is over
:data:`hgchan.channel.full.ANNOUNCE_AFTER`), and a run over :data:`MAX_STEPS` is refused
like one over :data:`~hgchan.numeric.MAX_DURATION`.

>>> parse_bytes("4G"), parse_bytes("500M"), parse_bytes("1024")
(4294967296, 524288000, 1024)
>>> human(3.5 * 2**30)
'3.5 GiB'
"""

from __future__ import annotations

import math
import os
import sys
from typing import Any

from hgchan.errors import InputError

#: the smallest relative tolerance accepted: 100 machine epsilons (2.2e-14), the floor
#: scipy's solve_ivp also applies; below it the error test asks for digits a double lacks
MIN_RTOL = 100 * sys.float_info.epsilon
ROWS_PER_TAU = 7.1
#: rows per tau each gel beyond two adds to a network run (module docstring: every gel's
#: switches are events, and the step restarts small after each)
ROWS_PER_TAU_PER_GEL = 0.6
#: the coupling from which on a network's gels switch together (the rows per tau above
#: hold); below it the rate grows, up to WEAK_FACTOR times at Q <= 1 (module docstring)
LOCKED_COUPLING = 40.0
WEAK_FACTOR = 2.3
RTOL_EXPONENT = 0.27
COPIES = 3
#: rows per tau of the receiver's record (module docstring)
RECEIVER_ROWS_PER_TAU = 0.25
#: a send whose full record's estimate is above this keeps the receiver's record
FULL_RECORD_UP_TO = 64 * 2**20
#: the memory one sweep worker holds (a batch of short messages): 250 MB, measured 12
#: workers at 2.45 GB (issue 21), rounded up
WORKER_BYTES = 250 * 2**20
#: rows per tau and gel of a quiet full-model run (every accepted step; module docstring)
FULL_ROWS_PER_TAU = 3.0
#: events per tau and gel a noisy full-model run may keep beside its spaced rows
NOISY_EVENTS_PER_TAU = 1.0
#: c of the noisy full model's steps per tau, c sigma^(1/4) cells^2 / Da (module docstring)
NOISY_STEP_RATE = 20.0
#: rough CPU seconds per noisy full-model step: STEP_SECONDS + STEP_SECONDS_PER_CELL cells
#: gels (measured 34, 50, 90 us at 8, 12, 24 cells, two gels; module docstring)
STEP_SECONDS, STEP_SECONDS_PER_CELL = 6e-6, 1.75e-6
#: the most steps one run may take: 1e9, 10-25 h of CPU at the full model's 34-90 us per
#: step (the reduced model's MAX_DURATION is ~7e9 of its ~0.4 us steps, about an hour)
MAX_STEPS = 1e9
#: the most work of one reduced or network run, in steps of two gels (a network's step
#: counts gels / 2 of them: its cost per step grows about linearly with N, 0.3-0.7 us per
#: gel measured): 3e9, about an hour at the 1.1-1.2 us per two-gel step measured on
#: 2026-12-24 (kernel wall time at load 1-2, default scene and kappa1 = 1e3; a review)
MAX_FAST_STEPS = 3e9
#: rows per tau of a reduced or network run with chemical noise sigma:
#: ``NOISY_ROWS_RATE sigma^(1/4) (1 + NOISY_ROWS_PER_GEL (N - 2))`` (module docstring)
NOISY_ROWS_RATE = 1150.0
NOISY_ROWS_PER_GEL = 0.013
#: the single-oscillator period (1+B)^2/(4 kappa A^2) of the default scene (A = 1, B = 15,
#: kappa = 1), to which ROWS_PER_TAU and the other rates belong
DEFAULT_FREE_PERIOD = 64.0
#: the process's own memory before a run (imports, compiled kernels), measured 180 MB
BASE_BYTES = 200 * 2**20


def parse_bytes(text: str) -> int:
    """``"4G"``, ``"500M"``, ``"64K"`` or a plain number of bytes."""
    t = str(text).strip().upper().removesuffix("IB").removesuffix("B")
    scale = {"K": 2**10, "M": 2**20, "G": 2**30, "T": 2**40}.get(t[-1:], 1)
    number = t[:-1] if scale > 1 else t
    try:
        value = float(number) * scale
    except ValueError:
        raise InputError("HGCHAN_MEMORY_LIMIT", text,
                         "must be a size such as 4G, 500M or a number of bytes") from None
    if not math.isfinite(value) or value <= 0:
        raise InputError("HGCHAN_MEMORY_LIMIT", text, "must be a positive size")
    return int(value)


def human(n: float) -> str:
    """Bytes as a short text (binary units)."""
    for unit, scale in (("TiB", 2**40), ("GiB", 2**30), ("MiB", 2**20), ("KiB", 2**10)):
        if n >= scale:
            return f"{n / scale:.3g} {unit}"
    return f"{int(n)} B"


def physical_memory() -> int | None:
    try:
        return int(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        return None


def memory_limit() -> int:
    """Bytes one run may use (module docstring)."""
    env = os.environ.get("HGCHAN_MEMORY_LIMIT")
    if env:
        return parse_bytes(env)
    phys = physical_memory()
    return int(min(8 * 2**30, phys / 2)) if phys else 4 * 2**30


def check_rtol(rtol: float, field: str = "rtol") -> float:
    """``rtol`` if a double can honour it: in [MIN_RTOL, 1).

    >>> check_rtol(1e-20)
    Traceback (most recent call last):
    ...
    hgchan.errors.InputError: rtol: must lie in [2.2e-14, 1): below 100 machine epsilons a double cannot honour it (got 1e-20)
    """
    if not (isinstance(rtol, (int, float)) and not isinstance(rtol, bool)
            and MIN_RTOL <= rtol < 1):
        raise InputError(field, rtol, f"must lie in [{MIN_RTOL:.2g}, 1): below 100 machine "
                         "epsilons a double cannot honour it")
    return float(rtol)


def record_bytes(duration: float, rtol: float, columns: int | None, *,
                 frame_interval: float = 0.0, gels: int = 2,
                 compact: bool = False, per_tau: float | None = None,
                 speed: float = 1.0) -> tuple[float, float]:
    """Estimated peak bytes of a run of ``duration`` tau (module docstring): ``(rows,
    frames)``, the recorded steps (none for ``columns=None``, a run that keeps its final
    state only; the receiver's record with ``compact``; ``per_tau`` rows per tau instead
    of the reduced model's, :func:`full_rows_per_tau`, already at the scene's speed; the
    reduced model's and the receiver's record times ``speed``, :func:`speed_factor`) and
    the camera frames.

    >>> full, _ = record_bytes(3.75e6, 1e-5, 8)
    >>> kept, _ = record_bytes(3.75e6, 1e-5, 8, compact=True)
    >>> human(full), human(kept)
    ('8.33 GiB', '342 MiB')
    """
    rows = 0.0
    if columns is not None:
        from hgchan.channel.integrator import MIN_KEPT_ROWS

        if per_tau is None:
            per_tau = rows_per_tau(rtol, gels)
            count = duration * per_tau * speed
        else:  # the caller's rate, speed included; a spaced record's first bin, last row
            count = duration * per_tau + 2
        if compact:
            count = min(count, duration * RECEIVER_ROWS_PER_TAU * speed + 2 * MIN_KEPT_ROWS)
        rows = COPIES * 8.0 * count * (columns + 6)
    frames = COPIES * 8.0 * duration / frame_interval * gels if frame_interval > 0 else 0.0
    return rows, frames


def speed_factor(A: float, B: float, kappas: Any) -> float:
    """How many times faster the scene's fastest gel oscillates on its own than the default
    scene's (module docstring): :data:`DEFAULT_FREE_PERIOD` over (1+B)^2/(4
    kappa_max A^2), at least 1; 1 where B <= 1 + A^2 (a stable focus, no cycle).

    >>> speed_factor(1.0, 15.0, [1.0, 1.0]), speed_factor(1.0, 15.0, [1.0, 1e3])
    (1.0, 1000.0)
    >>> speed_factor(3.0, 15.0, [1.0]), speed_factor(1.0, 100.0, [1.0])
    (9.0, 1.0)
    >>> speed_factor(1.0, 1.5, [1.0])  # B < 1 + A^2: no oscillation
    1.0
    """
    if not B > 1.0 + A * A:  # a stable focus: no relaxation cycle to count (Hopf at 1 + A^2)
        return 1.0
    fastest = max((float(k) for k in kappas), default=1.0)
    return max(1.0, DEFAULT_FREE_PERIOD * 4.0 * fastest * A * A / (1.0 + B) ** 2)


def scene_speed(scene: Any) -> float:
    """:func:`speed_factor` of a two-gel scene (``kappa1``, ``kappa2``) or a network scene
    (each gel's ``kappa``, the physics' ``A`` and ``B``)."""
    physics = getattr(scene, "physics", scene)
    gels = getattr(scene, "gels", None)
    kappas = ([g.kappa for g in gels] if gels
              else [getattr(physics, "kappa1", 1.0), getattr(physics, "kappa2", 1.0)])
    return speed_factor(float(physics.A), float(physics.B), kappas)


def check_fast_steps(duration: float, per_tau: float, *, what: str, gels: int = 2,
                     hint: str = "slow the fastest gel (kappa, A, B)") -> float:
    """Refuse (:class:`InputError` on the duration) a reduced or network run whose steps
    times ``max(1, gels / 2)`` exceed :data:`MAX_FAST_STEPS` (module docstring); returns
    the steps. ``hint``: what else would shorten it.

    >>> check_fast_steps(2250, 7.1, what="the reduced model")
    15975.0
    >>> check_fast_steps(1e8, 7100, what="the reduced model")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    hgchan.errors.InputError: duration: the reduced model would take about 7.1e+11 steps ...
    >>> check_fast_steps(1e7, 100, what="a row of 64", gels=64)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    hgchan.errors.InputError: duration: a row of 64 would take about 1e+09 steps of 64 gels ...
    """
    steps = duration * per_tau
    work = steps * max(1.0, gels / 2.0)
    if work > MAX_FAST_STEPS:
        of = f" of {gels} gels" if gels > 2 else ""
        raise InputError("duration", duration,
                         f"{what} would take about {steps:.3g} steps{of} ({per_tau:.3g} "
                         f"per tau; {work:.3g} two-gel steps' work); the limit is "
                         f"{MAX_FAST_STEPS:.3g}, about an hour; shorten the run (the "
                         f"message, dtau or --duration), or {hint}")
    return steps


#: the most work one message of a sweep may take, in two-gel steps: one compiled call of
#: the batch path holds at least one message, and Ctrl-C is looked at between calls.
#: 2.5e7 is about 30 s at 1.2 us per step (the default cell's message of 50 symbols at
#: dtau 250 is 8.9e4 steps; a review's dtau = 1e5 with --batch 100, 7.1e7 steps, answered
#: a SIGINT after 21 s)
MAX_MESSAGE_STEPS = 2.5e7


def message_steps(symbols: int, slot: float, rtol: float, *, speed: float = 1.0,
                  noise: float = 0.0) -> float:
    """Estimated steps of one message of ``symbols`` slots of ``slot`` tau on the reduced
    model (:func:`rows_per_tau`: every step recorded, so rows and steps agree).

    >>> round(message_steps(50, 250.0, 1e-5))
    88750
    """
    return symbols * slot * rows_per_tau(rtol, noise=noise, speed=speed)


def check_message(symbols: int, slot: float, rtol: float, *, speed: float = 1.0,
                  noise: float = 0.0, field: str = "--batch", what: str = "") -> float:
    """Refuse (:class:`InputError` on ``field``) a sweep whose one message would take more
    than :data:`MAX_MESSAGE_STEPS` (a compiled call cannot be stopped halfway); returns
    its steps.

    >>> check_message(50, 250.0, 1e-5, speed=100)
    8875000.0
    >>> check_message(10000, 250.0, 1e-5, speed=1e3)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    hgchan.errors.InputError: --batch: one message of 10000 symbols would take about 1.78e+10 steps ...
    """
    steps = message_steps(symbols, slot, rtol, speed=speed, noise=noise)
    if steps > MAX_MESSAGE_STEPS:
        raise InputError(field, symbols,
                         f"one message of {symbols} symbols would take about {steps:.3g} "
                         f"steps{what} (roughly {duration_text(steps * 1.2e-6)}), and a "
                         "compiled call cannot be stopped halfway; the limit is "
                         f"{MAX_MESSAGE_STEPS:.3g} steps: lower --batch")
    return steps


#: bytes per tau of record that a receiver keeps while it measures, beyond the trace: the
#: analytic signal of ``hilbert`` and ``pll`` on a grid of T_lo/32 and T_lo/64 (16 bytes
#: a cell, with the filter's and the phase's arrays beside it). Measured on 5040 letters
#: (3.78e6 tau, 2026-12-24): hilbert peaked at 475 MB and pll at 656 MB against about 230
#: MB for the other receivers, 65 and 113 bytes per tau; the estimate takes 1.5 times
#: that. Others keep a window or a fixed grid at a time (autocorrelation 85 MB there).
RECEIVER_BYTES_PER_TAU = {"hilbert": 100.0, "pll": 170.0}


def check_receiver(receiver: str, duration: float, *, speed: float = 1.0,
                   field: str = "receiver") -> float:
    """Refuse (:class:`InputError` on ``field``) a receiver whose own memory for a record
    of ``duration`` tau (:data:`RECEIVER_BYTES_PER_TAU`, times ``speed``: its grid follows
    the shortest period) would exceed the memory limit; returns the estimate.

    >>> check_receiver("zero-crossing", 1e8)
    0.0
    >>> check_receiver("hilbert", 3.78e6) < 2**30
    True
    >>> check_receiver("pll", 1e9)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    hgchan.errors.InputError: receiver: the pll receiver would keep about 158 GiB ...
    """
    need = RECEIVER_BYTES_PER_TAU.get(receiver, 0.0) * duration * speed
    limit = memory_limit() - BASE_BYTES
    if need > limit:
        raise InputError(field, receiver,
                         f"the {receiver} receiver would keep about {human(need)} while it "
                         f"measures {duration:.4g} tau (its grid follows the shortest "
                         f"period); the limit is {human(limit)} (set HGCHAN_MEMORY_LIMIT "
                         "to change it); send a shorter message, or use zero-crossing, "
                         "crossing-times or autocorrelation")
    return need


def rows_per_tau(rtol: float, gels: int = 2, weakest: float | None = None,
                 noise: float = 0.0, speed: float = 1.0) -> float:
    """Rows per tau the reduced two-gel or network model records at ``rtol`` with
    ``gels`` gels (module docstring): ``(ROWS_PER_TAU + ROWS_PER_TAU_PER_GEL (gels - 2))
    (1e-5 / rtol)^RTOL_EXPONENT``, never less than at rtol 1e-5, times the factor of a
    network whose ``weakest`` coupling is below :data:`LOCKED_COUPLING`.

    >>> rows_per_tau(1e-5), round(rows_per_tau(1e-5, 64), 2)
    (7.1, 44.3)
    >>> [round(rows_per_tau(1e-5, 16, q), 1) for q in (40, 10, 3, 0.003)]
    [15.5, 23.1, 29.6, 35.6]
    >>> round(rows_per_tau(1e-5, noise=0.01)), round(rows_per_tau(1e-5, 3, noise=0.1))
    (371, 663)
    """
    per_gel = ROWS_PER_TAU + ROWS_PER_TAU_PER_GEL * max(0, gels - 2)
    factor = 1.0
    if weakest is not None and gels > 2:
        unlocked = 1.0 - math.log(min(max(weakest, 1.0), LOCKED_COUPLING)) / math.log(
            LOCKED_COUPLING)
        factor = 1.0 + (WEAK_FACTOR - 1.0) * unlocked
    quiet = per_gel * factor * max(1.0, 1e-5 / rtol) ** RTOL_EXPONENT * speed
    if noise > 0:  # every step kept, at the noise's rate (module docstring)
        return quiet + NOISY_ROWS_RATE * noise ** 0.25 * (
            1.0 + NOISY_ROWS_PER_GEL * max(0, gels - 2))
    return quiet


def receiver_record(duration: float, rtol: float, columns: int, speed: float = 1.0,
                    per_tau: float | None = None) -> bool:
    """Whether a send of ``duration`` tau keeps the receiver's record: when the full
    record's estimate (at :func:`speed_factor` ``speed``) exceeds
    :data:`FULL_RECORD_UP_TO` (about 40 letters of the paper's protocol at the default
    rtol; a shorter one keeps every step).

    >>> receiver_record(2250, 1e-5, 8), receiver_record(2.25e5, 1e-5, 8)
    (False, True)
    >>> receiver_record(2250, 1e-5, 8, speed=1e3)
    True
    """
    return record_bytes(duration, rtol, columns, speed=speed,
                        per_tau=per_tau)[0] > FULL_RECORD_UP_TO


def full_rows_per_tau(rtol: float, gels: int, spacing: float, speed: float = 1.0) -> float:
    """Rows per tau a full-model run keeps (module docstring, the full models): every
    accepted step when quiet (``spacing = 0``), one row per ``spacing`` tau and the
    events' when noisy; every rate of switches times ``speed`` (:func:`speed_factor`).

    >>> full_rows_per_tau(1e-5, 2, 0.0), full_rows_per_tau(1e-5, 3, 0.01)
    (6.0, 103.0)
    """
    if spacing > 0:
        return 1.0 / spacing + NOISY_EVENTS_PER_TAU * gels * speed
    return FULL_ROWS_PER_TAU * gels * max(1.0, 1e-5 / rtol) ** RTOL_EXPONENT * speed


def noisy_steps_per_tau(sigma: float, cells: int, Da: float) -> float:
    """Accepted steps per tau of a full-model run with chemical noise ``sigma`` on
    ``cells`` cells per gel (module docstring: ``NOISY_STEP_RATE sigma^(1/4) D / dx^2``,
    the gels' finest diffusive rate, D = 1/Da, dx = 1/cells).

    >>> round(noisy_steps_per_tau(0.01, 8, 0.1)), round(noisy_steps_per_tau(0.05, 24, 0.1))
    (4048, 54475)
    """
    return NOISY_STEP_RATE * sigma ** 0.25 * cells ** 2 / Da


def step_seconds(cells: int, gels: int) -> float:
    """Rough CPU seconds per step of the full models (module docstring)."""
    return STEP_SECONDS + STEP_SECONDS_PER_CELL * cells * gels


def check_steps(duration: float, per_tau: float, *, what: str, cells: int,
                gels: int) -> tuple[float, float]:
    """Refuse (:class:`InputError` on the duration) a run estimated at more than
    :data:`MAX_STEPS` steps; returns the steps and the rough CPU seconds they take.

    >>> check_steps(2250, 4048, what="the full model", cells=8, gels=2)[0]
    9108000
    >>> check_steps(1e6, 4048, what="the full model", cells=8, gels=2)
    ... # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    hgchan.errors.InputError: duration: the full model would take about 4.05e+09 steps ...
    """
    steps = duration * per_tau
    seconds = steps * step_seconds(cells, gels)
    if steps > MAX_STEPS:
        raise InputError("duration", duration,
                         f"{what} would take about {steps:.3g} steps ({per_tau:.3g} per tau "
                         f"with chemical noise, {cells} cells per subdomain; roughly "
                         f"{duration_text(seconds)}); the limit is {MAX_STEPS:.3g} steps; "
                         "send a shorter message, use fewer cells or the reduced model")
    return steps, seconds


def duration_text(seconds: float) -> str:
    """``"40 s"``, ``"12 min"``, ``"3.2 h"``, ``"4.1 days"``.

    >>> duration_text(40), duration_text(720), duration_text(11520), duration_text(4e5)
    ('40 s', '12 min', '3.2 h', '4.6 days')
    >>> duration_text(1.7e8)
    '1968 days'
    """
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 7200:
        return f"{seconds / 60:.0f} min"
    if seconds < 2 * 86400:
        return f"{seconds / 3600:.2g} h"
    days = seconds / 86400
    return f"{days:.2g} days" if days < 10 else f"{days:.0f} days"


def check_run(duration: float, rtol: float, columns: int | None, *, what: str,
              frame_interval: float = 0.0, gels: int = 2, compact: bool = False,
              per_tau: float | None = None, speed: float = 1.0,
              slower: str = "") -> float:
    """Refuse a run whose memory estimate exceeds :func:`memory_limit` (an
    :class:`InputError` on ``frame_interval`` when the frames dominate, else on the
    duration); returns the estimate.

    >>> check_run(1e4, 1e-5, 8, what="the reduced model") < 2**30
    True
    >>> check_run(7250, 1e-5, 8, what="the reduced model", frame_interval=1e-9)
    ... # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    hgchan.errors.InputError: frame_interval: the reduced model would keep about 317 TiB ...
    """
    rows, frames = record_bytes(duration, rtol, columns, frame_interval=frame_interval,
                                gels=gels, compact=compact, per_tau=per_tau, speed=speed)
    need = rows + frames
    limit = memory_limit() - BASE_BYTES
    if need > limit:
        field, value = (("frame_interval", frame_interval) if frames > rows
                        else ("duration", duration))
        hint = ("use a longer frame interval" if frames > rows
                else "send a shorter message, fewer symbols or a shorter dtau"
                + (f", or {slower}" if slower else ""))
        detail = (f"{what} would keep about {human(need)} in memory "
                  f"({duration:.4g} tau at rtol {rtol:g}"
                  + (f", {per_tau:.3g} rows per tau" if per_tau is not None
                     else f", {rows_per_tau(rtol, gels) * speed:.3g} rows per tau"
                     if speed > 1 else "")
                  + (f", a frame every {frame_interval:g} tau" if frame_interval > 0 else "")
                  + f"); the limit is {human(limit)} ({human(memory_limit())} less "
                  f"{human(BASE_BYTES)} for the process itself; set HGCHAN_MEMORY_LIMIT to "
                  f"change it); {hint}")
        raise InputError(field, value, detail)
    return need


def cap_workers(requested: int, field: str = "-j") -> tuple[int, str | None]:
    """``requested`` workers capped by the usable cores and by memory; the number and a
    note when it was capped (None otherwise). Fewer than one is an :class:`InputError`
    on ``field``."""
    from hgchan.processes import usable_cores

    if isinstance(requested, bool) or not isinstance(requested, int) or requested < 1:
        raise InputError(field, requested, "must be at least 1")

    cores = usable_cores()
    by_memory = max(1, int((memory_limit() - BASE_BYTES) // WORKER_BYTES))
    allowed = max(1, min(cores, by_memory))
    if requested <= allowed:
        return requested, None
    why = (f"{cores} usable cores" if allowed == cores
           else f"memory for {by_memory} workers of ~{human(WORKER_BYTES)}")
    return allowed, f"{field} {requested} capped to {allowed} ({why})"
