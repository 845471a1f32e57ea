"""The paper's letter code: space -> 0, A..Z -> 1..26, fixed-width base-M digits.

In ternary each character takes three symbols, most significant first: "P" = 16 -> 1 2 1,
"R" = 18 -> 2 0 0, so "PRR" is sent as 1 2 1 2 0 0 2 0 0.
"""

from __future__ import annotations

import string

import numpy as np

from hgchan.encoding.base import Codec
from hgchan.errors import InputError

#: value of each character the code carries; lower case maps like upper case
LETTER_VALUES: dict[str, int] = {" ": 0}
for _i, _ch in enumerate(string.ascii_uppercase, start=1):
    LETTER_VALUES[_ch] = _i
    LETTER_VALUES[_ch.lower()] = _i

#: character of each value, 0..26, upper case
VALUE_LETTERS = " " + string.ascii_uppercase

#: what :meth:`LetterCodec.decode` writes for a value above 26
UNKNOWN_LETTER = "?"


class LetterCodec(Codec):
    """Space and the letters A-Z (either case) as values 0..26, as in the paper.

    Decoding returns upper case; a digit group worth more than 26 (possible when
    ``radix**digits_per_char > 27``) decodes to ``"?"``.
    """

    name = "letters"
    values_per_char = 27

    def carried(self, text: str) -> str:
        """Upper case: the code has one value per letter (``"prr"`` comes back ``"PRR"``)."""
        return "".join(ch.upper() if ch in LETTER_VALUES else ch for ch in text)

    def text_to_values(self, text: str) -> list[int]:
        values = []
        for i, ch in enumerate(text):
            value = LETTER_VALUES.get(ch)
            if value is None:
                raise InputError(f"text[{i}]", ch,
                                 "cannot be carried by the 'letters' codec (A-Z and space only)")
            values.append(value)
        return values

    def values_to_text(self, values: np.ndarray) -> str:
        return "".join(VALUE_LETTERS[v] if v < len(VALUE_LETTERS) else UNKNOWN_LETTER
                       for v in values.tolist())
