r"""The ``hamming[<n>_<k>]`` layer: a binary Hamming code from komm, over any radix.

``hamming7_4`` (the default, ``hamming`` alone), ``hamming15_11``, ``hamming31_26``, ...:
the code with all :math:`2^\mu - 1` non-zero :math:`\mu`-bit columns in its check matrix,

.. math::

    n = 2^\mu - 1,\quad k = n - \mu,\quad d_{\min} = 3,\quad t = 1;

the extended code (an overall parity bit) is ``hamming8_4``, ``hamming16_11``, ...
(:math:`n = 2^\mu`, :math:`d_{\min} = 4`: still :math:`t = 1`, and it corrects one error
plus one erasure, or three erasures). komm's ``HammingCode`` (systematic form) and its
syndrome-table decoder; the digits-to-bits-to-symbols mapping is in
:mod:`hgchan.encoding.layers.binary_code`.

The older ``hamming74`` layer (:mod:`hgchan.encoding.layers.hamming74`, radix 2, codewords
in the positional form ``p1 p2 d1 p3 d2 d3 d4``) stays as it was: ``hamming7_4`` is the
same code with its bits in another order (systematic), so the two send different symbols.
"""

from __future__ import annotations

from typing import Any

from hgchan.encoding.layers.binary_code import BinaryCodeLayer
from hgchan.errors import InputError

__all__ = ["HammingCodeLayer", "hamming_parameters"]

MAX_MU = 8


def hamming_parameters(n: int, k: int) -> tuple[int, bool] | None:
    r"""``(mu, extended)`` of the Hamming code of length ``n`` and dimension ``k``, or
    ``None`` if there is none (:math:`2 \le \mu \le 8`).

    >>> hamming_parameters(7, 4), hamming_parameters(8, 4), hamming_parameters(7, 3)
    ((3, False), (3, True), None)
    """
    for mu in range(2, MAX_MU + 1):
        if (n, k) == (2 ** mu - 1, 2 ** mu - 1 - mu):
            return mu, False
        if (n, k) == (2 ** mu, 2 ** mu - 1 - mu):
            return mu, True
    return None


class HammingCodeLayer(BinaryCodeLayer):
    """A Hamming code of komm over any radix (module docstring)."""

    name = "hamming"
    parameters = r"(\d+_\d+)?"
    parameters_form = "[<n>_<k>]"
    default_arguments = "7_4"

    @classmethod
    def parse_arguments(cls, arguments: str) -> tuple[int, bool]:
        n, k = (int(x) for x in (arguments or cls.default_arguments).split("_"))
        found = hamming_parameters(n, k)
        if found is None:
            known = ", ".join(f"hamming{2**m - 1}_{2**m - 1 - m}" for m in range(2, 6))
            raise InputError("codec", f"{cls.name}{arguments}",
                             f"no Hamming code has length {n} and dimension {k}; "
                             f"n = 2^mu - 1, k = n - mu (or n = 2^mu for the extended "
                             f"code), 2 <= mu <= {MAX_MU}: {known}, ...")
        return found

    def configure(self, parsed: Any) -> None:
        self.mu, self.extended = parsed
        self.code_length = 2 ** self.mu - (0 if self.extended else 1)
        self.code_dimension = 2 ** self.mu - 1 - self.mu
        self.min_distance = 4 if self.extended else 3

    def make_code(self, n_bits: int) -> Any:
        import komm

        return komm.HammingCode(self.mu, extended=self.extended)
