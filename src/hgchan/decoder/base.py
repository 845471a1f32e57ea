r"""The decoder seam: measured periods per window -> strain estimate :math:`\hat E` -> symbol.

A decoder gets the receiver's :class:`~hgchan.receiver.WindowPeriods` (one period
:math:`T_k` per window, ``nan`` where none was measured) and returns
:class:`DecodedSymbols`. Every decoder in hgchan decides by a reference period per level:

.. math::

    \hat d_k = \operatorname*{arg\,min}_d \; \bigl|\hat E(T_k) - E_d\bigr|
    \quad\text{or}\quad
    \hat d_k = \operatorname*{arg\,min}_d \; \bigl|\log T_k - \log T_d^{\mathrm{ref}}\bigr|,

and a window without a period decodes to :data:`ERASURE` (``-1``), never an exception.

Adding a decoder
----------------
One new file in this package (or anywhere that is imported before use), holding one
subclass with a ``name``; defining the class registers it, and :func:`make_decoder`,
``hgchan send --decoder``, sweeps and protocol comparisons then accept that name::

    # src/hgchan/decoder/nearest_period.py
    import numpy as np
    from hgchan.decoder.base import DecodedSymbols, Decoder

    class NearestPeriodDecoder(Decoder):
        '''Pick the level whose formula period is nearest in T.'''

        name = "nearest-period"

        def decode(self, periods, n_preamble=0):
            T = np.asarray(periods.periods, dtype=float)[n_preamble:]
            ref = ...                              # one reference period per level
            ...
            return DecodedSymbols(symbols, strain, T, ref)

Every module of this package is imported by ``import hgchan.decoder``, so the file needs no
edit elsewhere. Keep heavy imports (scipy, numba) inside methods. A decoder that learns from
the protocol's preamble sets ``needs_preamble = True``: the link then sends the preamble in
front of the message and passes its window count as ``n_preamble``. Subclasses without their
own ``name`` (intermediate bases) are not registered.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from hgchan.errors import InputError
from hgchan.registry import register

if TYPE_CHECKING:
    from hgchan.protocols import Protocol
    from hgchan.receiver import WindowPeriods
    from hgchan.scenes import Scene

__all__ = ["ERASURE", "DecodedSymbols", "Decoder", "check_decoder_name", "decoder_names",
           "make_decoder", "registered_decoders"]

#: the symbol of a window the decoder could not decide (no period measured)
ERASURE = -1

_REGISTRY: dict[str, type[Decoder]] = {}


@dataclass(frozen=True)
class DecodedSymbols:
    """What the decoder recovered, per message window (preamble excluded).

    Attributes:
        symbols: decoded symbol per window, ``-1`` where no period was measured.
        strain: the strain estimate :math:`\\hat E` per window (nan if none).
        periods: the measured period the decision used.
        reference_periods: the period each level is expected to give (formula or learned).
    """

    symbols: np.ndarray
    strain: np.ndarray
    periods: np.ndarray
    reference_periods: np.ndarray


class Decoder:
    """Base class: ``decode(window_periods, n_preamble)`` -> :class:`DecodedSymbols`.

    Attributes:
        name: registry key (``hgchan send --decoder NAME``).
        needs_preamble: whether the protocol's preamble must precede the message.
        scene, protocol: what the decoder was built for.
        levels: the protocol's strain levels :math:`E_d`, as an array.

    Args:
        scene: the scene (gel and coupling parameters) the periods come from.
        protocol: the protocol (levels, preamble) the symbols were sent with.
    """

    name: ClassVar[str] = ""
    needs_preamble: ClassVar[bool] = False

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        register(_REGISTRY, "decoder", cls)

    def __init__(self, scene: Scene, protocol: Protocol):
        self.scene = scene
        self.protocol = protocol
        self.levels = np.asarray(protocol.levels, dtype=float)

    def decode(self, periods: WindowPeriods, n_preamble: int = 0) -> DecodedSymbols:
        """Decide one symbol per message window (the first ``n_preamble`` are the preamble)."""
        raise NotImplementedError

    def preamble_symbols(self) -> list[int]:
        """The known symbols the link sends first when :attr:`needs_preamble` (default: the
        protocol's preamble)."""
        return list(self.protocol.preamble_symbols)

    def warnings(self, decoded: DecodedSymbols) -> list[str]:
        """Plain-language warnings about a decoding (default: none)."""
        return []

    def snap(self, strain: np.ndarray) -> np.ndarray:
        """Nearest protocol level to each strain estimate; ``nan`` -> :data:`ERASURE`."""
        strain = np.asarray(strain, dtype=float)
        out = np.full(strain.shape, ERASURE, dtype=int)
        ok = np.isfinite(strain)
        out[ok] = np.argmin(np.abs(strain[ok, None] - self.levels[None, :]), axis=1)
        return out


def registered_decoders() -> dict[str, type[Decoder]]:
    """All decoders by name (a copy of the registry)."""
    return dict(_REGISTRY)


def decoder_names() -> list[str]:
    """The registered decoder names, sorted: what the CLI offers and the sweeps accept."""
    return sorted(_REGISTRY)


def check_decoder_name(name: Any, field: str = "decoder") -> str:
    """``name`` if a decoder is registered under it, else :class:`InputError` on ``field``."""
    if not isinstance(name, str) or name not in _REGISTRY:
        raise InputError(field, name, f"unknown decoder; known: {', '.join(decoder_names())}")
    return name


def make_decoder(name: str, scene: Scene, protocol: Protocol, **options: Any) -> Decoder:
    """The decoder registered as ``name``, built for ``scene`` and ``protocol``.

    Raises:
        InputError: no decoder has that name (the message lists the known ones).
    """
    return _REGISTRY[check_decoder_name(name)](scene, protocol, **options)
