"""Layered codecs (Gray, differential, repetition, Hamming(7,4)) and their protocol files.

Coded protocols must correct exactly the errors they are designed for: errors are injected
into the symbol stream directly, no channel involved; one short channel run per new
protocol checks the text round trip end to end.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from hgchan.encoding import check_codec_spec, decode_groups, get_codec, layer_names
from hgchan.encoding.layers.gray import gray, gray_inverse
from hgchan.encoding.layers.hamming74 import (
    HAMMING74_CODEBOOK,
    hamming74_decode,
    hamming74_encode,
)
from hgchan.errors import InputError
from hgchan.protocols import load_protocol

NEW_PROTOCOLS = ["gray-quaternary", "differential-ternary", "repeat3-ternary",
                 "hamming-binary", "guard-ternary", "calibrated-ternary"]
LAYERED = [("letters+gray", 4), ("bytes+gray", 2), ("letters+differential", 3),
           ("bytes+differential", 4), ("letters+repeat3", 3), ("bytes+repeat3", 2),
           ("letters+hamming74", 2), ("bytes+hamming74", 2)]
LETTERS = " ABCDEFGHIJKLMNOPQRSTUVWXYZ"


def test_layered_codecs_are_registered():
    assert {"gray", "differential", "repeat<n>", "hamming74"} <= set(layer_names())
    for name, _ in LAYERED:
        base, layers = check_codec_spec(name)
        assert base in ("letters", "bytes") and len(layers) == 1


@pytest.mark.parametrize("name,radix", LAYERED)
def test_round_trip(name, radix):
    codec = get_codec(name, radix)
    text = LETTERS if name.startswith("letters") else "héllo, wörld ∑"
    symbols = codec.encode(text)
    assert symbols.min() >= 0 and symbols.max() < radix
    assert symbols.size == codec.digits_per_char * len(text.encode() if name.startswith(
        "bytes") else text)
    assert codec.decode(symbols) == text


def test_radix_restrictions():
    with pytest.raises(InputError, match="power of two"):
        get_codec("letters+gray", 3)
    with pytest.raises(InputError, match="radix 2"):
        get_codec("letters+hamming74", 3)


# --------------------------------------------------------------------------- Gray

def test_gray_code_adjacent_values_differ_in_one_bit():
    g = gray(np.arange(16))
    assert sorted(g.tolist()) == list(range(16))
    assert all(bin(int(a) ^ int(b)).count("1") == 1 for a, b in zip(g[:-1], g[1:]))
    assert gray_inverse(g).tolist() == list(range(16))


def test_gray_levels_carry_gray_labels():
    codec = get_codec("letters+gray", 4)
    # level l carries the digit gray^-1(l): adjacent levels differ in one bit
    labels = codec.symbol_labels()
    assert labels.tolist() == [0, 1, 3, 2]
    assert all(bin(int(a) ^ int(b)).count("1") == 1 for a, b in zip(labels[:-1], labels[1:]))
    assert codec.encode("C").tolist() == gray(get_codec("letters", 4).encode("C")).tolist()


# --------------------------------------------------------------------------- differential

def test_differential_one_symbol_error_hits_two_digits():
    codec = get_codec("letters+differential", 3)
    plain = get_codec("letters", 3)
    s = codec.encode("M")                      # M = 13 = 1 1 1 -> cumulative 1 2 0
    assert s.tolist() == [1, 2, 0]
    bad = s.copy()
    bad[1] = (bad[1] + 1) % 3
    digits = plain.encode(codec.decode(bad)) if codec.decode(bad) != "?" else None
    assert digits is not None
    assert int(np.sum(digits != plain.encode("M"))) == 2


# --------------------------------------------------------------------------- repetition

def test_repetition_corrects_one_error_per_digit(rng):
    codec = get_codec("letters+repeat3", 3)
    text = "".join(rng.choice(list(LETTERS), 40))
    s = codec.encode(text)
    bad = s.reshape(-1, 3).copy()
    which = rng.integers(0, 3, bad.shape[0])            # one copy of every digit wrong
    rows = np.arange(bad.shape[0])
    bad[rows, which] = (bad[rows, which] + rng.integers(1, 3, bad.shape[0])) % 3
    assert codec.decode(bad.reshape(-1)) == text


def test_repetition_corrects_two_erasures_per_digit(rng):
    codec = get_codec("letters+repeat3", 3)
    text = "".join(rng.choice(list(LETTERS), 40))
    bad = codec.encode(text).reshape(-1, 3).copy()
    for row in bad:
        row[rng.choice(3, 2, replace=False)] = -1
    assert codec.decode(bad.reshape(-1)) == text
    # decode_groups hands the erasures to the codec (link.decode_text would write '?')
    assert "".join(decode_groups(codec, bad.reshape(-1))) == text


def test_repetition_fails_beyond_its_design():
    codec = get_codec("letters+repeat3", 3)
    s = codec.encode("A").reshape(-1, 3).copy()    # A = 0 0 1
    s[2, :2] = 0                                     # two of three copies of the 1 wrong
    assert codec.decode(s.reshape(-1)) != "A"


# --------------------------------------------------------------------------- Hamming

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


# --------------------------------------------------------------------------- protocol files

@pytest.mark.parametrize("name", NEW_PROTOCOLS)
def test_new_protocols_round_trip_through_the_channel(name):
    """Decoded with :func:`decode_groups`, which gives erasures to the codes that correct
    them (repeat3 and hamming at dtau = 100 see a few erased windows; link.decode_text
    would turn their characters into '?')."""
    from hgchan.link import send_symbols
    from hgchan.scenes import load_scene

    protocol = load_protocol(name)
    assert protocol.decode(protocol.encode("HELLO WORLD")) == "HELLO WORLD"
    decoder = "calibrated" if name == "calibrated-ternary" else "formula"
    tx = send_symbols(protocol.encode("PRR"), load_scene("paper-send-signal"), protocol,
                      decoder=decoder, rtol=1e-5, atol=1e-8)
    assert "".join(decode_groups(protocol.codec_instance, tx.decoded.symbols)) == "PRR"
