"""Codec specs (hgchan.encoding.layered): a base codec plus a stack of layers,
``"letters+gray+repeat3"``, applied in order on encoding and in reverse on decoding."""

from __future__ import annotations

import numpy as np
import pytest

from hgchan.encoding import ByteCodec, LetterCodec, get_codec, layer_names, registered_codecs
from hgchan.encoding.layered import LayeredCodec, check_codec_spec, decode_groups
from hgchan.errors import InputError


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


def test_check_codec_spec_splits_base_and_layers():
    assert check_codec_spec("letters") == ("letters", [])
    assert check_codec_spec("bytes+gray+repeat3") == ("bytes", ["gray", "repeat3"])


@pytest.mark.parametrize("spec,needle", [
    (3, "must be a string"), ("letters+zigzag", "unknown layer 'zigzag'"),
    ("letters-gray", "joined with '+': 'letters+gray'"),
    ("letters+conv:soft+repeat3", "only the last layer")])
def test_bad_specs_name_the_codec_field(spec, needle):
    with pytest.raises(InputError) as info:
        check_codec_spec(spec)
    assert info.value.field == "codec" and info.value.value == spec
    assert needle in str(info.value) and "\n" not in str(info.value)


def test_layers_stack_in_the_written_order():
    """letters in radix 3: 3 digits a character; repeat3 makes 9, and a second repeat3 27.
    The rate is base digits per channel symbol: 3/27 = 1/9."""
    codec = get_codec("letters+repeat3+repeat3", 3)
    assert isinstance(codec, LayeredCodec) and codec.inner is LetterCodec
    assert (codec.inner_digits, codec.digits_per_char) == (3, 27)
    assert codec.rate == pytest.approx(1 / 9)
    # "P" = 16 = 121 (base 3): each digit 3 times, then each symbol 3 times again
    assert codec.encode("P").tolist() == [1] * 9 + [2] * 9 + [1] * 9
    assert codec.decode(codec.encode("PRR")) == "PRR"
    assert codec == get_codec("letters+repeat3+repeat3", 3) != get_codec("letters+repeat3", 3)


def test_gray_then_differential_is_not_differential_then_gray():
    """Order matters: 'M' = 13 = 0 3 1 (base 4). gray then differential: g = 0 2 1, running
    sum mod 4 = 0 2 3. differential then gray: running sum 0 3 0, g = 0 2 0."""
    assert get_codec("letters+gray+differential", 4).encode("M").tolist() == [0, 2, 3]
    assert get_codec("letters+differential+gray", 4).encode("M").tolist() == [0, 2, 0]


def test_decode_groups_gives_erasures_only_to_codes_that_fill_them():
    plain, coded = get_codec("letters", 3), get_codec("letters+repeat3", 3)
    s = plain.encode("AB").copy()
    s[1] = -1
    assert decode_groups(plain, s) == ["?", "B"]
    c = coded.encode("AB").copy()
    c[[0, 1]] = -1                              # two of the three copies of A's first digit
    assert decode_groups(coded, c) == ["A", "B"]
    # a trailing partial group is dropped
    assert decode_groups(plain, np.append(plain.encode("AB"), [1, 2])) == ["A", "B"]
    # raw pieces of the bytes codec, joined and finished, give the character back (its two
    # bytes are two groups)
    raw = decode_groups(ByteCodec(16), ByteCodec(16).encode("é"), raw=True)
    assert len(raw) == 2 and ByteCodec(16).finish("".join(raw)) == "é"


LAYERED = [("letters+gray", 4), ("bytes+gray", 2), ("letters+differential", 3),
           ("bytes+differential", 4), ("letters+repeat3", 3), ("bytes+repeat3", 2),
           ("letters+hamming74", 2), ("bytes+hamming74", 2)]


LETTERS = " ABCDEFGHIJKLMNOPQRSTUVWXYZ"


def test_layered_codecs_are_registered():
    assert {"gray", "differential", "repeat<n>", "hamming74"} <= set(layer_names())
    for name, _ in LAYERED:
        base, layers = check_codec_spec(name)
        assert base in ("letters", "bytes") and len(layers) == 1


@pytest.mark.parametrize("name,radix", LAYERED)
def test_round_trip(name, radix):
    codec = get_codec(name, radix)
    text = LETTERS if name.startswith("letters") else "héllo, wörld ∑"
    symbols = codec.encode(text)
    assert symbols.min() >= 0 and symbols.max() < radix
    assert symbols.size == codec.digits_per_char * len(text.encode() if name.startswith(
        "bytes") else text)
    assert codec.decode(symbols) == text
