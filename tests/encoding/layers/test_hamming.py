"""The ``hamming[<n>_<k>]`` layer (hgchan.encoding.layers.hamming): binary Hamming codes
from komm, n = 2^mu - 1, k = n - mu (d = 3), and the extended n = 2^mu (d = 4)."""

import itertools

import pytest

from hgchan.encoding import get_codec
from hgchan.encoding.layers import make_layer
from hgchan.encoding.layers.hamming import hamming_parameters
from hgchan.errors import InputError

pytest.importorskip("komm")


def test_hamming_parameters_for_every_mu():
    # by hand: mu = 2 -> (3, 1) and (4, 1); mu = 4 -> (15, 11) and (16, 11); ...
    assert hamming_parameters(3, 1) == (2, False) and hamming_parameters(4, 1) == (2, True)
    assert hamming_parameters(15, 11) == (4, False) and hamming_parameters(16, 11) == (4, True)
    for mu in range(2, 9):
        n = 2 ** mu - 1
        assert hamming_parameters(n, n - mu) == (mu, False)
        assert hamming_parameters(n + 1, n - mu) == (mu, True)
    assert hamming_parameters(511, 502) is None           # mu = 9: beyond the range
    assert hamming_parameters(15, 10) is None and hamming_parameters(14, 11) is None


@pytest.mark.parametrize("spec,n,k,d", [("hamming", 7, 4, 3), ("hamming15_11", 15, 11, 3),
                                        ("hamming8_4", 8, 4, 4)])
def test_the_layer_has_the_codes_shape(spec, n, k, d):
    layer = make_layer(spec, 2)
    assert (layer.code_length, layer.code_dimension, layer.min_distance) == (n, k, d)
    assert layer.guaranteed_errors == 1


def test_the_extended_code_corrects_an_error_and_an_erasure_or_three_erasures():
    """d = 4: 2 e + f < 4 allows (e, f) = (1, 1) or (0, 3), in every placement. "Q" in
    radix 2 is 5 bits: two blocks of 4 information bits, 16 coded bits."""
    codec = get_codec("letters+hamming8_4", 2)
    sent = codec.encode("Q")
    assert sent.size == 16
    for e, f in ((1, 1), (0, 3)):
        for where in itertools.permutations(range(8), e + f):
            bad = sent.copy()
            for block in (0, 8):
                bad[[block + p for p in where[:e]]] ^= 1
                bad[[block + p for p in where[e:]]] = -1
            assert codec.decode(bad) == "Q", (e, f, where)


@pytest.mark.parametrize("spec", ["hamming7_3", "hamming9_5", "hamming511_502"])
def test_a_code_that_does_not_exist_is_refused_naming_the_codec(spec):
    with pytest.raises(InputError) as info:
        get_codec(f"letters+{spec}", 2)
    assert info.value.field == "codec" and info.value.value == spec
    assert "no Hamming code" in info.value.message
