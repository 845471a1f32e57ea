"""Codec layers (Gray, differential, repetition, Hamming(7,4); komm's Hamming, BCH, Golay
and convolutional codes), registered by name.

Importing this package imports every module in it, which registers its layers; a new layer
is one new file, see :mod:`hgchan.encoding.layers.base`.
"""

from __future__ import annotations


from hgchan.registry import import_submodules
from hgchan.encoding.layers.base import (
    ERASURE,
    Layer,
    fractional_levels,
    layer_class,
    layer_names,
    make_layer,
    registered_layers,
)

import_submodules(__name__, __path__)  # the built-ins register

__all__ = ["ERASURE", "Layer", "fractional_levels", "layer_class", "layer_names",
           "make_layer", "registered_layers"]
