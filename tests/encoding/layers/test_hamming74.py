"""The ``hamming74`` layer (hgchan.encoding.layers.hamming74): Hamming(7,4) in the
positional form p1 p2 d1 p3 d2 d3 d4, over each character's bits, radix 2 only."""

import itertools

import numpy as np
import pytest

from hgchan.encoding import get_codec
from hgchan.encoding.layers import make_layer
from hgchan.encoding.layers.hamming74 import (
    HAMMING74_CODEBOOK,
    hamming74_decode,
    hamming74_encode,
)
from hgchan.errors import InputError

LETTERS = " ABCDEFGHIJKLMNOPQRSTUVWXYZ"


def test_hamming_codebook_has_distance_three():
    d = [(a != b).sum() for a, b in itertools.combinations(HAMMING74_CODEBOOK, 2)]
    assert min(d) == 3
    # parity checks: each parity bit covers the positions whose index has that bit set
    for word in HAMMING74_CODEBOOK:
        for bit in (1, 2, 4):
            assert sum(word[p - 1] for p in range(1, 8) if p & bit) % 2 == 0


def test_hamming_corrects_every_single_error_and_any_two_erasures():
    for v in range(16):
        data = (v >> np.arange(3, -1, -1)) & 1
        word = hamming74_encode(data)
        for pos in range(7):
            bad = word.copy()
            bad[pos] ^= 1
            assert hamming74_decode(bad).tolist() == data.tolist()
        for a, b in itertools.combinations(range(7), 2):
            bad = word.copy()
            bad[[a, b]] = -1
            assert hamming74_decode(bad).tolist() == data.tolist()


def test_hamming_protocol_corrects_one_error_per_codeword(rng):
    codec = get_codec("letters+hamming74", 2)
    text = "".join(rng.choice(list(LETTERS), 30))
    words = codec.encode(text).reshape(-1, 7).copy()
    flips = rng.integers(0, 7, words.shape[0])
    words[np.arange(words.shape[0]), flips] ^= 1
    assert codec.decode(words.reshape(-1)) == text


def test_hamming_two_errors_in_a_codeword_are_not_corrected():
    codec = get_codec("letters+hamming74", 2)
    words = codec.encode("Q").reshape(-1, 7).copy()
    words[0, [0, 1]] ^= 1
    assert codec.decode(words.reshape(-1)) != "Q"


def test_a_codeword_worked_out_by_hand():
    """d1..d4 = 1 0 1 1: p1 = d1+d2+d4 = 0, p2 = d1+d3+d4 = 1, p3 = d2+d3+d4 = 0 (mod 2),
    so the word p1 p2 d1 p3 d2 d3 d4 is 0 1 1 0 0 1 1."""
    assert hamming74_encode(np.array([1, 0, 1, 1])).tolist() == [0, 1, 1, 0, 0, 1, 1]


def test_the_layer_pads_each_character_to_whole_codewords():
    layer = make_layer("hamming74", 2)
    assert layer.length(5) == 14                  # 5 bits -> 2 blocks of 4 -> 2 words of 7
    digits = np.array([[1, 0, 1, 1, 1]])
    sent = layer.encode(digits)
    # the second block is 1 0 0 0 (zero-padded): p1 = 1, p2 = 1, p3 = 0 -> 1 1 1 0 0 0 0
    assert sent.tolist() == [[0, 1, 1, 0, 0, 1, 1, 1, 1, 1, 0, 0, 0, 0]]
    assert layer.decode(sent, 5).tolist() == digits.tolist()


@pytest.mark.parametrize("radix", [3, 4])
def test_hamming74_needs_radix_2(radix):
    with pytest.raises(InputError, match="radix 2") as info:
        get_codec("letters+hamming74", radix)
    assert info.value.field == "radix"
