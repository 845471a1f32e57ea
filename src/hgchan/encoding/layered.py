"""Codec specs: a base codec plus a stack of layers, ``"letters+gray+repeat3"``.

:func:`get_codec` builds the codec a spec names: the base codec alone (``"letters"``), or
a :class:`LayeredCodec` that applies the layers (:mod:`hgchan.encoding.layers`) in the
written order on encoding and in reverse on decoding. Protocol files use the same spec
(``codec = "letters+gray"``).
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from hgchan.encoding.base import Codec, registered_codecs
from hgchan.encoding.layers import ERASURE, Layer, layer_class, layer_names, make_layer
from hgchan.encoding.layers.base import check_soft
from hgchan.errors import InputError

__all__ = ["LayeredCodec", "check_codec_spec", "decode_groups", "get_codec"]

SEPARATOR = "+"


def check_codec_spec(spec: Any) -> tuple[str, list[str]]:
    """``"letters+gray+repeat3"`` -> ``("letters", ["gray", "repeat3"])``, radix-free checks.

    Raises:
        InputError: (field ``codec``) not a string, an unknown base codec or an unknown
            layer; the message lists the known names.
    """
    if not isinstance(spec, str):
        raise InputError("codec", spec, "must be a string such as 'letters' or 'letters+gray'")
    base, *layers = spec.split(SEPARATOR)
    if base not in registered_codecs():
        hint = ""
        old = spec.replace("-", SEPARATOR)  # the names before layers composed: letters-gray
        if SEPARATOR not in spec and old != spec and _parses(old):
            hint = f" (layers are joined with {SEPARATOR!r}: {old!r})"
        raise InputError("codec", spec, "unknown codec; known: "
                         f"{', '.join(sorted(registered_codecs()))}{hint}")
    for i, layer in enumerate(layers):
        found = layer_class(layer)
        if found is None:
            raise InputError("codec", spec, f"unknown layer {layer!r} in codec; known layers: "
                             f"{', '.join(layer_names())}")
        if found[0].parameters is not None:
            found[0].parse_arguments(str(found[1]))
        if check_soft(layer, found[0]) and i < len(layers) - 1:
            raise InputError("codec", spec, f"only the last layer sees the strain estimates; "
                             f"{layer!r} is followed by {layers[i + 1]!r}")
    return base, layers


def _parses(spec: str) -> bool:
    base, *layers = spec.split(SEPARATOR)
    return base in registered_codecs() and all(layer_class(x) is not None for x in layers)


def get_codec(name: str, radix: int) -> Codec:
    """The codec a spec names (``"letters"``, ``"bytes+hamming74"``), built for ``radix``.

    Raises:
        InputError: unknown base codec or layer, a radix out of range, or a layer that does
            not work in that radix.
    """
    base, layers = check_codec_spec(name)
    codec = registered_codecs()[base](radix)
    return LayeredCodec(codec, layers) if layers else codec


class LayeredCodec(Codec):
    """A base codec's digits per character, transformed by a stack of layers.

    Attributes:
        name: the spec, ``base+layer+...``.
        inner: the base codec's class (what the text alphabet is).
        layers: the layers, in encoding order.
        handles_erasures: some layer fills erased symbols in (repetition, Hamming).
        soft: the last layer decodes from fractional levels (spec suffix ``:soft``).

    Args:
        base: the base codec, already built for its radix.
        layers: layer specs (``["gray", "repeat3"]``), in encoding order.
    """

    def __init__(self, base: Codec, layers: Sequence[str]):
        super().__init__(base.radix)
        self._inner = base
        self.inner = type(base)
        self.layers: list[Layer] = [make_layer(spec, self.radix) for spec in layers]
        self.name = SEPARATOR.join([base.name, *(layer.spec for layer in self.layers)])
        self.handles_erasures = any(layer.corrects_erasures for layer in self.layers)
        self.soft = bool(self.layers) and self.layers[-1].soft
        lengths = [base.digits_per_char]
        for layer in self.layers:
            lengths.append(layer.length(lengths[-1]))
        self._lengths = lengths

    def __repr__(self) -> str:
        return f"LayeredCodec({self.name!r}, radix={self.radix})"

    def __eq__(self, other: object) -> bool:
        return (isinstance(other, LayeredCodec) and other.name == self.name
                and other.radix == self.radix)

    def __hash__(self) -> int:
        return hash((LayeredCodec, self.name, self.radix))

    @property
    def values_per_char(self) -> int:  # type: ignore[override]
        return self._inner.values_per_char

    @property
    def inner_digits(self) -> int:
        """Digits the base codec writes per character."""
        return self._lengths[0]

    @property
    def digits_per_char(self) -> int:
        return self._lengths[-1]

    @property
    def rate(self) -> float:
        """Code rate: base digits per channel symbol."""
        return self.inner_digits / self.digits_per_char

    def symbol_labels(self) -> np.ndarray:
        """The base digit each channel level carries (``labels[level]``; Gray permutes)."""
        values = np.arange(self.radix, dtype=np.int64)
        for layer in reversed(self.layers):
            values = layer.labels(values)
        return values

    def text_to_values(self, text: str) -> Sequence[int]:
        return self._inner.text_to_values(text)

    def values_to_text(self, values: np.ndarray) -> str:
        return self._inner.values_to_text(values)

    def encode(self, text: str) -> np.ndarray:
        digits = self._inner.encode(text).reshape(-1, self.inner_digits)
        for layer in self.layers:
            digits = np.asarray(layer.encode(digits), dtype=np.int64)
        return digits.reshape(-1)

    def finish(self, text: str) -> str:
        return self._inner.finish(text)

    def carried(self, text: str) -> str:
        return self._inner.carried(text)

    def decode(self, symbols: Sequence[int] | np.ndarray,
               levels: Sequence[float] | np.ndarray | None = None, *, raw: bool = False
               ) -> str:
        """Symbols -> text. Accepts ``-1`` (erasure); a character whose digits cannot be
        recovered decodes as the base codec's unknown character (``?``). With
        :attr:`soft`, ``levels`` (the fractional level of each symbol,
        :func:`~hgchan.encoding.layers.fractional_levels`) go to the last layer's
        soft-decision decoder instead of ``symbols``; otherwise they are ignored."""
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
        digits = arr.reshape(-1, n)
        steps = list(zip(reversed(self.layers), reversed(self._lengths[:-1])))
        if self.soft and levels is not None:
            soft = np.asarray(levels, dtype=float).reshape(digits.shape)
            digits = np.asarray(steps[0][0].decode_soft(soft, steps[0][1]), dtype=np.int64)
            steps = steps[1:]
        for layer, n_in in steps:
            digits = np.asarray(layer.decode(digits, n_in), dtype=np.int64)
        weights = self.radix ** np.arange(self.inner_digits - 1, -1, -1, dtype=np.int64)
        values = np.maximum(digits, 0) @ weights
        # an unrecoverable digit -> a value beyond the base codec's range: its "unknown"
        values[np.any(digits < 0, axis=1)] = self.radix ** self.inner_digits
        text = self._inner.values_to_text(values)
        return text if raw else self._inner.finish(text)


def decode_groups(codec: Codec, symbols: np.ndarray, unknown: str = "?",
                  levels: np.ndarray | None = None, *, raw: bool = False) -> list[str]:
    """One decoded character (string) per group of ``codec.digits_per_char`` symbols.

    A group holding an erasure (``-1``) is given to codecs that can use it
    (:attr:`LayeredCodec.handles_erasures`); for others it becomes ``unknown``. A trailing
    partial group is dropped. ``levels``, one fractional level per symbol, reach a codec
    that decodes soft (:attr:`LayeredCodec.soft`) and are ignored by others. With ``raw``,
    the pieces are the codec's raw decodings: join them and pass the result to
    ``codec.finish`` (the bytes codec's characters span several groups).
    """
    n = codec.digits_per_char
    symbols = np.asarray(symbols, dtype=np.int64).reshape(-1)
    soft = getattr(codec, "soft", False) and levels is not None
    out = []
    for k in range(0, symbols.size - symbols.size % n, n):
        group = symbols[k:k + n]
        if np.any(group < 0) and not getattr(codec, "handles_erasures", False):
            out.append(unknown)
        elif soft:
            out.append(codec.decode(group, np.asarray(levels, dtype=float)[k:k + n],
                                    raw=raw))
        else:
            out.append(codec.decode(group, raw=raw))
    return out
