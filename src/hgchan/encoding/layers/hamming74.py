r"""The ``hamming74`` layer: Hamming(7,4) over each character's bits. Radix 2 only.

A character's bits (5 for letters, 8 for bytes, most significant first) are padded with
zeros at the end to a multiple of 4 and sent as 7-bit codewords ``p1 p2 d1 p3 d2 d3 d4``
(parity bit :math:`p_i` covers the positions whose index has bit :math:`i` set):

.. math::

    c = d\,G \bmod 2,\qquad
    \hat d = \operatorname*{arg\,min}_{v \in \{0,1\}^4}
    \#\{j : r_j \ne -1,\ r_j \ne (vG)_j\}.

Decoding by minimum Hamming distance over the 16 codewords, counting only non-erased
positions, is syndrome decoding when nothing is erased; it corrects one error, or up to two
erasures, per codeword. Letters and bytes both take 14 symbols per character (rates 5/14
and 8/14).
"""

from __future__ import annotations

import numpy as np

from hgchan.encoding.layers.base import Layer
from hgchan.errors import InputError

__all__ = ["HAMMING74_CODEBOOK", "HammingLayer", "hamming74_decode", "hamming74_encode"]

#: generator of Hamming(7,4) in the positional form p1 p2 d1 p3 d2 d3 d4 (rows: d1..d4)
_G = np.array([[1, 1, 1, 0, 0, 0, 0],
               [1, 0, 0, 1, 1, 0, 0],
               [0, 1, 0, 1, 0, 1, 0],
               [1, 1, 0, 1, 0, 0, 1]], dtype=np.int64)
_DATA_POSITIONS = [2, 4, 5, 6]


def hamming74_encode(data: np.ndarray) -> np.ndarray:
    """``(..., 4)`` data bits -> ``(..., 7)`` codewords.

    >>> hamming74_encode(np.array([1, 0, 1, 1])).tolist()
    [0, 1, 1, 0, 0, 1, 1]
    """
    return (np.asarray(data, dtype=np.int64) @ _G) % 2


#: all 16 codewords, row ``v`` coding the data bits of ``v`` (most significant first)
HAMMING74_CODEBOOK = hamming74_encode((np.arange(16)[:, None] >> np.arange(3, -1, -1)) & 1)


def hamming74_decode(words: np.ndarray) -> np.ndarray:
    """``(..., 7)`` received bits (``-1`` erased) -> ``(..., 4)`` data bits of the nearest
    codeword over the non-erased positions."""
    words = np.asarray(words, dtype=np.int64)
    flat = words.reshape(-1, 7)
    valid = flat >= 0
    dist = ((flat[:, None, :] != HAMMING74_CODEBOOK[None, :, :]) & valid[:, None, :]).sum(-1)
    best = HAMMING74_CODEBOOK[np.argmin(dist, axis=1)]
    return best[:, _DATA_POSITIONS].reshape(*words.shape[:-1], 4)


class HammingLayer(Layer):
    """Hamming(7,4) over each character's bits (module docstring). Radix 2."""

    name = "hamming74"
    corrects_erasures = True

    def check_radix(self) -> None:
        if self.radix != 2:
            raise InputError("radix", self.radix,
                             "the 'hamming74' layer needs radix 2 (a binary protocol)")

    def erasures_corrected(self) -> int:
        return 2                   # d_min = 3: any two erasures in a codeword

    @staticmethod
    def _blocks(n: int) -> int:
        return -(-n // 4)

    def length(self, n: int) -> int:
        return 7 * self._blocks(n)

    def encode(self, digits: np.ndarray) -> np.ndarray:
        chars, n = digits.shape
        padded = np.zeros((chars, 4 * self._blocks(n)), dtype=np.int64)
        padded[:, :n] = digits
        return hamming74_encode(padded.reshape(chars, -1, 4)).reshape(chars, -1)

    def decode(self, symbols: np.ndarray, n: int) -> np.ndarray:
        chars = symbols.shape[0]
        data = hamming74_decode(symbols.reshape(chars, -1, 7)).reshape(chars, -1)
        return data[:, :n]
