r"""The decoder seam: measured periods per window -> strain estimate :math:`\hat E` -> symbol.

A decoder gets the receiver's :class:`~hgchan.receiver.WindowPeriods` (one period
:math:`T_k` per window, ``nan`` where none was measured) and returns
:class:`DecodedSymbols`. Every decoder in hgchan decides by a reference period per level:

.. math::

    \hat d_k = \operatorname*{arg\,min}_d \; \bigl|\hat E(T_k) - E_d\bigr|
    \quad\text{or}\quad
    \hat d_k = \operatorname*{arg\,min}_d \; \bigl|\log T_k - \log T_d^{\mathrm{ref}}\bigr|,

and a window without a period decodes to :data:`ERASURE` (``-1``), never an exception.

How sure each decision is
-------------------------
Every decision carries a confidence :math:`c_k \in [0, 1]` (:attr:`DecodedSymbols.confidence`):
0 for a tie or an erasure, 1 for a certain decision. A decoder with a likelihood (the
``template`` and ``viterbi`` decoders) gives the posterior margin,

.. math::

    c_k = P(\hat d_k \mid \text{record}) - \max_{d \ne \hat d_k} P(d \mid \text{record}),

and a decoder that snaps an estimate :math:`x_k` (strain or log period) to the nearest of
its reference values :math:`x_d` gives the geometric margin

.. math::

    c_k = 1 - \frac{|x_k - x_{\hat d_k}|}{h_{\hat d_k}},

with :math:`h_d` half the distance from :math:`x_d` to the neighbour on the side of
:math:`x_k`, or beyond the outermost level to the one inside (:func:`nearest_margin`): an
estimate far outside every level is implausible, not sure (at dtau 60 with 10 % noise a
false crossing gave crossing-times/formula periods of 3-5 tau, read as the highest level
with margin 1 when the outside counted as certain: 38 of its 40 unflagged errors). The link
marks a window ``"uncertain"`` when :math:`c_k` is below the protocol's ``uncertain_below``.
A decoder that sets no confidence gets the geometric margin of its strain estimate.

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
           "make_decoder", "nearest_margin", "posterior_margin", "registered_decoders"]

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
        confidence: the decision's margin per window, in [0, 1] (module docstring); 0 for
            an erasure. ``None``: the decoder gives none (:meth:`Decoder.confidences`
            then uses the geometric margin of ``strain``).
    """

    symbols: np.ndarray
    strain: np.ndarray
    periods: np.ndarray
    reference_periods: np.ndarray
    confidence: np.ndarray | None = None


class Decoder:
    """Base class: ``decode(window_periods, n_preamble)`` -> :class:`DecodedSymbols`.

    Attributes:
        name: registry key (``hgchan send --decoder NAME``).
        needs_preamble: whether the protocol's preamble must precede the message.
        decides_from_events: whether it decides from the receiver's events, not from the
            window period (:func:`hgchan.link.decision_status`).
        scene, protocol: what the decoder was built for.
        levels: the protocol's strain levels :math:`E_d`, as an array.
        contract_atol: the strain error the decoder states for itself on exact periods
            (tests/decoder/test_contract.py holds every registered decoder to it); a
            table decoder states a coarser one in its own file.

    Args:
        scene: the scene (gel and coupling parameters) the periods come from.
        protocol: the protocol (levels, preamble) the symbols were sent with.
    """

    name: ClassVar[str] = ""
    needs_preamble: ClassVar[bool] = False
    contract_atol: ClassVar[float] = 1e-6
    decides_from_events: ClassVar[bool] = False
    """Whether the decisions come from the receiver's events (crossings) rather than its
    window period: the receiver's window status then does not flag the decision."""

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

    def tail_symbols(self) -> list[int]:
        """Known symbols the link sends after the message (default: none). A decoder
        with a tail accepts ``decode(periods, n_preamble, n_tail)`` and returns the
        message windows only (the ``viterbi`` decoder's termination slot)."""
        return []

    def warnings(self, decoded: DecodedSymbols) -> list[str]:
        """Plain-language warnings about a decoding (default: none)."""
        return []

    def confidences(self, decoded: DecodedSymbols) -> np.ndarray:
        """The confidence of each decision: the decoder's own, else the geometric margin
        of the strain estimate against the levels (0 for an erasure). 0 for every
        decision where two levels' reference periods lie within :data:`LEVEL_SEPARATION`
        of each other in log T (:func:`level_separation`): the receiver cannot tell them
        apart (a gel beyond a weak link keeps its own period whatever the sender plays,
        and its preamble teaches it levels that nearly coincide), so no margin between
        them means anything."""
        if decoded.confidence is not None:
            conf = np.asarray(decoded.confidence, dtype=float)
        else:
            conf = nearest_margin(decoded.strain, self.levels)
        if level_separation(decoded.reference_periods) < LEVEL_SEPARATION:
            return np.zeros(np.shape(decoded.symbols))
        return np.where(np.asarray(decoded.symbols) >= 0, np.nan_to_num(conf), 0.0)

    def snap(self, strain: np.ndarray) -> np.ndarray:
        """Nearest protocol level to each strain estimate; ``nan`` -> :data:`ERASURE`."""
        strain = np.asarray(strain, dtype=float)
        out = np.full(strain.shape, ERASURE, dtype=int)
        ok = np.isfinite(strain)
        out[ok] = np.argmin(np.abs(strain[ok, None] - self.levels[None, :]), axis=1)
        return out


