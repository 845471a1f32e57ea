"""The ``conv<K>`` layer (hgchan.encoding.layers.conv): rate-1/2 convolutional codes from
komm with the published free distances (Proakis' table), Viterbi-decoded."""

import numpy as np
import pytest

from hgchan.encoding import get_codec
from hgchan.encoding.layers import make_layer
from hgchan.errors import InputError

komm = pytest.importorskip("komm")


@pytest.mark.parametrize("K", [3, 4, 5, 6, 7])
def test_free_distances_are_the_published_ones(K):
    layer = make_layer(f"conv{K}", 2)
    published = {3: 5, 4: 6, 5: 7, 6: 8, 7: 10}[K]
    assert komm.ConvolutionalCode([list(layer.generators)]).free_distance() == published
    assert layer.min_distance == published


@pytest.mark.parametrize("K", [3, 5, 7])
def test_viterbi_corrects_isolated_errors_spaced_beyond_the_constraint_length(K, rng):
    """60 information bits (2 (60 + K - 1) coded), one error every 5 K coded bits: each
    error is alone in its decoding span and d_free >= 5 corrects it. The same number of
    errors packed three to a trellis section span fails for at least one message."""
    layer = make_layer(f"conv{K}", 2)
    failures = 0
    for _ in range(5):
        digits = rng.integers(0, 2, (1, 60))
        sent = layer.encode(digits)
        spaced = sent.copy()
        where = np.arange(3, sent.shape[1] - 2 * K, 5 * K)
        assert where.size >= 3
        spaced[0, where] ^= 1
        assert np.array_equal(layer.decode(spaced, 60), digits)
        burst = sent.copy()
        burst[0, 20:20 + (layer.min_distance + 1) // 2 + 1] ^= 1   # (d_free+1)/2+1 in a row
        failures += not np.array_equal(layer.decode(burst, 60), digits)
    assert failures > 0


def test_viterbi_fills_erasures():
    codec = get_codec("letters+conv", 2)
    sent = codec.encode("W")
    bad = sent.copy()
    bad[[0, 1, 2, 3]] = -1                         # d_free - 1 = 4 erased bits
    assert codec.decode(bad) == "W"


@pytest.mark.parametrize("K", [3, 7])
def test_the_code_is_terminated_rate_one_half(K):
    """n information bits and K - 1 zero tail bits, two coded bits each:
    2 (n + K - 1) coded bits (by hand for n = 60: 124 at K = 3, 132 at K = 7)."""
    layer = make_layer(f"conv{K}", 2)
    sent = layer.encode(np.zeros((1, 60), dtype=np.int64))
    assert sent.shape == (1, {3: 124, 7: 132}[K])
    assert not sent.any()                          # a linear code: zeros to zeros


@pytest.mark.parametrize("spec", ["conv2", "conv8", "conv"])
def test_constraint_lengths_outside_the_table_are_refused(spec):
    if spec == "conv":                              # the default is a known code
        assert make_layer(spec, 2).min_distance >= 5
        return
    with pytest.raises(InputError) as info:
        get_codec(f"letters+{spec}", 2)
    assert info.value.field == "codec" and spec in str(info.value)
