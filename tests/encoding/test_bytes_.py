"""The byte code (hgchan.encoding.bytes_): the UTF-8 bytes of the text, each written in
base M, most significant digit first; undecodable values and bytes become replacements."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hgchan.encoding import ByteCodec


@pytest.mark.parametrize("radix, width", [(2, 8), (3, 6), (4, 4), (16, 2), (36, 2)])
def test_bytes_digits_per_char(radix, width):
    assert ByteCodec(radix).digits_per_char == width


def test_bytes_encode_utf8_msb_first():
    # "A" = 0x41 = 1001 in base 4; "é" is the two bytes 0xC3 0xA9
    assert ByteCodec(4).encode("A").tolist() == [1, 0, 0, 1]
    assert ByteCodec(16).encode("é").tolist() == [0xC, 0x3, 0xA, 0x9]


@settings(max_examples=60, deadline=None)
@given(text=st.text(min_size=1, max_size=30),
       radix=st.sampled_from([2, 3, 4, 7, 16, 36]))
def test_bytes_round_trip_any_unicode(text, radix):
    codec = ByteCodec(radix)
    symbols = codec.encode(text)
    assert len(symbols) == len(text.encode("utf-8")) * codec.digits_per_char
    assert symbols.min() >= 0 and symbols.max() < radix
    assert codec.decode(symbols) == text


def test_bytes_decode_values_above_255_and_invalid_utf8():
    codec = ByteCodec(3)  # 6 ternary digits carry up to 728
    big = [2] * 6  # 728
    assert codec.decode(big + codec.encode("A").tolist()) == "?A"
    # a lone continuation byte 0x80 is invalid UTF-8: replaced, not raised
    assert ByteCodec(16).decode([8, 0, 4, 1]) == "\ufffdA"


def test_a_character_of_several_bytes_spans_several_groups():
    """'∑' is U+2211 = E2 88 91 in UTF-8 (three bytes: 1110 0010, 10 001000, 10 010001),
    so in radix 16 it is six digits; finish() joins what a per-group decode left raw."""
    codec = ByteCodec(16)
    assert codec.encode("∑").tolist() == [0xE, 0x2, 0x8, 0x8, 0x9, 0x1]
    assert codec.decode(codec.encode("a∑b")) == "a∑b"
