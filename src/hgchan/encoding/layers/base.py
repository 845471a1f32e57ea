r"""Codec layers: transforms of one character's digits, stacked on a base codec.

A base codec (``letters``, ``bytes``; :mod:`hgchan.encoding.base`) writes each character as
:math:`n_0` base-M digits. A *layer* maps one character's :math:`n_{i-1}` digits to
:math:`n_i = \mathrm{length}(n_{i-1})` symbols and back; a codec spec names the base codec
and the layers in the order they are applied when encoding, joined by ``+``::

    letters+gray            # letters, each digit Gray-mapped
    bytes+hamming74         # UTF-8 bytes as bits, Hamming(7,4)-coded (radix 2)
    letters+gray+repeat3    # Gray-mapped, then every symbol sent three times

so a character takes :math:`n_k` channel symbols, with

.. math::

    n_k = \mathrm{length}_k(\cdots \mathrm{length}_1(n_0)),\qquad
    \text{rate} = n_0 / n_k .

Layers act on one character's group at a time, so an error never spreads past its
character and :func:`hgchan.link.decode_text` decodes group by group.

Erasures: decoding receives ``-1`` for a window without a period (:data:`ERASURE`). Each
layer returns ``-1`` for a digit it cannot recover; a layer that uses the other symbols of
the group to fill erasures in sets ``corrects_erasures = True``. A character with an
unrecovered digit decodes to the base codec's unknown character (``?``).

Adding a layer
--------------
One new file in this package holding one subclass with a ``name``; defining the class
registers it, and codec specs (``codec = "letters+NAME"`` in protocol files) accept it::

    # src/hgchan/encoding/layers/invert.py
    import numpy as np
    from hgchan.encoding.layers.base import ERASURE, Layer

    class InvertLayer(Layer):
        '''Send digit d on level M - 1 - d.'''

        name = "invert"

        def encode(self, digits):
            return self.radix - 1 - digits

        def decode(self, symbols, n):
            return np.where(symbols < 0, ERASURE, self.radix - 1 - symbols)

A layer that takes a count (``repeat3``, ``repeat5``) sets ``counted = True``; its spec is
the name followed by the count. A layer with other parameters (``bch15_7``, ``conv5``) sets
``parameters`` to a regular expression of what follows the name (it may match the empty
string: ``bch`` alone is the default code) and :meth:`Layer.parse_arguments` to check them
(an :class:`InputError` on ``codec`` naming the bad value); the parsed arguments reach
``__init__`` as ``arguments``. Every module of this package is imported by
``import hgchan.encoding``.
"""

from __future__ import annotations

import re
from typing import Any, ClassVar

import numpy as np

from hgchan.errors import InputError
from hgchan.registry import LOWER_NAME, register

__all__ = ["ERASURE", "Layer", "layer_class", "layer_names", "make_layer",
           "registered_layers"]

#: a symbol or digit that was not received or could not be recovered
ERASURE = -1

_REGISTRY: dict[str, type[Layer]] = {}
_COUNTED = re.compile(r"(?P<name>.*?)(?P<count>\d+)")


