"""Generic base-M code of the UTF-8 bytes of a text: any text, more symbols per character."""

from __future__ import annotations

import numpy as np

from hgchan.encoding.base import Codec

#: byte written for a digit group worth 256 or more
UNKNOWN_BYTE = ord("?")


class ByteCodec(Codec):
    """Each UTF-8 byte as ``digits_per_char`` base-``radix`` digits, most significant first.

    Carries any text. On decoding, a digit group worth 256 or more becomes ``b"?"`` and
    invalid UTF-8 becomes U+FFFD (``errors="replace"``), so a corrupted message still decodes.
    """

    name = "bytes"
    values_per_char = 256

    def text_to_values(self, text: str) -> list[int]:
        return list(text.encode("utf-8"))

    def values_to_text(self, values: np.ndarray) -> str:
        data = bytes(v if v < 256 else UNKNOWN_BYTE for v in values.tolist())
        return data.decode("utf-8", errors="replace")
