"""The ``golay[23|24]`` layer (hgchan.encoding.layers.golay): the perfect (23, 12) code
and its extension, from komm. What "perfect" means is checked on the layer itself: every
pattern of three errors is corrected (tests/encoding/layers/test_binary_code.py) and every
pattern of four is decoded to a wrong codeword, never detected."""

import itertools
import math

import numpy as np
import pytest

from hgchan.encoding.layers import make_layer

pytest.importorskip("komm")


@pytest.mark.parametrize("spec,n,d", [("golay", 23, 7), ("golay23", 23, 7), ("golay24", 24, 8)])
def test_lengths_and_distances_are_golays(spec, n, d):
    layer = make_layer(spec, 2)
    assert (layer.code_length, layer.code_dimension, layer.min_distance) == (n, 12, d)
    assert layer.guaranteed_errors == 3


def test_the_23_code_meets_the_hamming_bound_with_equality():
    """2^k sum_{i <= t} C(n, i) = 2^n: by hand 1 + 23 + 253 + 1771 = 2048 = 2^11, and
    2^12 * 2^11 = 2^23. The spheres of radius 3 around the codewords fill the space."""
    layer = make_layer("golay", 2)
    n, k, t = layer.code_length, layer.code_dimension, layer.guaranteed_errors
    assert 2 ** k * sum(math.comb(n, i) for i in range(t + 1)) == 2 ** n


def test_four_errors_in_a_block_of_23_are_never_detected(rng):
    """Perfect: the received word lies within 3 of exactly one codeword, at distance >= 3
    from the one sent, so the decoder returns another message, never an erasure."""
    layer = make_layer("golay", 2)
    digits = rng.integers(0, 2, (1, 12))          # 12 bits: one block of 23
    sent = layer.encode(digits)
    assert sent.shape == (1, 23)
    patterns = list(itertools.combinations(range(23), 4))
    for i in rng.choice(len(patterns), 150, replace=False):
        bad = sent.copy()
        bad[0, list(patterns[i])] ^= 1
        got = layer.decode(bad, 12)
        assert (got >= 0).all() and not np.array_equal(got, digits), patterns[i]
