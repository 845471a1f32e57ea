"""The layer machinery (hgchan.encoding.layers.base): how a spec names a layer (plain,
counted, parametrised, ``:soft``), the refusals, the fractional levels a soft decoder
reads, and a layer defined in a test being picked up like a built-in one."""

import numpy as np
import pytest
from hypothesis import given, strategies as st

from hgchan.encoding import get_codec
from hgchan.encoding.layers import base
from hgchan.encoding.layers.base import ERASURE, Layer, fractional_levels, layer_class
from hgchan.encoding.layers.base import layer_names, make_layer, registered_layers, split_soft
from hgchan.encoding.layers.bch import BCHLayer
from hgchan.encoding.layers.gray import GrayLayer
from hgchan.encoding.layers.repeat import RepeatLayer
from hgchan.errors import InputError


@pytest.mark.parametrize("spec,found", [
    ("gray", (GrayLayer, None)), ("repeat3", (RepeatLayer, 3)), ("repeat12", (RepeatLayer, 12)),
    ("bch15_7", (BCHLayer, "15_7")), ("bch", (BCHLayer, "")), ("gray:soft", (GrayLayer, None)),
    ("repeat", None), ("repeat0", None), ("repeat03", None), ("gray3", None), ("zigzag", None),
    (7, None),
])
def test_layer_class_reads_the_spec(spec, found):
    assert layer_class(spec) == found


def test_split_soft():
    assert split_soft("conv:soft") == ("conv", True) and split_soft("conv") == ("conv", False)


def test_layer_names_show_how_to_write_each():
    names = layer_names()
    assert names == sorted(names)
    assert "repeat<n>" in names and "gray" in names and "bch[<n>_<k>]" in names
    assert set(registered_layers()) >= {"gray", "repeat", "bch", "conv", "hamming74"}


@pytest.mark.parametrize("spec,radix,field", [
    ("zigzag", 3, "layer"), ("gray:soft", 4, "codec"), ("gray", 3, "radix"),
])
def test_make_layer_refuses_naming_the_field(spec, radix, field):
    with pytest.raises(InputError) as info:
        make_layer(spec, radix)
    assert info.value.field == field


def test_a_soft_layer_is_marked_soft():
    pytest.importorskip("komm")
    assert make_layer("conv:soft", 2).soft and not make_layer("conv", 2).soft


def test_fractional_levels_by_hand():
    """Levels 0, 0.1, 0.4 (uneven): 0.05 is half-way from level 0 to 1 -> 0.5; 0.25 half-way
    from 1 to 2 -> 1.5; beyond either end clamped; nan stays nan."""
    got = fractional_levels([0.05, 0.25, -1.0, 2.0, np.nan], [0.0, 0.1, 0.4])
    assert got[:4].tolist() == pytest.approx([0.5, 1.5, 0.0, 2.0])
    assert np.isnan(got[4])


@given(st.floats(0.0, 0.4))
def test_rounding_the_fractional_level_is_the_nearest_level_decision(e):
    """floor(x + 1/2) is the nearest level when the levels are evenly spaced."""
    levels = np.array([0.0, 0.2, 0.4])
    x = fractional_levels([e], levels)[0]
    nearest = int(np.argmin(np.abs(levels - e)))
    if abs(abs(e - levels[nearest]) - 0.1) > 1e-9:       # not on a midpoint
        assert int(np.floor(x + 0.5)) == nearest


def test_a_layer_defined_here_is_registered_and_works_in_a_spec():
    """The module docstring's example: one subclass with a name is one new layer."""
    class InvertLayer(Layer):
        """Send digit d on level M - 1 - d."""

        name = "test-invert"

        def encode(self, digits):
            return self.radix - 1 - digits

        def decode(self, symbols, n):
            return np.where(symbols < 0, ERASURE, self.radix - 1 - symbols)

    try:
        assert "test-invert" in layer_names()
        codec = get_codec("letters+test-invert", 3)
        # "P" = 16 = 121 (base 3), inverted digit by digit: 101
        assert codec.encode("P").tolist() == [1, 0, 1]
        assert codec.decode(codec.encode("PRR")) == "PRR"
    finally:
        base._REGISTRY.pop("test-invert", None)
