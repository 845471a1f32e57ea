r"""The ``calibrated`` decoder: learn each level's period from the preamble.

The protocol's preamble (known symbols) precedes the message. The learned period of level
:math:`d` is the median of the preamble periods sent at that level, :math:`T_d^{\mathrm{ref}}`;
each message window is decided by the nearest learned period in :math:`\log T`,

.. math::

    \hat d_k = \operatorname*{arg\,min}_d \bigl|\log T_k - \log T_d^{\mathrm{ref}}\bigr|,

and :math:`\hat E_k` is interpolated linearly between the learned points (the period is
monotone in :math:`E`); the confidence is the geometric margin of :math:`\log T_k` between
the learned :math:`\log T_d^{\mathrm{ref}}` (:func:`~hgchan.decoder.base.nearest_margin`).
It removes the strong-coupling formula's 4-8 % bias at Q = 40. With
fewer than two levels learned (no oscillation in the preamble) every symbol is an erasure.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from hgchan.decoder.base import ERASURE, DecodedSymbols, Decoder, nearest_margin
from hgchan.errors import InputError

if TYPE_CHECKING:
    from hgchan.receiver import WindowPeriods


class CalibratedDecoder(Decoder):
    """Learn each level's period from the preamble, then decide by nearest log-period."""

    name = "calibrated"
    needs_preamble = True

    def decode(self, periods: WindowPeriods, n_preamble: int = 0) -> DecodedSymbols:
        measured = np.asarray(periods.periods, dtype=float)
        pre = np.asarray(self.protocol.preamble_symbols, dtype=int)
        if n_preamble != len(pre) or n_preamble == 0:
            raise InputError("decoder", "calibrated",
                             f"needs the protocol's preamble of {len(pre)} symbols in front "
                             f"of the message (got {n_preamble} preamble windows)")
        learned = np.full(len(self.levels), np.nan)
        for level in range(len(self.levels)):
            values = measured[:n_preamble][pre == level]
            values = values[np.isfinite(values)]
            if values.size:
                learned[level] = float(np.median(values))
        known = np.flatnonzero(np.isfinite(learned))
        message = measured[n_preamble:]
        if known.size < 2:
            # nothing to calibrate on (no oscillation in the preamble): all erasures
            blank = np.full(message.shape, np.nan)
            return DecodedSymbols(np.full(message.shape, ERASURE, dtype=int), blank,
                                  message, learned)
        symbols = np.full(message.shape, ERASURE, dtype=int)
        ok = np.isfinite(message)
        dist = np.abs(np.log(message[ok, None]) - np.log(learned[None, known]))
        symbols[ok] = known[np.argmin(dist, axis=1)]
        # strain estimate: interpolate E against the learned periods (monotone in E)
        order = np.argsort(learned[known])
        strain = np.full(message.shape, np.nan)
        strain[ok] = np.interp(message[ok], learned[known][order], self.levels[known][order])
        with np.errstate(invalid="ignore", divide="ignore"):
            confidence = nearest_margin(np.log(message), np.log(learned[known]))
        return DecodedSymbols(symbols, strain, message, learned, confidence)

    def warnings(self, decoded: DecodedSymbols) -> list[str]:
        if np.sum(np.isfinite(decoded.reference_periods)) < 2:
            return ["calibration failed: the preamble windows hold no full period for "
                    "at least two levels; every symbol is an erasure"]
        return []
