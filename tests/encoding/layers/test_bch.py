"""The ``bch<n>_<k>`` layer (hgchan.encoding.layers.bch): the dimensions and Bose
distances of the binary narrow-sense BCH codes, against komm and against tables."""

import pytest

from hgchan.encoding import get_codec
from hgchan.encoding.layers import make_layer
from hgchan.encoding.layers.bch import bch_dimensions
from hgchan.errors import InputError

komm = pytest.importorskip("komm")


def test_bch_dimensions_match_komm():
    for mu in (3, 4, 5):
        for k, delta in bch_dimensions(mu).items():
            assert komm.BCHCode(mu, delta).dimension == k


def test_bch_dimensions_of_length_31_are_the_textbook_table():
    """Lin & Costello, Table 6.1 (n = 31): (k, t) = (26, 1), (21, 2), (16, 3), (11, 5),
    (6, 7), and the repetition code (1, 15); the largest Bose distance is 2t + 1."""
    assert bch_dimensions(5) == {26: 3, 21: 5, 16: 7, 11: 11, 6: 15, 1: 31}


@pytest.mark.parametrize("spec,delta,t", [("bch15_7", 5, 2), ("bch31_11", 11, 5),
                                          ("bch63_45", 7, 3)])
def test_the_layer_promises_the_designed_distance(spec, delta, t):
    layer = make_layer(spec, 2)
    assert layer.min_distance == delta and layer.guaranteed_errors == t


@pytest.mark.parametrize("spec,why", [("bch9_4", "length"), ("bch15_1", "dimension"),
                                      ("bch127_120", "length")])
def test_a_code_that_does_not_exist_is_refused_naming_the_codec(spec, why):
    with pytest.raises(InputError) as info:
        get_codec(f"letters+{spec}", 2)
    assert info.value.field == "codec" and info.value.value == spec
    assert why in info.value.message
