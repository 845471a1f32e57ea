"""Codec layers (Gray, differential, repetition, Hamming(7,4)), registered by name.

Importing this package imports every module in it, which registers its layers; a new layer
is one new file, see :mod:`hgchan.encoding.layers.base`.
"""

from __future__ import annotations

import importlib
import pkgutil

from hgchan.encoding.layers.base import (
    ERASURE,
    Layer,
    layer_class,
    layer_names,
    make_layer,
    registered_layers,
)

for _module in pkgutil.iter_modules(__path__):
    importlib.import_module(f"{__name__}.{_module.name}")

__all__ = ["ERASURE", "Layer", "layer_class", "layer_names", "make_layer",
           "registered_layers"]
