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
minimum over a grid, :math:`t_0 \in [0, \text{search})` in steps of :math:`s/20`,
:math:`s/\Delta\tau \in [0.97, 1.03]` in steps of 0.25 %, refined on a grid ten times finer
around the best point. Only a preamble of at least :data:`MIN_PREAMBLE` symbols holding
every level is accepted: fewer equations than the three rates and two clock parameters
cannot tell a wrong clock from a right one.
"""

from __future__ import annotations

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


def _residual(c: np.ndarray, pre: np.ndarray, radix: int, t0: float, s: float) -> float:
    a, b = c[:-1], c[1:]
    j = np.floor((b - t0) / s).astype(int)
    keep = (j >= 1) & (j < pre.size) & (b - a < 2.0 * s) & (a >= t0)
    if keep.sum() < radix + 3:
        return np.inf
    a, b, j = a[keep], b[keep], j[keep]
    overlap = b - np.maximum(a, t0 + j * s)
    A = np.zeros((j.size, radix))
    np.add.at(A, (np.arange(j.size), pre[j]), overlap)
    np.add.at(A, (np.arange(j.size), pre[j - 1]), (b - a) - overlap)
    rates, *_ = np.linalg.lstsq(A, np.ones(j.size), rcond=None)
    if not np.all(rates > 0):
        return np.inf
    return float(np.sqrt(np.mean((A @ rates - 1.0) ** 2)))


def find_frame(crossings: np.ndarray, preamble: Sequence[int], radix: int, dtau: float,
               search: float) -> tuple[float, float]:
    """``(t0, slot)``: the frame start and slot length that best explain the crossings
    of the preamble (module docstring)."""
    pre = check_sync_preamble(preamble, radix)
    c = np.asarray(crossings, dtype=float)
    best = (np.inf, 0.0, dtau)
    for scale in np.arange(0.97, 1.03 + 1e-9, 0.0025):
        s = scale * dtau
        for t0 in np.arange(0.0, search, s / 20):
            r = _residual(c, pre, radix, t0, s)
            if r < best[0]:
                best = (r, t0, s)
    _, t_best, s_best = best
    for s in s_best + dtau * np.arange(-0.0025, 0.0025 + 1e-12, 0.00025):
        for t0 in t_best + s_best * np.arange(-0.05, 0.05 + 1e-12, 0.005):
            r = _residual(c, pre, radix, t0, s)
            if r < best[0]:
                best = (r, t0, s)
    if not np.isfinite(best[0]):
        raise InputError("sync", "preamble", "no frame start explains the preamble's "
                         "crossings (does the width oscillate?)")
    return float(best[1]), float(best[2])
