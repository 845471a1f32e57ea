r"""The ``repeat<n>`` layer: every digit sent :math:`n` times, majority-decoded.

Decoding takes a majority vote over the copies that were not erased; with no repeated
value (all distinct) it takes the median of the surviving copies, the lower middle one for
an even count. ``repeat3`` corrects one wrong copy per digit, or two erasures; a digit
whose copies are all erased stays erased. Any radix; rate :math:`1/n`.
"""

from __future__ import annotations

import numpy as np

from hgchan.encoding.layers.base import ERASURE, Layer

__all__ = ["RepeatLayer"]


class RepeatLayer(Layer):
    """Each digit sent ``count`` times, majority-decoded (module docstring)."""

    name = "repeat"
    counted = True
    corrects_erasures = True

    def erasures_corrected(self) -> int:
        return self.count - 1      # a run that long leaves a copy of every digit

    def length(self, n: int) -> int:
        return self.count * n

    def encode(self, digits: np.ndarray) -> np.ndarray:
        return np.repeat(digits, self.count, axis=1)

    def decode(self, symbols: np.ndarray, n: int) -> np.ndarray:
        copies = symbols.reshape(symbols.shape[0], n, self.count)
        out = np.full(copies.shape[:2], ERASURE, dtype=np.int64)
        for idx in np.ndindex(*copies.shape[:2]):
            valid = np.sort(copies[idx][copies[idx] >= 0])
            if not valid.size:
                continue
            values, counts = np.unique(valid, return_counts=True)
            if counts.max() > 1:
                out[idx] = values[np.argmax(counts)]
            else:  # all distinct: the median (lower middle for an even count)
                out[idx] = valid[(valid.size - 1) // 2]
        return out
