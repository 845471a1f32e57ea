r"""Frame and symbol-clock synchronisation from a known preamble (``--sync preamble``).

The receiver does not know when the sender's first slot began (an offset, leading
silence) nor the sender's exact symbol clock (a clock that runs a few per cent fast or
slow). It knows the preamble's symbols and the nominal :math:`\Delta\tau`. For a candidate
frame start :math:`t_0` and slot length :math:`s`, slot :math:`j` is
:math:`[t_0 + j s, t_0 + (j+1) s)`; the crossings of the width (the zero-crossing trigger)
give intervals, and the phase model of :mod:`hgchan.decoder.template` says each interval
passes one cycle: :math:`o_i r_b + (L_i - o_i) r_a = 1` for the pair (a, b) of known
preamble symbols around its end. The rates :math:`r_d` follow by least squares, and the
candidate's score is the rms residual :math:`\sigma_\varphi(t_0, s)`. The frame is the
minimum over a grid, :math:`t_0 \in [0, t_{max}]` in steps of :math:`s/20` with a stated
bound :math:`t_{max}` (:data:`MAX_OFFSET_SLOTS` slots: the search uses neither the record's
end nor the message's length), :math:`s/\Delta\tau \in [0.96, 1.04]` in steps of 0.25 %
(the clock errors :data:`CLOCK_RANGE` = 3.5 % and two steps beyond), refined twice on a
grid ten times finer around the best point.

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
  so the frame found is not the sender's.

Only a preamble of at least :data:`MIN_PREAMBLE` symbols holding every level is accepted:
fewer equations than the three rates and two clock parameters cannot tell a wrong clock
from a right one.
"""

from __future__ import annotations

from dataclasses import dataclass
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
    """A located frame: its start and slot length, their resolution, and how well the
    preamble fits.

    Attributes:
        t0, slot: the frame start and the sender's slot length [tau].
        t0_resolution, slot_resolution: half the final search step of each (the
            located values lie within these of the grid's best point).
        residual: the rms phase residual of the fit (cycles); ``runner_up`` the best
            residual of a candidate frame start at least half a slot away (an ambiguous
            preamble fits two alignments nearly equally; ``inf`` where every such window
            is no candidate: it shows no level change, module docstring).
    """

    t0: float
    slot: float
    t0_resolution: float
    slot_resolution: float
    residual: float
    runner_up: float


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
    is refined twice, each time ten times finer around the best point.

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
    return frame


class SyncError(Exception):
    """The preamble was not found, or found twice: the receiver has no frame."""

    def __init__(self, frame: Frame, message: str):
        self.frame = frame
        super().__init__(message)
