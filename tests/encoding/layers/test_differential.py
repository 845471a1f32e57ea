"""The ``differential`` layer (hgchan.encoding.layers.differential):
s_k = (s_{k-1} + d_k) mod M within each character, decoded by differences."""

import numpy as np
from hypothesis import given, strategies as st

from hgchan.encoding import get_codec
from hgchan.encoding.layers import make_layer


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


@given(radix=st.integers(2, 7), data=st.data())
def test_differential_round_trips_and_is_the_running_sum(radix, data):
    rows = data.draw(st.lists(st.lists(st.integers(0, radix - 1), min_size=4, max_size=4),
                              min_size=1, max_size=5))
    digits = np.array(rows, dtype=np.int64)
    layer = make_layer("differential", radix)
    sent = layer.encode(digits)
    for row, s in zip(rows, sent):          # the running sum, restarted per character
        assert s.tolist() == [sum(row[:k + 1]) % radix for k in range(len(row))]
    assert layer.decode(sent, 4).tolist() == rows


def test_an_erased_symbol_erases_its_digit_and_the_next():
    layer = make_layer("differential", 3)
    assert layer.decode(np.array([[1, -1, 0, 2]]), 4).tolist() == [[1, -1, -1, 2]]
