"""Text <-> symbols: codecs registered by name.

``get_codec("letters", 3)`` is the paper's code (space and A-Z as three ternary digits);
``get_codec("bytes", M)`` carries any text as base-M digits of its UTF-8 bytes. A new codec
is one :class:`Codec` subclass with a ``name``; see its docstring.
"""

from __future__ import annotations

from hgchan.encoding.base import Codec, get_codec, registered_codecs
from hgchan.encoding.bytes_ import ByteCodec
from hgchan.encoding.letters import LetterCodec

# layered codecs: Gray / differential mapping, repetition and Hamming(7,4) coding
# (registered as letters-gray, bytes-hamming74, ...; see encoding/mapping.py, block.py)
from hgchan.encoding import block as _block  # noqa: E402,F401
from hgchan.encoding import mapping as _mapping  # noqa: E402,F401

__all__ = ["Codec", "LetterCodec", "ByteCodec", "get_codec", "registered_codecs"]
