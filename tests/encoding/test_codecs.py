"""Tests of hgchan.encoding: the paper's letter code, the byte code and the registry."""

from __future__ import annotations

import string

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hgchan.encoding import ByteCodec, Codec, LetterCodec, get_codec, registered_codecs
from hgchan.errors import InputError

LETTERS = string.ascii_uppercase + " "


# --- the paper's example and digit widths ----------------------------------------------------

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


@pytest.mark.parametrize("radix, width", [(2, 8), (3, 6), (4, 4), (16, 2), (36, 2)])
def test_bytes_digits_per_char(radix, width):
    assert ByteCodec(radix).digits_per_char == width


def test_binary_letters_are_five_bits_msb_first():
    assert LetterCodec(2).encode("P").tolist() == [1, 0, 0, 0, 0]  # 16
    assert LetterCodec(2).encode("C").tolist() == [0, 0, 0, 1, 1]  # 3


def test_bytes_encode_utf8_msb_first():
    # "A" = 0x41 = 1001 in base 4; "é" is the two bytes 0xC3 0xA9
    assert ByteCodec(4).encode("A").tolist() == [1, 0, 0, 1]
    assert ByteCodec(16).encode("é").tolist() == [0xC, 0x3, 0xA, 0x9]


# --- round trips -------------------------------------------------------------------------

@settings(max_examples=60, deadline=None)
@given(text=st.text(alphabet=LETTERS, min_size=1, max_size=40),
       radix=st.integers(min_value=2, max_value=6))
def test_letters_round_trip(text, radix):
    codec = LetterCodec(radix)
    symbols = codec.encode(text)
    assert len(symbols) == len(text) * codec.digits_per_char
    assert symbols.min() >= 0 and symbols.max() < radix
    assert codec.decode(symbols) == text


@settings(max_examples=60, deadline=None)
@given(text=st.text(min_size=1, max_size=30),
       radix=st.sampled_from([2, 3, 4, 7, 16, 36]))
def test_bytes_round_trip_any_unicode(text, radix):
    codec = ByteCodec(radix)
    symbols = codec.encode(text)
    assert len(symbols) == len(text.encode("utf-8")) * codec.digits_per_char
    assert symbols.min() >= 0 and symbols.max() < radix
    assert codec.decode(symbols) == text


def test_letters_case_insensitive_and_decode_upper():
    codec = LetterCodec(3)
    assert codec.encode("hello world").tolist() == codec.encode("HELLO WORLD").tolist()
    assert codec.encode("pRr").tolist() == codec.encode("PRR").tolist()
    assert codec.decode(codec.encode("Hello World")) == "HELLO WORLD"


def test_decode_accepts_lists_and_integral_floats():
    assert LetterCodec(3).decode([1, 2, 1]) == "P"
    assert LetterCodec(3).decode(np.array([1.0, 2.0, 1.0])) == "P"
    assert LetterCodec(3).decode([]) == ""


# --- bad input ---------------------------------------------------------------------------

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


@pytest.mark.parametrize("codec", [LetterCodec(3), ByteCodec(4)])
def test_empty_text(codec):
    with pytest.raises(InputError) as info:
        codec.encode("")
    assert info.value.field == "text"
    assert str(info.value) == "text: is empty (got '')"


def test_non_string_text():
    with pytest.raises(InputError, match="must be a string"):
        LetterCodec(3).encode(123)  # type: ignore[arg-type]


@pytest.mark.parametrize("symbols, k, value", [([0, 3, 0], 1, 3), ([0, 0, -1], 2, -1)])
def test_decode_out_of_range_symbol(symbols, k, value):
    with pytest.raises(InputError) as info:
        LetterCodec(3).decode(symbols)
    assert info.value.field == f"symbols[{k}]"
    assert info.value.value == value


def test_decode_non_integer_symbol():
    with pytest.raises(InputError) as info:
        LetterCodec(3).decode([1.5, 0, 0])
    assert info.value.field == "symbols[0]"


def test_decode_count_not_multiple_of_width():
    with pytest.raises(InputError) as info:
        LetterCodec(3).decode([1, 2, 1, 2])
    assert info.value.field == "symbols"
    assert info.value.value == 4
    assert "multiple of 3" in str(info.value)


def test_letters_decode_values_above_26_as_question_mark():
    # radix 4: 3 digits carry up to 63; 27 = 123 (base 4), 63 = 333
    assert LetterCodec(4).decode([1, 2, 3, 3, 3, 3, 0, 0, 1]) == "??A"


def test_bytes_decode_values_above_255_and_invalid_utf8():
    codec = ByteCodec(3)  # 6 ternary digits carry up to 728
    big = [2] * 6  # 728
    assert codec.decode(big + codec.encode("A").tolist()) == "?A"
    # a lone continuation byte 0x80 is invalid UTF-8: replaced, not raised
    assert ByteCodec(16).decode([8, 0, 4, 1]) == "\ufffdA"


@pytest.mark.parametrize("radix", [0, 1, 37, 100])
def test_radix_out_of_range(radix):
    with pytest.raises(InputError) as info:
        LetterCodec(radix)
    assert info.value.field == "radix"
    assert info.value.value == radix


@pytest.mark.parametrize("radix", [2.0, "3", True])
def test_radix_must_be_integer(radix):
    with pytest.raises(InputError) as info:
        ByteCodec(radix)  # type: ignore[arg-type]
    assert info.value.field == "radix"


# --- registry ----------------------------------------------------------------------------

def test_registry_holds_builtin_codecs():
    codecs = registered_codecs()
    assert codecs["letters"] is LetterCodec
    assert codecs["bytes"] is ByteCodec
    codecs.pop("letters")  # a copy: the registry is unchanged
    assert "letters" in registered_codecs()


def test_get_codec_builds_for_radix():
    codec = get_codec("letters", 3)
    assert isinstance(codec, LetterCodec) and codec.radix == 3
    assert get_codec("bytes", 4) == ByteCodec(4)


def test_get_codec_unknown_lists_known_names():
    with pytest.raises(InputError) as info:
        get_codec("morse", 3)
    assert info.value.field == "codec"
    known = ", ".join(sorted(registered_codecs()))
    assert {"bytes", "letters"} <= set(registered_codecs())
    assert str(info.value) == f"codec: unknown codec; known: {known} (got 'morse')"


def test_subclass_with_name_registers_and_without_does_not():
    class _Intermediate(Codec):
        values_per_char = 2

        def text_to_values(self, text):
            return [1 if ch == "1" else 0 for ch in text]

        def values_to_text(self, values):
            return "".join(str(v) for v in values.tolist())

    class _Bits(_Intermediate):
        name = "_test-bits"

    try:
        assert "_test-bits" in registered_codecs()
        assert _Intermediate not in registered_codecs().values()
        codec = get_codec("_test-bits", 2)
        assert codec.digits_per_char == 1
        assert codec.decode(codec.encode("1011")) == "1011"
    finally:
        from hgchan.encoding import base
        base._REGISTRY.pop("_test-bits", None)
