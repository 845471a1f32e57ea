"""The ``repeat<n>`` layer (hgchan.encoding.layers.repeat): each digit sent n times,
majority-decoded (the median of the surviving copies when all differ)."""

import numpy as np

from hgchan.encoding import decode_groups, get_codec
from hgchan.encoding.layers import make_layer

LETTERS = " ABCDEFGHIJKLMNOPQRSTUVWXYZ"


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


def test_repeat_n_sends_n_copies_and_votes():
    layer = make_layer("repeat5", 4)
    assert layer.length(3) == 15 and layer.erasures_corrected() == 4
    assert layer.encode(np.array([[2, 0, 3]])).tolist() == [[2] * 5 + [0] * 5 + [3] * 5]
    # digit 1: copies 2 2 1 3 -1 -> majority 2; digit 2: 0 1 3 (all distinct, 2 erased)
    # -> the median, 1; digit 3: all erased -> stays erased
    received = np.array([[2, 2, 1, 3, -1, 0, 1, 3, -1, -1, -1, -1, -1, -1, -1]])
    assert layer.decode(received, 3).tolist() == [[2, 1, -1]]
    # an even count of distinct survivors: the lower middle (copies 3 0 1 2 -> 1)
    assert layer.decode(np.array([[3, 0, 1, 2, -1]]), 1).tolist() == [[1]]
