"""Text <-> symbols: base codecs and codec layers, registered by name.

``get_codec("letters", 3)`` is the paper's code (space and A-Z as three ternary digits);
``get_codec("bytes", M)`` carries any text as base-M digits of its UTF-8 bytes. Layers stack
on a base codec with ``+``: ``get_codec("letters+gray", 4)``,
``get_codec("bytes+hamming74", 2)``, ``get_codec("letters+gray+repeat3", 4)``; binary
channel codes from komm over any radix: ``letters+bch15_7``, ``letters+golay``,
``letters+conv5``, ``letters+hamming15_11`` (:mod:`hgchan.encoding.layers.binary_code`). A new base
codec is one :class:`Codec` subclass with a ``name`` (:mod:`hgchan.encoding.base`); a new
layer is one file in :mod:`hgchan.encoding.layers`.
"""

from __future__ import annotations

from hgchan.encoding.base import Codec, registered_codecs
from hgchan.encoding.bytes_ import ByteCodec
from hgchan.encoding.layered import LayeredCodec, check_codec_spec, decode_groups, get_codec
from hgchan.encoding.layers import ERASURE, Layer, layer_names, registered_layers
from hgchan.encoding.letters import LetterCodec

__all__ = ["ERASURE", "ByteCodec", "Codec", "Layer", "LayeredCodec", "LetterCodec",
           "check_codec_spec", "decode_groups", "get_codec", "layer_names",
           "registered_codecs", "registered_layers"]
