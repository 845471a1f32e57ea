r"""Binary channel codes from komm as codec layers over any radix (the shared machinery).

The layers ``hamming``, ``bch``, ``golay`` and ``conv`` (one file each) code a character's
digits with a binary code of :mod:`komm` (imported on first use, never by
``import hgchan``). One character goes through three steps, undone in reverse on decoding:

1. **digits -> bits.** The :math:`n` base-M digits :math:`d_i` of a character are the
   integer :math:`v = \sum_i d_i M^{n-1-i} < M^n`, written as
   :math:`b = \lceil \log_2 M^n \rceil` bits (most significant first; :math:`b = 5` for a
   letter in radix 3, 8 for a byte in radix 2).
2. **bits -> codewords.** The bits, padded with zeros to a multiple of the code's
   dimension :math:`k`, are cut into :math:`B = \lceil b/k \rceil` blocks and each block is
   encoded, :math:`c = u G \bmod 2`, into :math:`N` bits (a convolutional code is
   terminated per character, so it is one block of :math:`k = b` information bits).
3. **bits -> symbols.** With :math:`m = \lfloor \log_2 M \rfloor` bits per symbol, the
   :math:`BN` coded bits (zero-padded to a multiple of :math:`m`) go :math:`m` at a time
   onto :math:`2^m` of the :math:`M` levels, spread over the range,

   .. math::

       \ell_j = \left\lfloor \frac{j (M-1)}{2^m - 1} + \tfrac12 \right\rfloor,
       \qquad j = 0 \ldots 2^m - 1,

   level :math:`\ell_j` carrying the bits of the Gray code :math:`g(j)`, so the likely
   error of this channel (a strain estimate one level off) flips one bit. A power-of-two
   radix uses every level; radix 3 sends one bit per symbol on levels 0 and 2. A received
   level between two used ones that is equally far from both (level 1 in radix 3) keeps the
   bits the two agree on and erases the others: an off-by-one error there becomes an
   erasure, not a wrong bit.

The character takes :math:`\lceil BN/m \rceil` symbols; rate
:math:`n / \lceil BN/m \rceil`.

Decoding with erasures (errors-and-erasures decoding of a binary code). A received bit is
0, 1 or erased (``-1``: a window without a period, or an ambiguous level). The hard
decoder (komm's syndrome table or Berlekamp) runs twice, with every erased bit set to 0 and
with every erased bit set to 1; of the two results that are codewords the one nearer the
received word on the non-erased positions wins, at distance :math:`D`; it is accepted only
inside the guaranteed region :math:`2D + f < d_{\min}` (bounded-distance decoding). If :math:`2e + f < d_{\min}` for
:math:`e` errors and :math:`f` erasures in a block, one of the two fillings has at most
:math:`e + f/2 \le t = \lfloor (d_{\min}-1)/2 \rfloor` errors and decodes correctly, and
every other codeword is farther, so the accepted answer is the sent codeword (the classic two-trial erasure decoding of binary codes,
e.g. Lin & Costello, *Error Control Coding*, 2nd ed., on errors-and-erasures decoding). A block whose decoding yields no codeword,
or one outside that region, is a *detected* failure: its character decodes as
``?`` rather than as a wrong letter. The convolutional layer decodes with komm's Viterbi
decoder on L-values :math:`+1` (bit 0), :math:`-1` (bit 1) and :math:`0` (erased), i.e.
minimum Hamming distance over the non-erased positions.

Soft decisions (spec suffix ``:soft``, :mod:`hgchan.encoding.layers.base`). The layer then
gets each window's fractional level :math:`x` (the strain estimate :math:`\hat E` placed
between the protocol's levels, clamped to :math:`[0, M-1]`; ``nan`` if erased) instead of
a decided symbol, and gives each coded bit :math:`i` of the symbol an L-value (positive:
bit 0, komm's convention). The model: :math:`x` is Gaussian around the sent level with
width :math:`\sigma` (in level units), and the bit's L-value is the max-log likelihood
ratio,

.. math::

    L_i(x) = \frac{d_{i,1}^2 - d_{i,0}^2}{2\sigma^2},\qquad
    d_{i,b} = \min_{j:\ g(j)_i = b} |x - \ell_j|,

the distances to the nearest used level whose Gray label has bit :math:`i` equal to
:math:`b`. Between two neighbouring levels that differ in the bit this is
:math:`L = \Delta\,(\theta - x)/\sigma^2` (sign reversed when the upper level carries
bit 0), linear in the distance of :math:`x` to the decision threshold
:math:`\theta = (\ell_j + \ell_{j+1})/2`, with :math:`\Delta = \ell_{j+1} - \ell_j`. An
erased window gives :math:`L = 0`. The width is a stated constant,
:math:`\sigma = \Delta_0/\sqrt 2` with :math:`\Delta_0 = (M-1)/(2^m-1)` the nominal level
spacing, not an estimate: both soft decoders below pick the codeword :math:`c` maximising
:math:`\sum_i L_i (-1)^{c_i}`, which a common factor on every :math:`L_i` does not change,
so under this model :math:`\sigma` changes no decision. It only sets the scale: a window
exactly on a level gives :math:`|L| = 1` in radix 2 and 3, as a hard decision does, and
the clamp of :math:`x` keeps a wild estimate (a false crossing, a period far off) from
counting more than a window on the wrong level would. In radix 2 and 3 (one bit per symbol)
the L-value is simply :math:`L = 1 - 2x/(M-1)`.

The convolutional layer gives the L-values to komm's Viterbi decoder (``input_type =
"soft"``): the maximum-likelihood codeword under that Gaussian model. The block codes use
komm's ``ExhaustiveCodewordDecoder`` (``input_type = "soft"``), which scores all
:math:`2^k` codewords: maximum-likelihood soft decoding, allowed for :math:`k \le 16`
(``hamming``, ``hamming15_11``, ``bch15_*``, ``bch31_16`` and smaller, ``golay``,
``golay24``; a larger code with ``:soft`` is an input error). It always returns a codeword,
so a soft-decoded block never reports a detected failure (``?``): bounded-distance
decoding is a property of the hard decoder only.
"""

