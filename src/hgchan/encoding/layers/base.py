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

Soft decisions
--------------
A layer that can decode from the receiver's per-window strain estimates (not only from
decided symbols) sets ``soft_input = True`` and provides :meth:`Layer.decode_soft`. The
suffix ``:soft`` on its spec (``letters+conv:soft``, ``bytes+hamming:soft``) selects that
decoder; it is allowed on the last layer only, the one that sees the channel symbols. The
soft input is the *fractional level* of each window,

.. math::

    x_k = j + \frac{\hat E_k - E_j}{E_{j+1} - E_j}
    \quad\text{for } E_j \le \hat E_k \le E_{j+1},

clamped to :math:`[0, M-1]` and ``nan`` for an erased window (:func:`fractional_levels`),
so :math:`\lfloor x_k + 1/2 \rfloor` is the nearest-level decision of the decoder and the
layer never needs the protocol's strain levels.
"""

from __future__ import annotations

import re
from typing import Any, ClassVar

import numpy as np

from hgchan.errors import InputError
from hgchan.registry import LOWER_NAME, register

__all__ = ["ERASURE", "SOFT_SUFFIX", "Layer", "fractional_levels", "layer_class",
           "layer_names", "make_layer", "registered_layers", "split_soft"]

#: a symbol or digit that was not received or could not be recovered
ERASURE = -1
#: written after a layer's spec to decode it from the strain estimates (``conv:soft``)
SOFT_SUFFIX = ":soft"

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
        soft_input: the layer has :meth:`decode_soft` (spec suffix ``:soft``).
        soft: this instance decodes from fractional levels (its spec ended in ``:soft``).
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
    soft_input: ClassVar[bool] = False
    soft: bool = False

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
        suffix = SOFT_SUFFIX if self.soft else ""
        if self.counted:
            return f"{self.name}{self.count}{suffix}"
        return self.name + self.arguments + suffix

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

    def check_soft(self) -> None:
        """Raise :class:`InputError` (field ``codec``) if this instance of a
        :attr:`soft_input` layer cannot decode soft (default: it can)."""

    def decode_soft(self, levels: np.ndarray, n: int) -> np.ndarray:
        """``(chars, length(n))`` fractional levels (module docstring, *Soft decisions*;
        ``nan`` erased) -> ``(chars, n)`` digits, ``-1`` where a digit cannot be recovered.
        Only for a layer with :attr:`soft_input`."""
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


def fractional_levels(strain: Any, levels: Any) -> np.ndarray:
    """The fractional level of each strain estimate (module docstring, *Soft
    decisions*): piecewise linear between the increasing ``levels``, clamped to
    ``[0, M-1]``; ``nan`` stays ``nan`` (an erasure).

    >>> fractional_levels([0.0, 0.1, 0.3, 0.9, float("nan")], [0.0, 0.2, 0.4]).tolist()
    [0.0, 0.5, 1.5, 2.0, nan]
    """
    strain = np.asarray(strain, dtype=float)
    levels = np.asarray(levels, dtype=float)
    out = np.full(strain.shape, np.nan)
    ok = np.isfinite(strain)
    out[ok] = np.interp(strain[ok], levels, np.arange(levels.size, dtype=float))
    return out


def split_soft(spec: str) -> tuple[str, bool]:
    """``"conv5:soft"`` -> ``("conv5", True)``; a spec without the suffix -> ``(spec, False)``.

    >>> split_soft("conv5:soft"), split_soft("gray")
    (('conv5', True), ('gray', False))
    """
    if spec.endswith(SOFT_SUFFIX):
        return spec[:-len(SOFT_SUFFIX)], True
    return spec, False


def layer_class(spec: Any) -> tuple[type[Layer], int | str | None] | None:
    """The layer class and count (or parameter text) a spec names (``"repeat3"`` ->
    (RepeatLayer, 3), ``"bch15_7"`` -> (BCHLayer, "15_7")), or ``None`` if no layer has
    that spec (a ``:soft`` suffix is ignored here: :func:`make_layer` checks it).
    Parameters are matched here, not checked (:meth:`Layer.parse_arguments`)."""
    if not isinstance(spec, str):
        return None
    spec = split_soft(spec)[0]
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
        InputError: no layer has that spec, the layer does not work in ``radix``, or the
            spec asks ``:soft`` of a layer without a soft-decision decoder.
    """
    found = layer_class(spec)
    if found is None:
        raise InputError("layer", spec, f"unknown codec layer; known: {', '.join(layer_names())}")
    cls, count = found
    soft = check_soft(spec, cls)
    if cls.parameters is not None:
        layer = cls(radix, arguments=str(count))
    else:
        layer = cls(radix, count) if cls.counted else cls(radix)
    if soft:
        layer.soft = True
        layer.check_soft()
    return layer


def check_soft(spec: str, cls: type[Layer]) -> bool:
    """Whether ``spec`` asks for soft decoding; :class:`InputError` (field ``codec``) if it
    does of a layer without :attr:`Layer.soft_input`."""
    soft = split_soft(spec)[1]
    if soft and not cls.soft_input:
        known = sorted(n for n, c in _REGISTRY.items() if c.soft_input)
        raise InputError("codec", spec, f"layer {cls.name!r} has no soft-decision decoder; "
                         f"':soft' works on {', '.join(known)}")
    return soft
