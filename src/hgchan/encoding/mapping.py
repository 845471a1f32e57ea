r"""Symbol-mapping layers on top of the letter and byte codecs: Gray and differential.

A *layered codec* (:class:`LayeredCodec`) takes the digits an inner codec writes for one
character (``letters`` or ``bytes``) and transforms them into the channel symbols of that
character; decoding inverts the transform, then the inner codec decodes. The transform acts
on one character's group at a time, so :func:`hgchan.link.decode_text` (which decodes
characters one group at a time) works unchanged, and an error never spreads past its
character. Registered names are ``<inner>-<layer>`` (``letters-gray``, ``bytes-hamming74``,
...), used as ``codec = "..."`` in protocol files.

The layers here map symbols one to one (the code rate stays 1):

- **Gray** (:class:`GrayLetters`, :class:`GrayBytes`): digit ``d`` is sent on level
  ``g(d) = d XOR (d >> 1)`` (binary-reflected Gray code), so adjacent strain levels - the
  likely confusion of this channel, whose errors are a strain estimate landing one level off
  - differ in one bit. The radix must be a power of two. Gray changes the *bit* error rate,
  not the symbol error rate; :meth:`GrayCodec.symbol_labels` tells a sweep which bits each
  level carries.
- **Differential** (:class:`DifferentialLetters`, :class:`DifferentialBytes`): symbol
  :math:`s_k = (s_{k-1} + d_k) \bmod M` with :math:`s_{-1} = 0` at the start of each
  character, decoded as :math:`d_k = (s_k - s_{k-1}) \bmod M`. It makes the message
  insensitive to a cyclic relabelling of levels, which this channel does not have: one
  symbol error becomes two digit errors. It is offered because DESIGN §8 lists it and for
  comparison (``hgchan compare-protocols``), not as an improvement.

Coded layers that add redundancy (repetition, Hamming) are in :mod:`hgchan.encoding.block`.

Erasures: :meth:`LayeredCodec.decode` accepts ``-1`` (a window without a period); a
layer that cannot use the other symbols of the group decodes the character to the inner
codec's "unknown" value. :func:`hgchan.link.decode_text` turns a group with any erasure into
``?`` before the codec sees it; :func:`decode_groups` passes erasures to the codec.
"""

from __future__ import annotations

from typing import ClassVar, Sequence

import numpy as np

from hgchan.encoding.base import Codec
from hgchan.encoding.bytes_ import ByteCodec
from hgchan.encoding.letters import LetterCodec
from hgchan.errors import InputError

__all__ = ["DifferentialBytes", "DifferentialCodec", "DifferentialLetters", "GrayBytes",
           "GrayCodec", "GrayLetters", "LayeredCodec", "decode_groups", "gray", "gray_inverse"]

ERASURE = -1


def gray(d: np.ndarray | int) -> np.ndarray:
    """Binary-reflected Gray code of ``d``."""
    d = np.asarray(d, dtype=np.int64)
    return d ^ (d >> 1)


def gray_inverse(g: np.ndarray | int) -> np.ndarray:
    """Inverse of :func:`gray`: the prefix XOR of the bits."""
    g = np.asarray(g, dtype=np.int64)
    d = g.copy()
    shift = g >> 1
    while np.any(shift):
        d ^= shift
        shift >>= 1
    return d


