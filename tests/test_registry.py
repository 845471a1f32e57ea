"""hgchan.registry: the one registration of decoders, receivers, codecs and layers."""

import doctest

import pytest

import hgchan.registry as registry
from hgchan.decoder import Decoder, decoder_names
from hgchan.encoding.layers.base import Layer


def test_doctests():
    assert doctest.testmod(registry).failed == 0


def test_a_taken_name_is_refused_in_every_registry():
    with pytest.raises(TypeError, match="decoder name 'formula' is already taken"):
        type("Impostor", (Decoder,), {"name": "formula"})
    assert "formula" in decoder_names()


def test_layer_names_follow_the_codec_spec_rule():
    with pytest.raises(TypeError, match="layer Bad: name must be lower-case letters"):
        type("Bad", (Layer,), {"name": "Bad_Name"})
