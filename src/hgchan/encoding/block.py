"""Coded layers: repetition and Hamming(7,4), per character (see :mod:`.mapping`).

Each character's inner digits are coded on their own, so a character decodes from its own
group of symbols (what :func:`hgchan.link.decode_text` expects) and a code corrects errors
within a character:

- **Repetition** ``*-repeat3``: every digit sent three times; decoded by majority vote over
  the copies that were not erased (all three distinct: the median, the middle level; two
  distinct copies left after an erasure: the lower one). Corrects one wrong copy per digit,
  or two erasures. Any radix; rate 1/3.
- **Hamming(7,4)** ``*-hamming74``: radix 2 only. A character's bits (5 for letters, 8 for
  bytes, most significant first) are padded with zeros at the end to a multiple of 4 and
  sent as 7-bit codewords ``p1 p2 d1 p3 d2 d3 d4`` (parity bit ``p_i`` covers the positions
  whose index has bit ``i`` set). Decoded by minimum Hamming distance over the 16 codewords,
  counting only non-erased positions: that is syndrome decoding when nothing is erased, and
  it corrects one error, or up to two erasures, per codeword. Letters take 14 symbols per
  character (rate 5/14), bytes 14 (rate 8/14).
"""

from __future__ import annotations

import numpy as np

from hgchan.encoding.bytes_ import ByteCodec
from hgchan.encoding.letters import LetterCodec
from hgchan.encoding.mapping import ERASURE, LayeredCodec
from hgchan.errors import InputError

__all__ = ["HAMMING74_CODEBOOK", "HammingBytes", "HammingCodec", "HammingLetters",
           "RepetitionBytes", "RepetitionCodec", "RepetitionLetters", "hamming74_decode",
           "hamming74_encode"]

REPEATS = 3

#: generator of Hamming(7,4) in the positional form p1 p2 d1 p3 d2 d3 d4 (rows: d1..d4)
_G = np.array([[1, 1, 1, 0, 0, 0, 0],
               [1, 0, 0, 1, 1, 0, 0],
               [0, 1, 0, 1, 0, 1, 0],
               [1, 1, 0, 1, 0, 0, 1]], dtype=np.int64)
_DATA_POSITIONS = [2, 4, 5, 6]


def hamming74_encode(data: np.ndarray) -> np.ndarray:
    """``(..., 4)`` data bits -> ``(..., 7)`` codewords."""
    return (np.asarray(data, dtype=np.int64) @ _G) % 2


#: all 16 codewords, row ``v`` coding the data bits of ``v`` (most significant first)
HAMMING74_CODEBOOK = hamming74_encode((np.arange(16)[:, None] >> np.arange(3, -1, -1)) & 1)


def hamming74_decode(words: np.ndarray) -> np.ndarray:
    """``(..., 7)`` received bits (``-1`` erased) -> ``(..., 4)`` data bits of the nearest
    codeword over the non-erased positions."""
    words = np.asarray(words, dtype=np.int64)
    flat = words.reshape(-1, 7)
    valid = flat >= 0
    dist = ((flat[:, None, :] != HAMMING74_CODEBOOK[None, :, :]) & valid[:, None, :]).sum(-1)
    best = HAMMING74_CODEBOOK[np.argmin(dist, axis=1)]
    return best[:, _DATA_POSITIONS].reshape(*words.shape[:-1], 4)


# --------------------------------------------------------------------------- repetition

class RepetitionCodec(LayeredCodec):
    """Each digit sent :data:`REPEATS` times, majority-decoded (module docstring)."""

    handles_erasures = True

    def code_length(self, n: int) -> int:
        return REPEATS * n

    def encode_groups(self, digits: np.ndarray) -> np.ndarray:
        return np.repeat(digits, REPEATS, axis=1)

    def decode_groups(self, symbols: np.ndarray) -> np.ndarray:
        copies = symbols.reshape(symbols.shape[0], -1, REPEATS)
        out = np.full(copies.shape[:2], ERASURE, dtype=np.int64)
        for idx in np.ndindex(*copies.shape[:2]):
            valid = np.sort(copies[idx][copies[idx] >= 0])
            if not valid.size:
                continue
            values, counts = np.unique(valid, return_counts=True)
            if counts.max() > 1:
                out[idx] = values[np.argmax(counts)]
            else:  # all distinct: the median (lower middle for two)
                out[idx] = valid[(valid.size - 1) // 2]
        return out


class RepetitionLetters(RepetitionCodec):
    """Letters (space, A-Z), each digit sent three times."""

    name = "letters-repeat3"
    inner = LetterCodec


class RepetitionBytes(RepetitionCodec):
    """UTF-8 bytes, each digit sent three times."""

    name = "bytes-repeat3"
    inner = ByteCodec


# --------------------------------------------------------------------------- Hamming

class HammingCodec(LayeredCodec):
    """Hamming(7,4) over each character's bits (module docstring). Radix 2."""

    handles_erasures = True

    def _check_radix(self) -> None:
        if self.radix != 2:
            raise InputError("radix", self.radix,
                             f"the {self.name!r} codec needs radix 2 (a binary protocol)")

    @staticmethod
    def _blocks(n: int) -> int:
        return -(-n // 4)

    def code_length(self, n: int) -> int:
        return 7 * self._blocks(n)

    def encode_groups(self, digits: np.ndarray) -> np.ndarray:
        chars, n = digits.shape
        padded = np.zeros((chars, 4 * self._blocks(n)), dtype=np.int64)
        padded[:, :n] = digits
        return hamming74_encode(padded.reshape(chars, -1, 4)).reshape(chars, -1)

    def decode_groups(self, symbols: np.ndarray) -> np.ndarray:
        chars = symbols.shape[0]
        data = hamming74_decode(symbols.reshape(chars, -1, 7)).reshape(chars, -1)
        return data[:, :self.inner_digits]


class HammingLetters(HammingCodec):
    """Letters (space, A-Z) as 5 bits, Hamming(7,4)-coded: 14 binary symbols each."""

    name = "letters-hamming74"
    inner = LetterCodec


class HammingBytes(HammingCodec):
    """UTF-8 bytes as 8 bits, Hamming(7,4)-coded: 14 binary symbols each."""

    name = "bytes-hamming74"
    inner = ByteCodec