#: two levels whose reference periods are closer than this in log T are one level to the
#: receiver: a receiver's period jitter at the paper's coupling is below 1e-3 of log T,
#: and the paper's ternary levels are more than 0.1 apart (docs/networks.md §3)
LEVEL_SEPARATION = 0.01


def level_separation(periods: Any) -> float:
    """The smallest gap in log T between two of the finite ``periods`` (nan with fewer
    than two).

    >>> round(level_separation([46.17, 45.79, float("nan"), 45.94]), 5)
    0.00327
    >>> level_separation([50.0])
    nan
    """
    v = np.asarray(periods, dtype=float).reshape(-1)
    v = np.sort(v[np.isfinite(v) & (v > 0)])
    if v.size < 2:
        return float("nan")
    return float(np.min(np.diff(np.log(v))))


def nearest_margin(x: Any, ref: Any) -> np.ndarray:
    """Geometric margin (module docstring) of each value ``x`` snapped to the nearest of
    the reference values ``ref`` (any order): 1 at a reference value, 0 half-way between
    two and as far outside the outermost one; 0 where ``x`` is nan.

    >>> x = [0.0, 0.05, 0.1, 0.45, 0.7, float("nan")]
    >>> nearest_margin(x, [0.0, 0.2, 0.4]).round(12).tolist()
    [1.0, 0.5, 0.0, 0.5, 0.0, 0.0]
    """
    x = np.asarray(x, dtype=float)
    ref = np.sort(np.asarray(ref, dtype=float)[np.isfinite(ref)])
    out = np.zeros(x.shape)
    ok = np.isfinite(x)
    if ref.size < 2 or not ok.any():
        out[ok] = 1.0 if ref.size == 1 else 0.0
        return out
    v = x[ok]
    d = np.argmin(np.abs(v[:, None] - ref[None, :]), axis=1)
    side = np.where(v >= ref[d], 1, -1)
    nb = d + side
    nb = np.where((nb >= 0) & (nb < ref.size), nb, d - side)  # outside: the inner one
    half = 0.5 * np.abs(ref[nb] - ref[d])
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):  # subnormal gaps
        m = 1.0 - np.abs(v - ref[d]) / half
    out[ok] = np.clip(m, 0.0, 1.0)
    return out


def posterior_margin(log_p: Any, decided: Any) -> np.ndarray:
    """Posterior margin (module docstring) of the ``decided`` symbol per row of the
    unnormalised log-posteriors ``log_p[k, d]``: its probability less the best other
    one's, clipped at 0; 0 where ``decided`` is an erasure.

    >>> posterior_margin(np.log([[0.7, 0.2, 0.1], [0.4, 0.4, 0.2]]), [0, 1]).round(6).tolist()
    [0.5, 0.0]
    """
    lp = np.asarray(log_p, dtype=float)
    decided = np.asarray(decided, dtype=int)
    out = np.zeros(decided.shape)
    if lp.size == 0:
        return out
    lp = lp - lp.max(axis=1, keepdims=True)
    p = np.exp(lp)
    p /= p.sum(axis=1, keepdims=True)
    ok = decided >= 0
    k = np.flatnonzero(ok)
    mine = p[k, decided[ok]]
    rest = p[k].copy()
    rest[np.arange(k.size), decided[ok]] = -np.inf
    out[ok] = np.clip(mine - rest.max(axis=1), 0.0, 1.0)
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
