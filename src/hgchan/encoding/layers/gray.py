r"""The ``gray`` layer: binary-reflected Gray mapping of each digit.

Digit :math:`d` is sent on level :math:`g(d) = d \oplus \lfloor d/2 \rfloor`, so adjacent
strain levels - the likely confusion of this channel, whose errors are a strain estimate
landing one level off - differ in one bit. The radix must be a power of two. Gray changes
the *bit* error rate, not the symbol error rate; :meth:`GrayLayer.labels` tells a sweep
which bits each level carries.
"""

from __future__ import annotations

import numpy as np

from hgchan.encoding.layers.base import ERASURE, Layer
from hgchan.errors import InputError

__all__ = ["GrayLayer", "gray", "gray_inverse"]


def gray(d: np.ndarray | int) -> np.ndarray:
    """Binary-reflected Gray code of ``d``.

    >>> gray(np.arange(4)).tolist()
    [0, 1, 3, 2]
    """
    d = np.asarray(d, dtype=np.int64)
    return d ^ (d >> 1)


def gray_inverse(g: np.ndarray | int) -> np.ndarray:
    """Inverse of :func:`gray`: the prefix XOR of the bits.

    >>> gray_inverse(np.array([0, 1, 3, 2])).tolist()
    [0, 1, 2, 3]
    """
    g = np.asarray(g, dtype=np.int64)
    d = g.copy()
    shift = g >> 1
    while np.any(shift):
        d ^= shift
        shift >>= 1
    return d


class GrayLayer(Layer):
    """Gray mapping of each digit (module docstring). Radix a power of two."""

    name = "gray"

    def check_radix(self) -> None:
        if self.radix & (self.radix - 1):
            raise InputError("radix", self.radix,
                             "the 'gray' layer needs a power of two (Gray mapping)")

    def encode(self, digits: np.ndarray) -> np.ndarray:
        return gray(digits)

    def decode(self, symbols: np.ndarray, n: int) -> np.ndarray:
        return np.where(symbols < 0, ERASURE, gray_inverse(np.maximum(symbols, 0)))

    def labels(self, values: np.ndarray) -> np.ndarray:
        return gray_inverse(values)
