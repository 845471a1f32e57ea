r"""The ``golay[23|24]`` layer: the binary Golay code from komm, over any radix.

``golay`` (or ``golay23``) is the perfect :math:`(23, 12)` code, ``golay24`` the extended
:math:`(24, 12)` code:

.. math::

    d_{\min} = 7\ (23)\ \text{or}\ 8\ (24),\qquad
    t = \lfloor (d_{\min} - 1)/2 \rfloor = 3 .

Every pattern of at most three errors in a block of 23 is corrected and, the code being
perfect, every pattern of four is decoded to a wrong codeword (never detected). komm's
``GolayCode`` and its syndrome-table decoder; the digits-to-bits-to-symbols mapping is in
:mod:`hgchan.encoding.layers.binary_code`. A letter (5 bits in radix 2 or 3, 6 in radix 4)
takes one block.
"""

from __future__ import annotations

from typing import Any

from hgchan.encoding.layers.binary_code import BinaryCodeLayer

__all__ = ["GolayLayer"]


class GolayLayer(BinaryCodeLayer):
    """The binary Golay code of komm over any radix (module docstring)."""

    name = "golay"
    parameters = r"(23|24)?"
    parameters_form = "[23|24]"
    default_arguments = "23"

    def configure(self, parsed: Any) -> None:
        self.extended = parsed == "24"
        self.code_length = 24 if self.extended else 23
        self.code_dimension = 12
        self.min_distance = 8 if self.extended else 7

    def make_code(self, n_bits: int) -> Any:
        import komm

        return komm.GolayCode(extended=self.extended)
