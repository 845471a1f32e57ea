r"""The ``differential`` layer: differential mapping within each character.

Symbol :math:`s_k = (s_{k-1} + d_k) \bmod M` with :math:`s_{-1} = 0` at the start of each
character, decoded as :math:`d_k = (s_k - s_{k-1}) \bmod M`. It makes the message
insensitive to a cyclic relabelling of levels, which this channel does not have: one
symbol error becomes two digit errors. It is offered for comparison
(``hgchan compare-protocols``), not as an improvement.
"""

from __future__ import annotations

import numpy as np

from hgchan.encoding.layers.base import ERASURE, Layer

__all__ = ["DifferentialLayer"]


class DifferentialLayer(Layer):
    """Differential mapping within each character (module docstring). Any radix."""

    name = "differential"
    erasure_spread = 2        # an erased s_k erases d_k and d_{k+1}

    def encode(self, digits: np.ndarray) -> np.ndarray:
        return np.cumsum(digits, axis=1) % self.radix

    def decode(self, symbols: np.ndarray, n: int) -> np.ndarray:
        prev = np.concatenate([np.zeros((symbols.shape[0], 1), np.int64), symbols[:, :-1]],
                              axis=1)
        digits = (symbols - prev) % self.radix
        erased = (symbols < 0) | (prev < 0)
        return np.where(erased, ERASURE, digits)