class Layer:
    """One transform of a character's digits (module docstring).

    Attributes:
        name: registry key, as written in a codec spec.
        counted: the spec is ``name`` followed by a positive integer count (``repeat3``).
        parameters: regular expression of the parameters written after ``name``
            (``bch15_7``: ``15_7``), or ``None``; ``parameters_form`` says how
            :func:`layer_names` shows them (``"[<n>_<k>]"``).
        corrects_erasures: :meth:`decode` fills erased symbols in from the rest of the group.
        erasure_spread: the most digits one erased symbol erases in :meth:`decode`'s output
            (2 for ``differential``; 1 for the others).
        radix: M, the number of symbol values.
        count: the count of a counted layer, else ``None``.

    Args:
        radix: M, from 2 to 36 (checked by the codec).
        count: the count of a counted layer.
    """

    name: ClassVar[str] = ""
    counted: ClassVar[bool] = False
    parameters: ClassVar[str | None] = None
    parameters_form: ClassVar[str] = ""
    corrects_erasures: ClassVar[bool] = False
    erasure_spread: ClassVar[int] = 1

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        register(_REGISTRY, "layer", cls, pattern=LOWER_NAME,
                 rule="lower-case letters, digits and '-', starting with a letter")

    def __init__(self, radix: int, count: int | None = None, arguments: str = ""):
        self.radix = int(radix)
        self.count = count
        self.arguments = arguments
        self.check_radix()

    @property
    def spec(self) -> str:
        """How this layer is written in a codec spec (``gray``, ``repeat3``, ``bch15_7``)."""
        if self.counted:
            return f"{self.name}{self.count}"
        return self.name + self.arguments

    @classmethod
    def parse_arguments(cls, arguments: str) -> Any:
        """Check the parameters of a layer with ``parameters`` (what follows the name,
        already matching that pattern); raise :class:`InputError` on ``codec`` naming the
        value if they name no valid layer. Default: any match is valid."""
        return arguments

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.spec!r}, radix={self.radix})"

    # --- what a subclass provides -------------------------------------------------------

    def check_radix(self) -> None:
        """Raise :class:`InputError` (field ``radix``) if the layer cannot work in
        :attr:`radix` (default: any radix)."""

    def erasures_corrected(self) -> int:
        """The longest run of consecutive erased symbols in one character that
        :meth:`decode` always fills in (default 0)."""
        return 0

    def length(self, n: int) -> int:
        """Symbols out per character for ``n`` digits in (default: ``n``, rate 1)."""
        return n

    def encode(self, digits: np.ndarray) -> np.ndarray:
        """``(chars, n)`` digits in ``[0, radix)`` -> ``(chars, length(n))`` symbols."""
        raise NotImplementedError

    def decode(self, symbols: np.ndarray, n: int) -> np.ndarray:
        """``(chars, length(n))`` symbols (``-1`` erased) -> ``(chars, n)`` digits, ``-1``
        where a digit cannot be recovered."""
        raise NotImplementedError

    def labels(self, values: np.ndarray) -> np.ndarray:
        """The digit a channel symbol carries, for a layer that maps symbols one to one
        (Gray); default: the symbol itself. Used for bit error rates."""
        return values


def registered_layers() -> dict[str, type[Layer]]:
    """All layers by name (a copy of the registry)."""
    return dict(_REGISTRY)


def layer_names() -> list[str]:
    """Layer names as written in a spec, sorted (a counted layer as ``name<n>``)."""
    return sorted(f"{n}<n>" if cls.counted else n + cls.parameters_form
                  for n, cls in _REGISTRY.items())


def layer_class(spec: Any) -> tuple[type[Layer], int | str | None] | None:
    """The layer class and count (or parameter text) a spec names (``"repeat3"`` ->
    (RepeatLayer, 3), ``"bch15_7"`` -> (BCHLayer, "15_7")), or ``None`` if no layer has
    that spec. Parameters are matched here, not checked (:meth:`Layer.parse_arguments`)."""
    if not isinstance(spec, str):
        return None
    cls = _REGISTRY.get(spec)
    if cls is not None and not cls.counted and cls.parameters is None:
        return cls, None
    for name, cls in _REGISTRY.items():
        if (cls.parameters is not None and spec.startswith(name)
                and re.fullmatch(cls.parameters, spec[len(name):])):
            return cls, spec[len(name):]
    match = _COUNTED.fullmatch(spec)
    if match is None:
        return None
    cls = _REGISTRY.get(match["name"])
    count = int(match["count"])
    if cls is None or not cls.counted or count < 1 or str(count) != match["count"]:
        return None
    return cls, count


def make_layer(spec: str, radix: int) -> Layer:
    """The layer a spec names, built for ``radix``.

    Raises:
        InputError: no layer has that spec, or the layer does not work in ``radix``.
    """
    found = layer_class(spec)
    if found is None:
        raise InputError("layer", spec, f"unknown codec layer; known: {', '.join(layer_names())}")
    cls, count = found
    if cls.parameters is not None:
        return cls(radix, arguments=str(count))
    return cls(radix, count) if cls.counted else cls(radix)