from __future__ import annotations

from functools import cached_property
from typing import Any, ClassVar

import numpy as np

from hgchan.encoding.layers.base import ERASURE, Layer
from hgchan.errors import InputError

__all__ = ["SOFT_MAX_DIMENSION", "BinaryCodeLayer", "bit_llrs", "bits_per_symbol",
           "demap_table", "symbol_levels"]

#: the largest code dimension k decoded soft (2^k codewords scored per block)
SOFT_MAX_DIMENSION = 16


def bits_per_symbol(radix: int) -> int:
    r""":math:`m = \lfloor \log_2 M \rfloor`, the coded bits one symbol carries.

    >>> [bits_per_symbol(M) for M in (2, 3, 4, 5, 8)]
    [1, 1, 2, 2, 3]
    """
    return int(radix).bit_length() - 1


def symbol_levels(radix: int) -> np.ndarray:
    """The level that carries Gray index ``j`` (module docstring, step 3).

    >>> symbol_levels(3).tolist(), symbol_levels(4).tolist(), symbol_levels(6).tolist()
    ([0, 2], [0, 1, 2, 3], [0, 2, 3, 5])
    """
    m = bits_per_symbol(radix)
    j = np.arange(2 ** m)
    return np.floor(j * (radix - 1) / (2 ** m - 1) + 0.5).astype(np.int64)


def _gray_bits(j: np.ndarray, m: int) -> np.ndarray:
    g = j ^ (j >> 1)
    return (g[:, None] >> np.arange(m - 1, -1, -1)) & 1


def demap_table(radix: int) -> np.ndarray:
    """``(radix, m)`` bits each received level stands for, ``-1`` where the nearest used
    levels disagree (module docstring, step 3).

    >>> demap_table(3).tolist()
    [[0], [-1], [1]]
    """
    m = bits_per_symbol(radix)
    levels = symbol_levels(radix)
    bits = _gray_bits(np.arange(levels.size), m)
    table = np.empty((radix, m), dtype=np.int64)
    for s in range(radix):
        dist = np.abs(levels - s)
        near = np.flatnonzero(dist == dist.min())
        agree = np.all(bits[near] == bits[near[0]], axis=0)
        table[s] = np.where(agree, bits[near[0]], ERASURE)
    return table


def bit_llrs(levels: np.ndarray, radix: int) -> np.ndarray:
    r"""``(...,)`` fractional levels -> ``(..., m)`` bit L-values, max-log with
    :math:`\sigma = \Delta_0/\sqrt 2` (module docstring, *Soft decisions*); ``nan`` -> 0.

    >>> bit_llrs(np.array([0.0, 0.25, 1.0, np.nan]), 2)[:, 0].tolist()
    [1.0, 0.5, -1.0, 0.0]
    >>> bit_llrs(np.array([0.0, 1.0, 2.0]), 3)[:, 0].tolist()
    [1.0, 0.0, -1.0]
    """
    m = bits_per_symbol(radix)
    used = symbol_levels(radix).astype(float)
    bits = _gray_bits(np.arange(used.size), m)
    spacing = (radix - 1) / (2 ** m - 1)
    x = np.asarray(levels, dtype=float)
    d2 = (np.nan_to_num(x, nan=0.0)[..., None] - used) ** 2          # (..., 2^m)
    out = np.empty(x.shape + (m,))
    for i in range(m):
        d0 = np.min(d2[..., bits[:, i] == 0], axis=-1)
        d1 = np.min(d2[..., bits[:, i] == 1], axis=-1)
        out[..., i] = (d1 - d0) / spacing ** 2
    out[~np.isfinite(x)] = 0.0
    return out


