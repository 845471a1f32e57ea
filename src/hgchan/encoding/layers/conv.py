r"""The ``conv[<K>]`` layer: a rate-1/2 convolutional code, Viterbi-decoded (komm), any radix.

``conv`` (``conv3``), ``conv4``, ..., ``conv7``: the feed-forward rate-1/2 code of
constraint length :math:`K` (memory :math:`K - 1`) with the largest free distance, from
the standard tables (Proakis, *Digital Communications*, table of rate-1/2 codes; octal
generators):

=====  ===========  ==============
 K     generators   :math:`d_free`
=====  ===========  ==============
 3     7, 5         5
 4     17, 15       6
 5     35, 23       7
 6     75, 53       8
 7     171, 133     10
=====  ===========  ==============

Each character's :math:`b` information bits are one zero-terminated block (komm's
``TerminatedConvolutionalCode``, ``mode = "zero-termination"``): :math:`K - 1` tail bits
bring the encoder back to state 0, so a character is :math:`2(b + K - 1)` coded bits and an
error never spreads to the next character. komm's ``ViterbiDecoder`` finds the codeword
nearest the received bits, with erased bits as zero L-values (they count for neither
path). Errors farther apart than a few constraint lengths are corrected one by one as long
as each error event is decodable: any :math:`\lfloor (d_\mathrm{free} - 1)/2 \rfloor`
errors within one decoding span are. The digits-to-bits-to-symbols mapping is in
:mod:`hgchan.encoding.layers.binary_code`, and so are the L-values of ``conv:soft``
(the same Viterbi decoder on the receiver's strain estimates instead of :math:`\pm 1`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from hgchan.encoding.layers.binary_code import BinaryCodeLayer
from hgchan.errors import InputError

__all__ = ["CODES", "ConvolutionalLayer"]

#: constraint length -> (octal generators, free distance), from the standard tables
CODES: dict[int, tuple[tuple[int, int], int]] = {
    3: ((0o7, 0o5), 5),
    4: ((0o17, 0o15), 6),
    5: ((0o35, 0o23), 7),
    6: ((0o75, 0o53), 8),
    7: ((0o171, 0o133), 10),
}


class ConvolutionalLayer(BinaryCodeLayer):
    """A terminated rate-1/2 convolutional code of komm, Viterbi-decoded (module
    docstring)."""

    name = "conv"
    parameters = r"(\d+)?"
    parameters_form = "[<K>]"
    default_arguments = "3"

    @classmethod
    def parse_arguments(cls, arguments: str) -> int:
        K = int(arguments or cls.default_arguments)
        if K not in CODES:
            raise InputError("codec", f"{cls.name}{arguments}",
                             f"constraint length K = {K} has no code here; K must be one of "
                             f"{', '.join(map(str, CODES))}")
        return K

    def configure(self, parsed: Any) -> None:
        self.constraint_length = parsed
        self.generators, self.min_distance = CODES[parsed]
        self.code_length = 2 * self.constraint_length  # unused: one block per character
        self.code_dimension = 1

    @property
    def memory(self) -> int:
        return self.constraint_length - 1

    def blocks(self, n_bits: int) -> int:
        return 1

    def coded_bits(self, n_bits: int) -> int:
        return 2 * (n_bits + self.memory)

    def make_code(self, n_bits: int) -> Any:
        import komm

        return komm.TerminatedConvolutionalCode(
            komm.ConvolutionalCode([list(self.generators)]), num_blocks=n_bits,
            mode="zero-termination")

    def make_decoder(self, code: Any) -> Any:
        import komm

        return komm.ViterbiDecoder(code, input_type="soft")

    def encode_bits(self, bits: np.ndarray, code: Any) -> np.ndarray:
        return np.asarray(code.encode(bits), dtype=np.int64).reshape(bits.shape[0], -1)

    def decode_blocks(self, received: np.ndarray, code: Any) -> np.ndarray:
        llr = np.where(received < 0, 0.0, 1.0 - 2.0 * received)
        return self.decode_blocks_soft(llr, code)

    def decode_blocks_soft(self, llr: np.ndarray, code: Any) -> np.ndarray:
        r"""Viterbi on L-values (hard bits arrive as :math:`\pm 1`, erasures as 0)."""
        return np.asarray(self._decoder(code).decode(llr), dtype=np.int64).reshape(
            llr.shape[0], -1)

    def check_soft(self) -> None:
        r"""Any constraint length decodes soft (the trellis has :math:`2^{K-1}` states)."""