class LayeredCodec(Codec):
    """An inner codec's digits per character, transformed into channel symbols.

    A subclass sets ``inner`` (the codec class whose digits it transforms) and implements
    :meth:`code_length`, :meth:`encode_groups` and :meth:`decode_groups`. ``values_per_char``
    is the inner codec's.

    Attributes:
        inner: the codec that turns text into digits.
        handles_erasures: whether :meth:`decode_groups` makes use of the other symbols of
            a group holding an erasure (``-1``).
    """

    inner: ClassVar[type[Codec]]
    handles_erasures: ClassVar[bool] = False

    def __init__(self, radix: int):
        super().__init__(radix)
        self._inner = self.inner(self.radix)
        self._check_radix()

    def _check_radix(self) -> None:
        """Raise :class:`InputError` if this layer does not work in :attr:`radix`."""

    @property
    def values_per_char(self) -> int:  # type: ignore[override]
        return self.inner.values_per_char

    @property
    def inner_digits(self) -> int:
        """Digits the inner codec writes per character."""
        return self._inner.digits_per_char

    @property
    def digits_per_char(self) -> int:
        return self.code_length(self.inner_digits)

    @property
    def rate(self) -> float:
        """Code rate: inner digits per channel symbol."""
        return self.inner_digits / self.digits_per_char

    # --- what a subclass provides -------------------------------------------------------

    def code_length(self, n: int) -> int:
        """Channel symbols per character for ``n`` inner digits (default: ``n``)."""
        return n

    def encode_groups(self, digits: np.ndarray) -> np.ndarray:
        """``(chars, inner_digits)`` digits -> ``(chars, digits_per_char)`` symbols."""
        raise NotImplementedError

    def decode_groups(self, symbols: np.ndarray) -> np.ndarray:
        """``(chars, digits_per_char)`` symbols (``-1`` = erased) -> ``(chars,
        inner_digits)`` digits; a digit that cannot be recovered is ``-1``."""
        raise NotImplementedError

    # --- Codec interface ----------------------------------------------------------------

    def text_to_values(self, text: str) -> Sequence[int]:
        return self._inner.text_to_values(text)

    def values_to_text(self, values: np.ndarray) -> str:
        return self._inner.values_to_text(values)

    def encode(self, text: str) -> np.ndarray:
        digits = self._inner.encode(text).reshape(-1, self.inner_digits)
        return np.asarray(self.encode_groups(digits), dtype=np.int64).reshape(-1)

    def decode(self, symbols: Sequence[int] | np.ndarray) -> str:
        """Symbols -> text. Accepts ``-1`` (erasure); a character whose digits cannot be
        recovered decodes as the inner codec's unknown character (``?``)."""
        arr = np.asarray(symbols).reshape(-1)
        if arr.size and arr.dtype.kind not in "iu":
            raise InputError("symbols", arr.tolist(), "must be integers")
        arr = arr.astype(np.int64)
        bad = np.flatnonzero((arr < ERASURE) | (arr >= self.radix))
        if bad.size:
            k = int(bad[0])
            raise InputError(f"symbols[{k}]", int(arr[k]),
                             f"must lie in [0, {self.radix}) for radix {self.radix} "
                             "(or -1, an erasure)")
        n = self.digits_per_char
        if arr.size % n:
            raise InputError("symbols", int(arr.size),
                             f"count must be a multiple of {n}, the symbols per character "
                             f"of the {self.name!r} codec in radix {self.radix}")
        digits = self.decode_groups(arr.reshape(-1, n))
        weights = self.radix ** np.arange(self.inner_digits - 1, -1, -1, dtype=np.int64)
        values = digits @ weights
        # an unrecoverable digit -> a value beyond the inner codec's range: its "unknown"
        values[np.any(digits < 0, axis=1)] = self.radix ** self.inner_digits
        return self._inner.values_to_text(values)


def decode_groups(codec: Codec, symbols: np.ndarray, unknown: str = "?") -> list[str]:
    """One decoded character (string) per group of ``codec.digits_per_char`` symbols.

    Unlike :func:`hgchan.link.decode_text`, a group holding an erasure is given to codecs
    that can use it (:attr:`LayeredCodec.handles_erasures`); for others it becomes
    ``unknown``. A trailing partial group is dropped.
    """
    n = codec.digits_per_char
    symbols = np.asarray(symbols, dtype=np.int64).reshape(-1)
    out = []
    for k in range(0, symbols.size - symbols.size % n, n):
        group = symbols[k:k + n]
        if np.any(group < 0) and not getattr(codec, "handles_erasures", False):
            out.append(unknown)
        else:
            out.append(codec.decode(group))
    return out


# --------------------------------------------------------------------------- Gray

class GrayCodec(LayeredCodec):
    """Binary-reflected Gray mapping of each digit (module docstring). Radix 2^k."""

    def _check_radix(self) -> None:
        if self.radix & (self.radix - 1):
            raise InputError("radix", self.radix,
                             f"the {self.name!r} codec needs a power of two (Gray mapping)")

    def symbol_labels(self) -> np.ndarray:
        """The digit (bits) carried by each level: ``labels[level] = gray_inverse(level)``."""
        return gray_inverse(np.arange(self.radix))

    def encode_groups(self, digits: np.ndarray) -> np.ndarray:
        return gray(digits)

    def decode_groups(self, symbols: np.ndarray) -> np.ndarray:
        return np.where(symbols < 0, ERASURE, gray_inverse(np.maximum(symbols, 0)))


class GrayLetters(GrayCodec):
    """Letters (space, A-Z) with each digit Gray-mapped."""

    name = "letters-gray"
    inner = LetterCodec


class GrayBytes(GrayCodec):
    """UTF-8 bytes with each digit Gray-mapped."""

    name = "bytes-gray"
    inner = ByteCodec


# --------------------------------------------------------------------------- differential

class DifferentialCodec(LayeredCodec):
    """Differential mapping within each character (module docstring)."""

    def encode_groups(self, digits: np.ndarray) -> np.ndarray:
        return np.cumsum(digits, axis=1) % self.radix

    def decode_groups(self, symbols: np.ndarray) -> np.ndarray:
        prev = np.concatenate([np.zeros((symbols.shape[0], 1), np.int64), symbols[:, :-1]],
                              axis=1)
        digits = (symbols - prev) % self.radix
        erased = (symbols < 0) | (prev < 0)
        return np.where(erased, ERASURE, digits)


class DifferentialLetters(DifferentialCodec):
    """Letters (space, A-Z), digits differentially mapped per character."""

    name = "letters-differential"
    inner = LetterCodec


class DifferentialBytes(DifferentialCodec):
    """UTF-8 bytes, digits differentially mapped per character."""

    name = "bytes-differential"
    inner = ByteCodec
