"""Text <-> symbols: codecs registered by name.

``get_codec("letters", 3)`` is the paper's code (space and A-Z as three ternary digits);
``get_codec("bytes", M)`` carries any text as base-M digits of its UTF-8 bytes. A new codec
is one :class:`Codec` subclass with a ``name``; see its docstring.
"""

from __future__ import annotations

from hgchan.encoding.base import Codec, get_codec, registered_codecs
from hgchan.encoding.bytes_ import ByteCodec
from hgchan.encoding.letters import LetterCodec

__all__ = ["Codec", "LetterCodec", "ByteCodec", "get_codec", "registered_codecs"]
