"""Generic base-M code of the UTF-8 bytes of a text: any text, more symbols per character."""

from __future__ import annotations

import numpy as np

from hgchan.encoding.base import Codec
from hgchan.errors import InputError

#: byte written for a digit group worth 256 or more
UNKNOWN_BYTE = ord("?")


class ByteCodec(Codec):
    """Each UTF-8 byte as ``digits_per_char`` base-``radix`` digits, most significant first.

    Carries any text. On decoding, a digit group worth 256 or more becomes ``b"?"`` and
    invalid UTF-8 becomes U+FFFD (``errors="replace"``), so a corrupted message still decodes.
    UTF-8 is decoded as one stream: a character of several bytes survives being decoded
    group by group (:meth:`values_to_text` keeps each byte, :meth:`finish` decodes them).

    >>> c = ByteCodec(4)
    >>> pieces = [c.decode(g, raw=True) for g in c.encode("Ü").reshape(-1, c.digits_per_char)]
    >>> c.finish("".join(pieces))
    'Ü'
    """

    name = "bytes"
    values_per_char = 256

    def text_to_values(self, text: str) -> list[int]:
        try:
            return list(text.encode("utf-8"))
        except UnicodeEncodeError as err:
            # a lone surrogate: Python's escape of a byte of argv that is not UTF-8
            code = ord(text[err.start])
            what = (f"byte {code - 0xDC00:#04x}" if 0xDC80 <= code <= 0xDCFF
                    else f"lone surrogate U+{code:04X}")
            raise InputError("text", text, f"is not UTF-8 text: {what} at character "
                             f"{err.start}") from None

    def values_to_text(self, values: np.ndarray) -> str:
        data = bytes(v if v < 256 else UNKNOWN_BYTE for v in values.tolist())
        return data.decode("utf-8", errors="surrogateescape")  # lossless: finish decodes

    def finish(self, text: str) -> str:
        return text.encode("utf-8", errors="surrogateescape").decode("utf-8",
                                                                     errors="replace")
