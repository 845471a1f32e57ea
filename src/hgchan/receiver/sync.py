r"""Frame and symbol-clock synchronisation from a known preamble (``--sync preamble``).

The receiver does not know when the sender's first slot began (an offset, leading
silence) nor the sender's exact symbol clock (a clock that runs a few per cent fast or
slow, and whose error drifts). It knows the preamble's symbols and the nominal
:math:`\Delta\tau`.

**Time model.** The sender's slot boundaries lie at
:math:`B_k = t_0 + s k + g k^2 / 2`: a start :math:`t_0`, a slot length :math:`s` at the
start and a change :math:`g` of the slot length per slot (slot k lasts
:math:`s + g (k + 1/2)`). That is the sender of :func:`hgchan.link.sender_schedule`,
whose boundaries are :math:`lead + (1 + c_0) s' + d s'^2 / 2S` at nominal time
:math:`s' = k \Delta\tau` of :math:`S = N \Delta\tau`: :math:`t_0` = lead,
:math:`s = (1 + c_0)\Delta\tau`, :math:`g = d \Delta\tau / N`. The crossings of the width
(the zero-crossing trigger) give intervals, and the phase model of
:mod:`hgchan.decoder.template` says each interval passes one cycle:
:math:`o_i r_b + (L_i - o_i) r_a = 1` for the pair (a, b) of levels of the slots around
its end, :math:`o_i` its overlap with the slot where it ends.

**Search** (:func:`locate_frame`, the preamble alone). For a candidate :math:`(t_0, s)`
with :math:`g = 0` the rates :math:`r_d` follow by least squares, and the candidate's
score is the rms residual :math:`\sigma_\varphi(t_0, s)`. The frame is the minimum over
a grid, :math:`t_0 \in [0, t_{max}]` in steps of :math:`s/20` with a stated bound
:math:`t_{max}` (:data:`MAX_OFFSET_SLOTS` slots: the search uses neither the record's end
nor the message's length), :math:`s/\Delta\tau \in [0.96, 1.04]` in steps of 0.25 % (the
clock errors :data:`CLOCK_RANGE` = 3.5 % and two steps beyond), refined twice on a grid
ten times finer around the best point. From there :func:`fit_clock` fits
:math:`(t_0, s, g)` and the rates together (Gauss-Newton: the phases are bilinear in
both). With one slot length fitted to a drifting clock the start came out biased by up
to :math:`d P^2 \Delta\tau / 12 N` (the best line through the quadratic over the P
preamble slots): 7.5 tau early for a 2 % drift, a 100 tau offset, PRR at 250 tau, which
reported 0.06 tau of resolution.

**Following the clock** (:func:`follow_clock`, the message). The windows after the
preamble are not one slot length extrapolated (that put the windows of a 300-slot
message with a 2 % drift 1-3 slots off, decoded with hundreds of errors called "ok"):
the clock fitted to the slots so far is extrapolated :data:`FOLLOW_GROWTH` times as far,
the new slots' levels are decided from their crossings by the same phase model (a
Viterbi pass over the previous level; only the clock uses these decisions), and the
clock is fitted again to every slot so far. The quadratic extrapolation's error over
half the fitted length is a small part of a slot (below 1 tau at 60 tau per slot in the
cases of ``tests/receiver/test_sync.py``), so each step's decisions are made on windows
that are nearly right; the last fit uses the whole frame and gives the reported
:math:`(t_0, s, g)` and the windows' boundaries. A stretch whose crossings the followed
clock explains worse than the preamble's fit allows (:data:`FOLLOW_RATIO`,
:data:`FOLLOW_FLOOR`) means the clock was lost
(a clock that is not of this model, or noise): refused, never decoded.

**Tolerance.** A reported value carries ``*_uncertainty``: the grid's resolution (half
its final step, :math:`\Delta\tau/4000` for :math:`t_0`), :data:`UNCERTAINTY_SIGMAS`
standard errors of the clock fit (its Gauss-Newton covariance), and what the phase model
may put on every boundary without a residual to show it, :math:`A`: one rms residual of
phase at a typical switch, :math:`\sigma_\varphi / \overline{|r_a - r_b|}`, plus the
oscillator's response lag (:data:`RESPONSE_ALLOWANCE` of the mean period; a constant lag
moves every boundary alike, a shift of :math:`t_0` that no fit can see). Boundaries each
off by up to :math:`A` move a fitted value by at most :math:`A \sum_k |V^+_{pk}|`
(:func:`_uncertain`). On paper-send-signal's channel, over drifts of -3.5 % to +3.5 %,
offsets 0-150 tau, 3-300 message slots and :math:`\Delta\tau` 60 and 250 (144 runs), the
located start is 0.18 tau early to 0.004 late, the last boundary within 0.2 tau; the uncertainty
reported is 0.94-1.07 tau, and covers every start, slot, drift and end.
``tests/receiver/test_sync.py`` checks the cover and the two-gel tolerance of
``tests/receiver/test_sync_truth.py`` (the start within 5e-3 of a slot).

What is refused (:class:`SyncError`), never decoded:

- a candidate whose window shows no level change is no candidate: its level rates must
  explain the crossings :data:`DISTINCT` times better than one common rate. The idle hold
  plays the preamble's first level, and a de Bruijn preamble starts with a run of it
  (0, 0 ternary; 0, 0, 0 binary): a window on that one level fits any assignment of
  levels with equal rates and a residual near 0 (before this, a start within ~2.4 slots
  of the bound returned t0 = 0 and the wrong text);
- a candidate with crossing intervals in fewer than :data:`MIN_COVERAGE` of the
  preamble's slots (the intervals of a few slots fit a wrong frame exactly);
- a best fit that is poor (:data:`MAX_RESIDUAL`), or a second alignment that fits about as
  well (:data:`AMBIGUITY`);
- a best slot on the edge of the slot grid, or a best start beyond the offset bound: the
  minimum lies outside the search (a clock beyond :data:`CLOCK_RANGE`, a later start),
  so the frame found is not the sender's;
- a followed clock whose slot at the frame's start or end lies beyond the slot search,
  or a stretch of the message that it does not explain (:func:`follow_clock`).

Only a preamble of at least :data:`MIN_PREAMBLE` symbols holding every level is accepted:
fewer equations than the three rates and two clock parameters cannot tell a wrong clock
from a right one.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Sequence

import numpy as np

from hgchan.errors import InputError

#: shortest preamble (symbols) that can synchronise
MIN_PREAMBLE = 8


def check_sync_preamble(preamble: Sequence[int], radix: int) -> np.ndarray:
    """The preamble as an int array, or :class:`InputError` on ``preamble``."""
    pre = np.asarray(list(preamble), dtype=int)
    if pre.size < MIN_PREAMBLE or np.unique(pre).size < radix:
        raise InputError("preamble", pre.tolist(),
                         f"too short to synchronise: needs at least {MIN_PREAMBLE} symbols "
                         f"holding all {radix} levels (use --decoder template or viterbi, "
                         f"whose preamble is a de Bruijn sequence)")
    return pre


def _fit(c: np.ndarray, pre: np.ndarray, radix: int, t0: float, s: float
         ) -> tuple[float, float]:
    """``(fit, common)``: the rms phase residual of the level rates' least-squares fit for
    the frame ``(t0, s)``, and that of one common rate for every level (the crossing
    intervals' own spread); ``(inf, inf)`` where too few intervals fall in the preamble,
    fewer than :data:`MIN_COVERAGE` of its slots (after the first) have one ending in
    them, or a rate comes out non-positive."""
    a, b = c[:-1], c[1:]
    j = np.floor((b - t0) / s).astype(int)
    keep = (j >= 1) & (j < pre.size) & (b - a < 2.0 * s) & (a >= t0)
    if keep.sum() < radix + 3:
        return np.inf, np.inf
    a, b, j = a[keep], b[keep], j[keep]
    if np.unique(j).size < MIN_COVERAGE * (pre.size - 1):  # a few slots' intervals
        return np.inf, np.inf                               # fit a wrong frame exactly
    overlap = b - np.maximum(a, t0 + j * s)
    A = np.zeros((j.size, radix))
    np.add.at(A, (np.arange(j.size), pre[j]), overlap)
    np.add.at(A, (np.arange(j.size), pre[j - 1]), (b - a) - overlap)
    rates, *_ = np.linalg.lstsq(A, np.ones(j.size), rcond=None)
    if not np.all(rates > 0):
        return np.inf, np.inf
    fit = float(np.sqrt(np.mean((A @ rates - 1.0) ** 2)))
    L = b - a
    common = float(np.sqrt(np.mean((L * (L.sum() / (L @ L)) - 1.0) ** 2)))
    return fit, common


def _residual(c: np.ndarray, pre: np.ndarray, radix: int, t0: float, s: float) -> float:
    """The candidate's score: its fit's rms phase residual, or ``inf`` where the level
    rates explain the crossings no better than :data:`DISTINCT` times one common rate.
    Such a window shows no level change (it lies on one held level: the idle hold and a
    preamble that starts with that level); any assignment of levels then fits it with
    equal rates and a residual near 0, which says nothing of where the preamble is."""
    fit, common = _fit(c, pre, radix, t0, s)
    return fit if common > DISTINCT * fit else np.inf


@dataclass(frozen=True)
class Frame:
    """A located frame: its start, its slot length at the start and the slot's drift,
    their uncertainty, and how well the preamble fits.

    Attributes:
        t0, slot: the frame start and the sender's slot length at it [tau].
        drift: the change of the slot length per slot [tau/slot]: slot boundary
            :math:`k` lies at :math:`t_0 + s k + g k^2/2` (module docstring).
        t0_resolution, slot_resolution: half the final step of the grid search (the
            one-slot fit: where its minimum lies).
        t0_uncertainty, slot_uncertainty, drift_uncertainty: what the reported values
            may be off by: the resolution, :data:`UNCERTAINTY_SIGMAS` standard errors of
            the clock fit (its Gauss-Newton covariance, rates and clock together) and
            the phase model's allowance (module docstring, "Tolerance").
        end_uncertainty: the same for the last slot boundary the windows use [tau].
        residual: the rms phase residual of the fit (cycles); ``runner_up`` the best
            residual of a candidate frame start at least half a slot away (an ambiguous
            preamble fits two alignments nearly equally; ``inf`` where every such window
            is no candidate: it shows no level change, module docstring).
        followed: the slots whose levels the clock fit used (the preamble's, then the
            message's as :func:`follow_clock` decided them).
        boundaries: the slot boundaries the windows use (``followed`` + 1 of them after
            :func:`follow_clock`; ``None`` from :func:`locate_frame`).
    """

    t0: float
    slot: float
    t0_resolution: float
    slot_resolution: float
    residual: float
    runner_up: float
    drift: float = 0.0
    t0_uncertainty: float = float("nan")
    slot_uncertainty: float = float("nan")
    drift_uncertainty: float = float("nan")
    end_uncertainty: float = float("nan")
    followed: int = 0
    boundaries: np.ndarray | None = field(default=None, compare=False, repr=False)

    def boundary(self, k: np.ndarray | float) -> np.ndarray:
        """Slot boundary ``k`` of the clock model, :math:`t_0 + s k + g k^2 / 2`."""
        k = np.asarray(k, dtype=float)
        return self.t0 + self.slot * k + 0.5 * self.drift * k * k

    def record(self) -> dict[str, float | int | None]:
        """The ``--json`` fields of the frame (None for a value that is not finite)."""
        def num(x: float) -> float | None:
            return float(x) if np.isfinite(x) else None

        return {"t0": self.t0, "slot": self.slot, "drift": self.drift,
                "t0_resolution": self.t0_resolution,
                "slot_resolution": self.slot_resolution,
                "t0_uncertainty": num(self.t0_uncertainty),
                "slot_uncertainty": num(self.slot_uncertainty),
                "drift_uncertainty": num(self.drift_uncertainty),
                "end_uncertainty": num(self.end_uncertainty),
                "followed_slots": self.followed,
                "residual": self.residual, "runner_up": num(self.runner_up)}


def find_frame(crossings: np.ndarray, preamble: Sequence[int], radix: int, dtau: float,
               search: float | None = None, *, max_offset: float | None = None) -> tuple[float, float]:
    """``(t0, slot)`` of :func:`locate_frame` (kept for callers of the old signature;
    ``search`` is the offset bound)."""
    frame = locate_frame(crossings, preamble, radix, dtau,
                         max_offset=search if max_offset is None else max_offset)
    return frame.t0, frame.slot


#: the largest start offset the search covers, in nominal slots (a stated bound: the
#: receiver knows nothing of the record's end or the message's length)
MAX_OFFSET_SLOTS = 8.0
#: the sender clock errors the search covers: slots of (1 +- CLOCK_RANGE) dtau (a clock
#: outside it is refused as input under preamble sync)
CLOCK_RANGE = 0.035
#: the slot grid reaches this much beyond CLOCK_RANGE (two steps), so that a clock at the
#: range's end is found inside the grid; a best slot in the outer step is refused
SEARCH_MARGIN = 0.005
#: a preamble whose rms phase residual exceeds this (cycles) is not found
MAX_RESIDUAL = 0.2
#: a second alignment whose residual is within this factor of the best is ambiguous
AMBIGUITY = 1.25
#: the share of the preamble's slots (after the first) in which a crossing interval of a
#: candidate frame must end (a slot shorter than a period may hold none): the intervals
#: of a few slots, where the record oscillates only late, fit a wrong frame exactly
MIN_COVERAGE = 0.75
#: a candidate frame whose level rates explain the crossings less than this factor better
#: than one common rate is degenerate (its window shows no level change): no candidate
DISTINCT = 2.0


def locate_frame(crossings: np.ndarray, preamble: Sequence[int], radix: int, dtau: float,
                 *, max_offset: float | None = None) -> Frame:
    """The frame start in ``[0, max_offset]`` (default :data:`MAX_OFFSET_SLOTS` slots) and
    the slot length in ``(1 +- CLOCK_RANGE) dtau`` (searched two steps beyond) that best
    explain the crossings of the
    preamble (module docstring). A coarse grid (t0 in steps of s/20, s in steps of 0.25 %)
    is refined twice, each time ten times finer around the best point. From there
    :func:`fit_clock` fits the start, the slot at the start and its drift to the
    preamble's slots; the frame returned holds those, with their uncertainty
    (:func:`follow_clock` then follows the clock through the message).

    A candidate whose level rates explain the crossings no better than one common rate
    (:data:`DISTINCT`) is no candidate: its window shows no level change.

    Raises:
        SyncError: no frame explains the crossings (residual above
            :data:`MAX_RESIDUAL`, or no window shows the preamble's levels); the best
            slot lies on the edge of the slot grid (a clock beyond :data:`CLOCK_RANGE`)
            or the best start beyond the offset bound (the minimum lies outside the
            search, the frame found is not the sender's); or two alignments half a slot
            or more apart explain them about equally well (within :data:`AMBIGUITY`).
    """
    pre = check_sync_preamble(preamble, radix)
    bound = MAX_OFFSET_SLOTS * dtau if max_offset is None else float(max_offset)
    if not bound >= 0:
        raise InputError("max_offset", max_offset, "must be non-negative")
    c = np.asarray(crossings, dtype=float)
    scores: list[tuple[float, float, float]] = []
    for scale in np.arange(1 - CLOCK_RANGE - SEARCH_MARGIN,
                           1 + CLOCK_RANGE + SEARCH_MARGIN + 1e-9, 0.0025):
        s = scale * dtau
        for t0 in np.arange(0.0, bound + s / 40, s / 20):
            scores.append((_residual(c, pre, radix, t0, s), t0, s))
    best = min(scores)
    step_t, step_s = dtau / 20, 0.0025 * dtau
    for _ in range(2):
        _, t_best, s_best = best
        step_t, step_s = step_t / 10, step_s / 10
        for s in s_best + step_s * np.arange(-10, 11):
            for t0 in t_best + step_t * np.arange(-10, 11):
                if t0 < 0:
                    continue
                r = _residual(c, pre, radix, t0, s)
                if r < best[0]:
                    best = (r, t0, s)
    r_best, t_best, s_best = best
    others = [r for r, t0, s in scores if abs(t0 - t_best) >= 0.5 * s_best]
    runner_up = min(others) if others else np.inf
    frame = Frame(float(t_best), float(s_best), 0.5 * step_t, 0.5 * step_s, float(r_best),
                  float(runner_up))
    if not np.isfinite(r_best):
        fits = [(_fit(c, pre, radix, t0, s), t0) for _, t0, s in scores]
        fits = [(f, cm, t0) for (f, cm), t0 in fits if np.isfinite(f)]
        if fits:
            f, cm, t0 = min(fits)
            raise SyncError(frame, "no frame start explains the preamble's crossings better "
                            "than one common period: its levels are not seen (the best "
                            f"window, from {t0:.4g} tau, fits {f:.3g} cycles rms against "
                            f"{cm:.3g} for one period; a window on one held level, or "
                            "noise)")
        raise SyncError(frame, "no frame start explains the preamble's crossings (too few "
                        "crossings in every window; does the width oscillate?)")
    if r_best > MAX_RESIDUAL:
        raise SyncError(frame, "no frame start explains the preamble's crossings (rms phase "
                        f"residual {r_best:.3g} cycles; does the width oscillate?)")
    if abs(s_best / dtau - 1) > CLOCK_RANGE + SEARCH_MARGIN / 2:
        raise SyncError(frame, f"the best slot, {s_best:.4g} tau ({s_best / dtau - 1:+.2%} "
                        "of the nominal), lies on the edge of the search (clock errors "
                        f"within +-{CLOCK_RANGE:.1%}): the sender's clock is outside it, "
                        "and this frame is not its")
    if t_best > bound + s_best / 40:
        raise SyncError(frame, f"the best frame start, {t_best:.4g} tau, lies beyond the "
                        f"search's end ({bound:.4g} tau): the preamble may start later, "
                        "and this frame is not its")
    if runner_up <= AMBIGUITY * r_best:
        raise SyncError(frame, f"the preamble is ambiguous: frame starts {t_best:.4g} and "
                        f"another half a slot or more away fit within {AMBIGUITY:g}x")
    clock = fit_clock(c, pre, radix, t_best, s_best, 0.0)
    if clock is None:  # the one-slot fit stands; its uncertainty is not known
        return frame
    return _uncertain(frame, clock, pre.size, pre.size)


class SyncError(Exception):
    """The preamble was not found, or found twice: the receiver has no frame."""

    def __init__(self, frame: Frame, message: str):
        self.frame = frame
        super().__init__(message)


# ------------------------------------------------------------------ the slot clock
#: the reported uncertainties hold this many standard errors of the clock fit (plus the
#: grid's resolution and the model's allowance, :func:`_uncertain`): the phase model's
#: residual is systematic (the transient after each switch), not independent noise, so
#: one standard error under-covers
UNCERTAINTY_SIGMAS = 4.0
#: a lag between the sender's switch and the change of the oscillator's rate moves every
#: boundary alike: it is a shift of t0, which no residual shows. The uncertainty of a
#: boundary allows this fraction of the mean period for it (measured: the two-gel link's
#: start at most 0.18 tau early, the networks' receivers that hear the sender 0.25 tau:
#: at most 0.6 % of the mean period of ~44 tau)
RESPONSE_ALLOWANCE = 0.01
#: :func:`follow_clock` extends the slots it has fitted by this factor at each step (the
#: quadratic's extrapolation error grows with the square of the distance beyond them)
FOLLOW_GROWTH = 1.5
#: a stretch of message slots whose intervals the followed clock explains worse than
#: FOLLOW_RATIO times the preamble's clock fit plus FOLLOW_FLOOR (rms phase residual,
#: cycles) has lost the clock: refused. On paper-send-signal the fit leaves 2e-4 to 3e-4
#: cycles rms with and without a drift; a boundary 0.3 slot off at 60 tau puts ~0.1
#: cycles on each interval that straddles a change of level
FOLLOW_RATIO = 4.0
FOLLOW_FLOOR = 0.01


def _intervals(c: np.ndarray, bounds: np.ndarray, first: int, last: int
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(a, b, j)``: the crossing intervals that end in slot ``first <= j < last`` of the
    boundaries ``bounds`` and begin in slot ``j`` or ``j - 1`` (at or after boundary 0):
    the intervals the two-level phase model explains (an interval over two boundaries
    holds a missed crossing or a slot shorter than a period)."""
    a, b = c[:-1], c[1:]
    j = np.searchsorted(bounds, b, side="right") - 1
    i = np.searchsorted(bounds, a, side="right") - 1
    keep = (j >= first) & (j < last) & (i >= 0) & (j - i <= 1)
    return a[keep], b[keep], j[keep]


def _clock_system(c: np.ndarray, labels: np.ndarray, radix: int, t0: float, s: float,
                  g: float, rates: np.ndarray | None
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    r"""The phase equations of the labelled slots under the clock ``(t0, s, g)``: the
    overlap matrix ``A`` (interval i's time under each level), the Jacobian ``W`` of
    the phases with respect to ``(t0, s, g)`` at ``rates`` (interval i's boundary
    :math:`B_j` enters with weight :math:`r_{l_{j-1}} - r_{l_j}`, and
    :math:`\partial B_j / \partial (t_0, s, g) = (1, j, j^2/2)`), the slot index ``j``
    of each interval's end, and its straddle flag."""
    k = np.arange(labels.size + 1, dtype=float)
    bounds = t0 + s * k + 0.5 * g * k * k
    a, b, j = _intervals(c, bounds, 0, labels.size)
    cross = a < bounds[j]
    prev = labels[np.maximum(j - 1, 0)]
    here = labels[j]
    into = b - np.where(cross, bounds[j], a)
    rows = np.arange(j.size)
    A = np.zeros((j.size, radix))
    np.add.at(A, (rows, here), into)
    np.add.at(A, (rows, prev), (b - a) - into)
    W = np.zeros((j.size, 3))
    if rates is not None:
        weight = np.where(cross, rates[prev] - rates[here], 0.0)
        W = weight[:, None] * np.column_stack([np.ones(j.size), j, 0.5 * j * j])
    return A, W, j, cross


@dataclass(frozen=True)
class _Clock:
    r"""A fitted slot clock: ``(t0, s, g)``, the level rates, the rms residual, the
    covariance of ``(t0, s, g)``, the number of equations, and ``bias``: the shift of a
    boundary that one rms residual of phase at a typical switch stands for,
    :math:`\sigma_\varphi / \overline{|r_a - r_b|}` (rms over the intervals that
    straddle a change of level): the phase model's error is systematic (the transient
    after a switch is the same at every switch of a pair), so it moves every boundary
    alike and does not average out as the covariance assumes."""

    t0: float
    slot: float
    drift: float
    rates: np.ndarray
    residual: float
    cov: np.ndarray
    n: int
    bias: float

    def bounds(self, n: int) -> np.ndarray:
        k = np.arange(n + 1, dtype=float)
        return self.t0 + self.slot * k + 0.5 * self.drift * k * k

    def spread(self, k: float) -> float:
        """The standard error of boundary ``k``."""
        v = np.array([1.0, k, 0.5 * k * k])
        return float(np.sqrt(max(v @ self.cov @ v, 0.0)))


def fit_clock(c: np.ndarray, labels: Sequence[int], radix: int, t0: float, s: float,
              g: float = 0.0, *, iterations: int = 20) -> _Clock | None:
    r"""The slot clock :math:`B_k = t_0 + s k + g k^2/2` and the level rates :math:`r_d`
    that minimise the rms phase residual of the crossing intervals of the labelled slots
    (:math:`\sum_m r_{l_m} o_{im} = 1` for interval i's overlaps :math:`o_{im}` with the
    slots it spans), from the start ``(t0, s, g)``. The phases are bilinear in the rates
    and the clock, so Gauss-Newton on both at once converges in a few steps; each step
    re-assigns the intervals to the slots of the current clock. The covariance of
    :math:`(t_0, s, g)` is :math:`\hat\sigma^2 (J^T J)^{-1}` of the joint Jacobian (rates
    and clock), with :math:`\hat\sigma^2` the residual's mean square over the degrees of
    freedom. ``None`` where too few equations remain or a rate comes out non-positive."""
    labels = np.asarray(labels, dtype=int)
    x = np.array([t0, s, g], dtype=float)
    rates = None
    for _ in range(iterations):
        A, _, j, _ = _clock_system(c, labels, radix, *x, None)
        if j.size < radix + 4:
            return None
        if rates is None:
            rates, *_ = np.linalg.lstsq(A, np.ones(j.size), rcond=None)
        A, W, j, _ = _clock_system(c, labels, radix, *x, rates)
        J = np.column_stack([A, W])
        e = A @ rates - 1.0
        scale = np.maximum(np.abs(J).max(axis=0), 1e-300)
        step, *_ = np.linalg.lstsq(J / scale, -e, rcond=None)
        step /= scale
        rates = rates + step[:radix]
        x = x + step[radix:]
        if abs(step[radix]) < 1e-6 * s and abs(step[radix + 1]) < 1e-9 * s:
            break
    A, W, j, _ = _clock_system(c, labels, radix, *x, rates)
    if j.size < radix + 4 or not np.all(rates > 0):
        return None
    e = A @ rates - 1.0
    J = np.column_stack([A, W])
    dof = max(j.size - J.shape[1], 1)
    cov = float(e @ e) / dof * np.linalg.pinv(J.T @ J)
    rms = float(np.sqrt(np.mean(e * e)))
    w = W[:, 0][W[:, 0] != 0]
    bias = rms / float(np.sqrt(np.mean(w * w))) if w.size else np.inf
    return _Clock(float(x[0]), float(x[1]), float(x[2]), rates, rms, cov[radix:, radix:],
                  int(j.size), bias)


def _decide(c: np.ndarray, bounds: np.ndarray, before: int, rates: np.ndarray,
            first: int, last: int) -> np.ndarray:
    """The levels of slots ``first .. last - 1`` that best explain their intervals'
    phases under the boundaries ``bounds`` and the level ``rates`` (the slot before has
    level ``before``): the phase model's cost :math:`(r_{l_{j-1}} o' + r_{l_j} o - 1)^2`
    of each interval, minimised over the sequence (Viterbi over the previous level).
    Only the clock uses these decisions; the decoder makes its own."""
    radix = rates.size
    a, b, j = _intervals(c, bounds, first, last)
    cross = a < bounds[j]
    into = b - np.where(cross, bounds[j], a)
    # cost[i, p, q]: interval i with the slot before at level p, its own at q
    phase = (rates[None, :, None] * ((b - a) - into)[:, None, None]
             + rates[None, None, :] * into[:, None, None])
    cost = np.zeros((last - first, radix, radix))
    np.add.at(cost, j - first, (phase - 1.0) ** 2)
    best = cost[0, before].copy()
    back = np.zeros((last - first, radix), dtype=int)
    for m in range(1, last - first):
        total = best[:, None] + cost[m]
        back[m] = np.argmin(total, axis=0)
        best = total[back[m], np.arange(radix)]
    out = np.zeros(last - first, dtype=int)
    out[-1] = int(np.argmin(best))
    for m in range(last - first - 1, 0, -1):
        out[m - 1] = back[m, out[m]]
    return out


def _uncertain(frame: Frame, clock: _Clock, n: int, followed: int) -> Frame:
    r"""``frame`` with the clock's values and their uncertainty: the grid's resolution,
    :data:`UNCERTAINTY_SIGMAS` standard errors of the fit, and what the phase model may
    put on every boundary without a residual to show it: its ``bias`` (:class:`_Clock`)
    plus the response lag (:data:`RESPONSE_ALLOWANCE` of the mean period), :math:`A`.
    Boundaries each off by up to :math:`A` (alike, or not) move a least-squares value
    :math:`p` of :math:`(t_0, s, g)` by at most :math:`A \sum_k |V^+_{pk}|` for the
    clock's design :math:`V_k = (1, k, k^2/2)` over the ``followed`` + 1 fitted
    boundaries (about 2 for :math:`t_0`, 0.56 / N for s and 0.06 / N^2 for g, less for
    more slots); the end boundary ``n`` likewise."""
    k = np.arange(followed + 1, dtype=float)
    pinv = np.linalg.pinv(np.column_stack([np.ones_like(k), k, 0.5 * k * k]))
    gain = np.abs(pinv)
    end = np.array([1.0, n, 0.5 * n * n]) @ pinv
    model = clock.bias + RESPONSE_ALLOWANCE / float(np.mean(clock.rates))
    sd = UNCERTAINTY_SIGMAS * np.sqrt(np.maximum(np.diag(clock.cov), 0.0))
    t_gain, s_gain, g_gain = model * gain.sum(axis=1)
    return replace(frame, t0=clock.t0, slot=clock.slot, drift=clock.drift,
                   t0_uncertainty=frame.t0_resolution + float(sd[0]) + t_gain,
                   slot_uncertainty=frame.slot_resolution + float(sd[1]) + s_gain,
                   drift_uncertainty=float(sd[2]) + g_gain,
                   end_uncertainty=(frame.t0_resolution + UNCERTAINTY_SIGMAS
                                    * clock.spread(n) + model * float(np.abs(end).sum())),
                   followed=followed)


def follow_clock(crossings: np.ndarray, frame: Frame, preamble: Sequence[int], radix: int,
                 n_slots: int, dtau: float) -> Frame:
    r"""Follow the sender's slot clock from the located ``frame`` through all ``n_slots``
    slots (the preamble's first): the windows then sit where the sender's slots are,
    however its slot length drifts (module docstring, "Time model").

    From the slots fitted so far (first the preamble's, with their known levels) the
    clock :math:`B_k = t_0 + s k + g k^2/2` is extrapolated :data:`FOLLOW_GROWTH` times
    as far; the levels of the new slots are decided from their crossings by the phase
    model with the fitted rates (:func:`_decide`, two slots beyond, which are decided
    again in the next step), and the clock and rates are fitted again to every slot so
    far (:func:`fit_clock`). The last fit gives the frame, the windows' boundaries and
    their uncertainty.

    Raises:
        SyncError: the clock is lost: a stretch of new slots is explained worse than
            :data:`FOLLOW_RATIO` times the preamble's residual plus
            :data:`FOLLOW_FLOOR` (a clock that is not a steady drift, or noise); or
            the fit fails; or the followed slot leaves the clock range searched
            (:data:`CLOCK_RANGE` and :data:`SEARCH_MARGIN`).
    """
    c = np.asarray(crossings, dtype=float)
    labels = np.asarray(check_sync_preamble(preamble, radix), dtype=int)
    clock = fit_clock(c, labels, radix, frame.t0, frame.slot, frame.drift)
    if clock is None:
        raise SyncError(frame, "the clock fit of the preamble failed (too few crossing "
                        "intervals, or a level rate came out non-positive)")
    limit = FOLLOW_RATIO * clock.residual + FOLLOW_FLOOR
    while labels.size < n_slots:
        done = labels.size
        upto = min(n_slots, max(done + 2, int(np.ceil(FOLLOW_GROWTH * done))))
        ahead = min(n_slots, upto + 2)
        bounds = clock.bounds(ahead)
        new = _decide(c, bounds, int(labels[-1]), clock.rates, done, ahead)[:upto - done]
        trial = np.r_[labels, new]
        fitted = fit_clock(c, trial, radix, clock.t0, clock.slot, clock.drift)
        if fitted is None:
            raise SyncError(_uncertain(frame, clock, done, done), f"the slot clock was "
                            f"lost after slot {done} of {n_slots}: its fit over the next "
                            "slots failed (too few crossings there?)")
        A, _, j, _ = _clock_system(c, trial, radix, fitted.t0, fitted.slot, fitted.drift,
                                   fitted.rates)
        stretch = j >= done
        rms = float(np.sqrt(np.mean((A[stretch] @ fitted.rates - 1) ** 2))) \
            if stretch.any() else 0.0
        if rms > limit:
            raise SyncError(_uncertain(frame, clock, done, done), f"the slot clock was "
                            f"lost after slot {done} of {n_slots}: slots {done}-{upto - 1} "
                            f"fit {rms:.3g} cycles rms (above {limit:.3g}, the "
                            "preamble's fit allows): a clock the receiver does not follow "
                            "(not a steady drift), or noise")
        labels, clock = trial, fitted
    out = _uncertain(frame, clock, n_slots, labels.size)
    out = replace(out, residual=clock.residual, boundaries=clock.bounds(n_slots))
    for k, name in ((0, "start"), (n_slots, "end")):
        length = clock.slot + clock.drift * max(k - 0.5, 0.5)
        if abs(length / dtau - 1) > CLOCK_RANGE + SEARCH_MARGIN:
            raise SyncError(out, f"the followed slot at the frame's {name}, {length:.4g} "
                            f"tau ({length / dtau - 1:+.2%} of the nominal), lies beyond "
                            f"the clock range searched (+-{CLOCK_RANGE:.1%}): this clock "
                            "is not the sender's")
    return out