class BinaryCodeLayer(Layer):
    """A binary code of komm over any radix (module docstring). A subclass sets
    :attr:`code_length`, :attr:`code_dimension` and :attr:`min_distance` from its parsed
    parameters and provides :meth:`make_code` (and :meth:`make_decoder`)."""

    corrects_erasures: ClassVar[bool] = True
    soft_input: ClassVar[bool] = True
    #: the default parameters (what the bare name means)
    default_arguments: ClassVar[str] = ""

    code_length: int
    code_dimension: int
    min_distance: int

    def __init__(self, radix: int, count: int | None = None, arguments: str = ""):
        super().__init__(radix, count, arguments)
        self.configure(self.parse_arguments(arguments or self.default_arguments))

    def configure(self, parsed: Any) -> None:
        """Set :attr:`code_length`, :attr:`code_dimension`, :attr:`min_distance`."""
        raise NotImplementedError

    def erasures_corrected(self) -> int:
        # a run of r erased symbols erases r m coded bits, all in one block at worst
        return (self.min_distance - 1) // bits_per_symbol(self.radix)

    @property
    def guaranteed_errors(self) -> int:
        r""":math:`t = \lfloor (d_{\min} - 1)/2 \rfloor` errors per block always corrected."""
        return (self.min_distance - 1) // 2

    # --- komm objects, built on first use ------------------------------------------------

    def make_code(self, n_bits: int) -> Any:
        """The komm block code for a character of ``n_bits`` information bits."""
        raise NotImplementedError

    def decode_blocks(self, received: np.ndarray, code: Any) -> np.ndarray:
        """``(blocks, N)`` bits in {0, 1, -1} -> ``(blocks, k)`` information bits, ``-1``
        for a block that failed (default: errors-and-erasures decoding with the hard
        decoder :meth:`make_decoder`, module docstring)."""
        decoder = self._decoder(code)
        erased = received < 0
        best = np.full(received.shape, ERASURE, dtype=np.int64)
        best_dist = np.full(received.shape[0], np.inf)
        trials = [np.where(erased, 0, received)]
        if erased.any():
            trials.append(np.where(erased, 1, received))
        for trial in trials:
            word = np.asarray(decoder.decode_to_codeword(trial), dtype=np.int64)
            valid = ~np.any(np.asarray(code.check(word)), axis=1)
            dist = np.where(valid, np.sum((word != received) & ~erased, axis=1), np.inf)
            better = dist < best_dist
            best[better], best_dist[better] = word[better], dist[better]
        # bounded distance: accept only inside the guaranteed region 2 D + f < d_min
        ok = 2 * best_dist + erased.sum(axis=1) < self.min_distance
        info = np.full((received.shape[0], code.dimension), ERASURE, dtype=np.int64)
        if ok.any():
            info[ok] = np.asarray(code.project_word(best[ok]), dtype=np.int64)
        return info

    def decode_blocks_soft(self, llr: np.ndarray, code: Any) -> np.ndarray:
        """``(blocks, N)`` L-values -> ``(blocks, k)`` information bits (default:
        maximum-likelihood over all codewords, komm's ``ExhaustiveCodewordDecoder``)."""
        import komm

        if self._soft_decoder is None:
            self._soft_decoder = komm.ExhaustiveCodewordDecoder(code, input_type="soft")
        return np.asarray(self._soft_decoder.decode(llr), dtype=np.int64).reshape(
            llr.shape[0], -1)

    _soft_decoder: Any = None

    def check_soft(self) -> None:
        """Raise :class:`InputError` (field ``codec``) if this code is too large to decode
        soft (:data:`SOFT_MAX_DIMENSION`)."""
        if self.code_dimension > SOFT_MAX_DIMENSION:
            raise InputError("codec", self.spec if self.spec.endswith(":soft")
                             else self.spec + ":soft",
                             f"soft decoding scores all 2^k codewords; k = "
                             f"{self.code_dimension} exceeds {SOFT_MAX_DIMENSION}")

    def make_decoder(self, code: Any) -> Any:
        """The komm hard-decision decoder of ``code`` (default: syndrome table)."""
        import komm

        return komm.SyndromeTableDecoder(code)

    @cached_property
    def _komm(self) -> dict[int, tuple[Any, Any]]:
        return {}

    def _code(self, n_bits: int) -> Any:
        """The komm code (and its decoder, in :attr:`_komm`) for ``n_bits``, built once."""
        if n_bits not in self._komm:
            code = self.make_code(n_bits)
            self._komm[n_bits] = (code, self.make_decoder(code))
        return self._komm[n_bits][0]

    def _decoder(self, code: Any) -> Any:
        return next(dec for c, dec in self._komm.values() if c is code)

    # --- sizes ---------------------------------------------------------------------------

    def info_bits(self, n: int) -> int:
        r""":math:`b = \lceil \log_2 M^n \rceil` bits for ``n`` digits."""
        return (self.radix ** n - 1).bit_length()

    def blocks(self, n_bits: int) -> int:
        """Code blocks for ``n_bits`` information bits."""
        return -(-n_bits // self.code_dimension)

    def coded_bits(self, n_bits: int) -> int:
        """Coded bits for ``n_bits`` information bits (a subclass may override)."""
        return self.blocks(n_bits) * self.code_length

    def length(self, n: int) -> int:
        m = bits_per_symbol(self.radix)
        return -(-self.coded_bits(self.info_bits(n)) // m)

    # --- encode / decode -----------------------------------------------------------------

    def _to_bits(self, digits: np.ndarray) -> np.ndarray:
        chars, n = digits.shape
        b = self.info_bits(n)
        out = np.zeros((chars, b), dtype=np.int64)
        for c in range(chars):
            v = 0
            for d in digits[c]:
                v = v * self.radix + int(d)
            out[c] = [(v >> (b - 1 - i)) & 1 for i in range(b)]
        return out

    def _from_bits(self, bits: np.ndarray, n: int) -> np.ndarray:
        out = np.full((bits.shape[0], n), ERASURE, dtype=np.int64)
        limit = self.radix ** n
        for c, row in enumerate(bits):
            if np.any(row < 0):
                continue
            v = 0
            for bit in row:
                v = 2 * v + int(bit)
            if v >= limit:           # a decoded value no character has: unknown
                continue
            for i in range(n - 1, -1, -1):
                out[c, i] = v % self.radix
                v //= self.radix
        return out

    def encode_bits(self, bits: np.ndarray, code: Any) -> np.ndarray:
        """``(chars, b)`` information bits -> ``(chars, coded_bits(b))`` coded bits."""
        chars, b = bits.shape
        k = self.code_dimension
        padded = np.zeros((chars, self.blocks(b) * k), dtype=np.int64)
        padded[:, :b] = bits
        words = np.asarray(code.encode(padded.reshape(-1, k)), dtype=np.int64)
        return words.reshape(chars, -1)

    def encode(self, digits: np.ndarray) -> np.ndarray:
        chars, n = digits.shape
        b = self.info_bits(n)
        coded = self.encode_bits(self._to_bits(digits), self._code(b))
        m = bits_per_symbol(self.radix)
        L = self.length(n)
        padded = np.zeros((chars, L * m), dtype=np.int64)
        padded[:, :coded.shape[1]] = coded
        groups = padded.reshape(chars, L, m)
        g = groups @ (1 << np.arange(m - 1, -1, -1))
        j = g.copy()                                   # Gray index -> level index
        shift = g >> 1
        while np.any(shift):
            j ^= shift
            shift >>= 1
        return symbol_levels(self.radix)[j]

    def decode(self, symbols: np.ndarray, n: int) -> np.ndarray:
        table = demap_table(self.radix)
        bits = np.where(symbols[..., None] < 0, ERASURE, table[np.maximum(symbols, 0)])
        return self._decode_coded(bits, n, self.decode_blocks)

    def decode_soft(self, levels: np.ndarray, n: int) -> np.ndarray:
        return self._decode_coded(bit_llrs(levels, self.radix), n, self.decode_blocks_soft)

    def _decode_coded(self, per_symbol: np.ndarray, n: int, blocks: Any) -> np.ndarray:
        """``(chars, L, m)`` per-bit values (bits or L-values) -> ``(chars, n)`` digits,
        the blocks decoded by ``blocks(values, code)``."""
        chars = per_symbol.shape[0]
        b = self.info_bits(n)
        code = self._code(b)
        values = per_symbol.reshape(chars, -1)[:, :self.coded_bits(b)]
        N = self.coded_bits(b) // self.blocks(b)
        info = blocks(values.reshape(-1, N), code).reshape(chars, -1)
        return self._from_bits(info[:, :b], n)   # a failed block erases its character
