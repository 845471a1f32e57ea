"""The codec base class and the registry of codecs by name.

A codec turns text into a sequence of *symbols*, integers in ``[0, radix)``, and back. Every
codec in hgchan works the same way: it maps each character (or byte) of the text to a *value*
in ``[0, values_per_char)`` and writes each value as a fixed number of base-``radix`` digits,
most significant first. The base class does the digit packing and all the checks; a subclass
only says how characters become values and back.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import ClassVar, Sequence

import numpy as np

from hgchan.errors import InputError
from hgchan.registry import register

MIN_RADIX = 2
MAX_RADIX = 36

_REGISTRY: dict[str, type[Codec]] = {}


def digits_needed(radix: int, n_values: int) -> int:
    """Smallest ``n`` with ``radix**n >= n_values`` (exact integer arithmetic)."""
    n, capacity = 1, radix
    while capacity < n_values:
        n += 1
        capacity *= radix
    return n


class Codec(ABC):
    """Text <-> symbols in ``[0, radix)``, one fixed-width group of digits per character.

    Adding a base codec is one subclass with a ``name``; defining the class registers it,
    and :func:`~hgchan.encoding.get_codec` and protocol files then accept that name, alone
    or under layers (``"vowels+repeat3"``, :mod:`hgchan.encoding.layers`)::

        class VowelCodec(Codec):
            name = "vowels"
            values_per_char = 6          # space + A E I O U

            def text_to_values(self, text):
                ...                      # list of ints in [0, 6); raise InputError if needed

            def values_to_text(self, values):
                ...                      # the inverse; values are in [0, radix**digits)

    Subclasses without their own ``name`` (intermediate base classes) are not registered.

    Attributes:
        name: registry key, used in protocol files (``codec = "letters"``).
        values_per_char: how many distinct values one character can take; it fixes
            :attr:`digits_per_char` for a given radix.

    Args:
        radix: M, the number of symbol values, from 2 to 36.
    """

    name: ClassVar[str]
    values_per_char: ClassVar[int]

    def __init_subclass__(cls, **kwargs) -> None:
        super().__init_subclass__(**kwargs)
        register(_REGISTRY, "codec", cls)

    def __init__(self, radix: int):
        if isinstance(radix, bool) or not isinstance(radix, (int, np.integer)):
            raise InputError("radix", radix, "must be an integer")
        if not MIN_RADIX <= radix <= MAX_RADIX:
            raise InputError("radix", radix, f"must lie in [{MIN_RADIX}, {MAX_RADIX}]")
        self.radix = int(radix)

    def __repr__(self) -> str:
        return f"{type(self).__name__}(radix={self.radix})"

    def __eq__(self, other: object) -> bool:
        return type(other) is type(self) and other.radix == self.radix  # type: ignore[attr-defined]

    def __hash__(self) -> int:
        return hash((type(self), self.radix))

    @property
    def digits_per_char(self) -> int:
        """Symbols per character: smallest ``n`` with ``radix**n >= values_per_char``."""
        return digits_needed(self.radix, self.values_per_char)

    # --- what a subclass provides -------------------------------------------------------

    @abstractmethod
    def text_to_values(self, text: str) -> Sequence[int]:
        """One value in ``[0, values_per_char)`` per unit of text; ``text`` is non-empty."""

    @abstractmethod
    def values_to_text(self, values: np.ndarray) -> str:
        """Inverse of :meth:`text_to_values`; values lie in ``[0, radix**digits_per_char)``."""

    # --- shared machinery ---------------------------------------------------------------

    def encode(self, text: str) -> np.ndarray:
        """Text -> int64 symbols in ``[0, radix)``, ``digits_per_char`` per unit of text.

        Raises:
            InputError: ``text`` is not a string, is empty, or holds something this codec
                cannot carry.
        """
        if not isinstance(text, str):
            raise InputError("text", text, "must be a string")
        if not text:
            raise InputError("text", text, "is empty")
        values = np.asarray(self.text_to_values(text), dtype=np.int64)
        n = self.digits_per_char
        weights = self.radix ** np.arange(n - 1, -1, -1, dtype=np.int64)
        return ((values[:, None] // weights[None, :]) % self.radix).reshape(-1)

    def carried(self, text: str) -> str:
        """The text this codec carries for ``text``: what an ideal channel returns (the
        identity; the letters codec carries upper case)."""
        return text

    def finish(self, text: str) -> str:
        """The text of the joined per-character decodings (:meth:`decode` with ``raw``);
        the identity, except for a codec whose characters span several groups (the bytes
        codec: UTF-8 is decoded as one stream)."""
        return text

    def decode(self, symbols: Sequence[int] | np.ndarray, *, raw: bool = False) -> str:
        """Symbols -> text; the inverse of :meth:`encode`. With ``raw``, before
        :meth:`finish` (to decode a message group by group and join the pieces).

        Raises:
            InputError: a symbol is not an integer in ``[0, radix)``, or the number of
                symbols is not a multiple of :attr:`digits_per_char`.
        """
        arr = np.asarray(symbols).reshape(-1)
        if arr.size and arr.dtype.kind not in "iu":
            if arr.dtype.kind == "b" or arr.dtype.kind not in "f":
                raise InputError("symbols", arr.tolist(), "must be integers")
            frac = np.flatnonzero(~np.isfinite(arr) | (arr != np.round(arr)))
            if frac.size:
                k = int(frac[0])
                raise InputError(f"symbols[{k}]", arr[k].item(), "must be an integer")
        arr = arr.astype(np.int64)
        bad = np.flatnonzero((arr < 0) | (arr >= self.radix))
        if bad.size:
            k = int(bad[0])
            raise InputError(f"symbols[{k}]", int(arr[k]),
                             f"must lie in [0, {self.radix}) for radix {self.radix}")
        n = self.digits_per_char
        if arr.size % n:
            raise InputError("symbols", int(arr.size),
                             f"count must be a multiple of {n}, the digits per character "
                             f"of the {self.name!r} codec in radix {self.radix}")
        weights = self.radix ** np.arange(n - 1, -1, -1, dtype=np.int64)
        values = arr.reshape(-1, n) @ weights
        text = self.values_to_text(values)
        return text if raw else self.finish(text)


def registered_codecs() -> dict[str, type[Codec]]:
    """All codecs by name (a copy of the registry)."""
    return dict(_REGISTRY)
