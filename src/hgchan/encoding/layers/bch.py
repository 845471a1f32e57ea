r"""The ``bch<n>_<k>`` layer: a binary primitive narrow-sense BCH code from komm, any radix.

``bch15_7`` (the default, ``bch`` alone), ``bch15_5``, ``bch31_21``, ``bch63_45``, ...:
length :math:`n = 2^\mu - 1` (:math:`3 \le \mu \le 6`), generator polynomial the least
common multiple of the minimal polynomials of :math:`\alpha, \alpha^2, \ldots,
\alpha^{\delta-1}` for a primitive :math:`\alpha \in \mathrm{GF}(2^\mu)` and a Bose
distance :math:`\delta`. Its dimension is :math:`k = n - |Z|` with :math:`Z` the zeros,

.. math::

    Z = \{ i\,2^j \bmod n : 1 \le i < \delta,\ 0 \le j < \mu \},

and :math:`\delta` is a Bose distance when :math:`\delta \notin Z`
(:func:`bch_dimensions`, computed here without komm to check the spec). The code corrects

.. math::

    t = \lfloor (d_{\min} - 1)/2 \rfloor \ge \lfloor (\delta - 1)/2 \rfloor

errors per block; the layer promises :math:`t = \lfloor (\delta - 1)/2 \rfloor` (the
designed distance; for the codes of length 15 and 31 :math:`d_{\min} = \delta`). komm's
``BCHCode`` and its Berlekamp decoder (a bounded-distance decoder: beyond :math:`t` it
usually finds no codeword, and the character decodes as ``?``); the
digits-to-bits-to-symbols mapping is in :mod:`hgchan.encoding.layers.binary_code`.
"""

from __future__ import annotations

from typing import Any

from hgchan.encoding.layers.binary_code import BinaryCodeLayer
from hgchan.errors import InputError

__all__ = ["BCHLayer", "bch_dimensions"]

MU_RANGE = range(3, 7)


def bch_dimensions(mu: int) -> dict[int, int]:
    """``{k: delta}``: each dimension of a binary BCH code of length ``2**mu - 1`` and the
    largest Bose distance giving it (module docstring).

    >>> bch_dimensions(4)
    {11: 3, 7: 5, 5: 7, 1: 15}
    """
    n = 2 ** mu - 1
    out: dict[int, int] = {}
    for delta in range(3, n + 1, 2):       # narrow-sense binary: the odd Bose distances
        zeros = {i * 2 ** j % n for i in range(1, delta) for j in range(mu)}
        if delta not in zeros:
            out[n - len(zeros)] = delta
    return out


class BCHLayer(BinaryCodeLayer):
    """A binary BCH code of komm over any radix (module docstring)."""

    name = "bch"
    parameters = r"(\d+_\d+)?"
    parameters_form = "[<n>_<k>]"
    default_arguments = "15_7"

    @classmethod
    def parse_arguments(cls, arguments: str) -> tuple[int, int, int]:
        spec = f"{cls.name}{arguments}"
        n, k = (int(x) for x in (arguments or cls.default_arguments).split("_"))
        lengths = {2 ** mu - 1: mu for mu in MU_RANGE}
        if n not in lengths:
            raise InputError("codec", spec, f"BCH length must be one of "
                             f"{', '.join(map(str, lengths))} (2^mu - 1, 3 <= mu <= 6)")
        dims = bch_dimensions(lengths[n])
        dims.pop(1, None)                  # the repetition code: use repeat<n>
        if k not in dims:
            raise InputError("codec", spec, f"no binary BCH code of length {n} has "
                             f"dimension {k}; known: "
                             f"{', '.join(f'bch{n}_{d}' for d in dims)}")
        return lengths[n], n, dims[k]

    def configure(self, parsed: Any) -> None:
        self.mu, n, self.delta = parsed
        self.code_length = n
        self.code_dimension = next(k for k, d in bch_dimensions(self.mu).items()
                                   if d == self.delta)
        self.min_distance = self.delta

    def make_code(self, n_bits: int) -> Any:
        import komm

        return komm.BCHCode(self.mu, self.delta)

    def make_decoder(self, code: Any) -> Any:
        import komm

        return komm.BerlekampDecoder(code)
