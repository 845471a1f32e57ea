"""Decoders: one measured period per window -> symbol, registered by name.

Built-in decoders (one module each): ``formula`` (invert the paper's strong-coupling
period), ``formula-volume`` and ``formula-storage`` (other rate weightings of the same
formula) and ``calibrated`` (periods learned from a known preamble). Importing this package
imports every module in it, which registers its decoders; a new decoder is one new file,
see :mod:`hgchan.decoder.base`.
"""

from __future__ import annotations


from hgchan.registry import import_submodules
from hgchan.decoder.base import (
    ERASURE,
    DecodedSymbols,
    Decoder,
    check_decoder_name,
    decoder_names,
    make_decoder,
    registered_decoders,
)
from hgchan.decoder.calibrated import CalibratedDecoder
from hgchan.decoder.formula import FormulaDecoder
from hgchan.decoder.formula_storage import FormulaStorageDecoder
from hgchan.decoder.formula_volume import FormulaVolumeDecoder

import_submodules(__name__, __path__)  # the built-ins register

__all__ = ["ERASURE", "CalibratedDecoder", "DecodedSymbols", "Decoder", "FormulaDecoder",
           "FormulaStorageDecoder", "FormulaVolumeDecoder", "check_decoder_name",
           "decoder_names", "make_decoder", "registered_decoders"]
