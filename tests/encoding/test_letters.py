"""The paper's letter code (hgchan.encoding.letters): space = 0, A..Z = 1..26, each
value written in base M, most significant digit first."""

from __future__ import annotations

import string

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hgchan.encoding import LetterCodec
from hgchan.errors import InputError


LETTERS = string.ascii_uppercase + " "


def test_paper_example_prr_in_ternary():
    # P = 16 = 121 (base 3), R = 18 = 200 (base 3)
    symbols = LetterCodec(3).encode("PRR")
    assert symbols.dtype == np.int64
    assert symbols.tolist() == [1, 2, 1, 2, 0, 0, 2, 0, 0]
    assert LetterCodec(3).decode(symbols) == "PRR"


@pytest.mark.parametrize("text, expected", [("P", [1, 2, 1]), ("R", [2, 0, 0]),
                                            (" ", [0, 0, 0]), ("Z", [2, 2, 2]),
                                            ("A", [0, 0, 1])])
def test_single_letters_in_ternary(text, expected):
    assert LetterCodec(3).encode(text).tolist() == expected


@pytest.mark.parametrize("radix, width", [(2, 5), (3, 3), (4, 3), (5, 3), (6, 2), (27, 1),
                                          (36, 1)])
def test_letters_digits_per_char(radix, width):
    assert LetterCodec(radix).digits_per_char == width


def test_binary_letters_are_five_bits_msb_first():
    assert LetterCodec(2).encode("P").tolist() == [1, 0, 0, 0, 0]  # 16
    assert LetterCodec(2).encode("C").tolist() == [0, 0, 0, 1, 1]  # 3


@settings(max_examples=60, deadline=None)
@given(text=st.text(alphabet=LETTERS, min_size=1, max_size=40),
       radix=st.integers(min_value=2, max_value=6))
def test_letters_round_trip(text, radix):
    codec = LetterCodec(radix)
    symbols = codec.encode(text)
    assert len(symbols) == len(text) * codec.digits_per_char
    assert symbols.min() >= 0 and symbols.max() < radix
    assert codec.decode(symbols) == text


def test_letters_case_insensitive_and_decode_upper():
    codec = LetterCodec(3)
    assert codec.encode("hello world").tolist() == codec.encode("HELLO WORLD").tolist()
    assert codec.encode("pRr").tolist() == codec.encode("PRR").tolist()
    assert codec.decode(codec.encode("Hello World")) == "HELLO WORLD"


def test_unencodable_character_names_character_and_position():
    with pytest.raises(InputError) as info:
        LetterCodec(3).encode("HI!")
    assert info.value.field == "text[2]"
    assert info.value.value == "!"
    assert "text[2]" in str(info.value) and "'!'" in str(info.value)
    assert "letters" in str(info.value)


@pytest.mark.parametrize("text, position", [("é", 0), ("AB1", 2), ("A\tB", 1), ("ſ", 0),
                                            ("ı", 0)])
def test_letters_reject_non_ascii_lookalikes(text, position):
    # "ſ".upper() == "S" and "ı".upper() == "I": only ASCII letters are carried
    with pytest.raises(InputError) as info:
        LetterCodec(3).encode(text)
    assert info.value.field == f"text[{position}]"


def test_letters_decode_values_above_26_as_question_mark():
    # radix 4: 3 digits carry up to 63; 27 = 123 (base 4), 63 = 333
    assert LetterCodec(4).decode([1, 2, 3, 3, 3, 3, 0, 0, 1]) == "??A"
