"""The ``gray`` layer (hgchan.encoding.layers.gray): g(d) = d xor (d >> 1), adjacent
values one bit apart, its inverse, the levels' labels, erasures and the radix rule."""

import numpy as np
import pytest
from hypothesis import given, strategies as st

from hgchan.encoding import get_codec
from hgchan.encoding.layers import make_layer
from hgchan.encoding.layers.gray import gray, gray_inverse
from hgchan.errors import InputError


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


@given(st.lists(st.integers(0, 2**40), min_size=1, max_size=50))
def test_gray_inverse_undoes_gray_for_any_width(values):
    d = np.array(values, dtype=np.int64)
    assert gray_inverse(gray(d)).tolist() == values
    # g(d) xor g(d+1) is a single bit: the lowest set bit of d+1 (by hand: flipping the
    # trailing run of d's binary digits changes exactly one bit of d xor (d >> 1))
    x = gray(d) ^ gray(d + 1)
    assert all(bin(int(v)).count("1") == 1 for v in x)


def test_gray_layer_keeps_erasures_and_maps_digits_elementwise():
    layer = make_layer("gray", 8)
    digits = np.array([[0, 1, 2, 3, 4, 5, 6, 7]])
    # by hand: d xor (d >> 1) for d = 0..7 is 0 1 3 2 6 7 5 4
    assert layer.encode(digits).tolist() == [[0, 1, 3, 2, 6, 7, 5, 4]]
    assert layer.decode(np.array([[6, -1, 4]]), 3).tolist() == [[4, -1, 7]]


@pytest.mark.parametrize("radix", [3, 5, 6])
def test_gray_needs_a_power_of_two(radix):
    with pytest.raises(InputError, match="power of two") as info:
        get_codec("letters+gray", radix)
    assert info.value.field == "radix" and info.value.value == radix
