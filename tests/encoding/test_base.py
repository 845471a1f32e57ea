"""The codec base class (hgchan.encoding.base): digit packing, the checks every codec
shares (empty or non-string text, symbols out of range, the radix), and the registry."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, strategies as st

from hgchan.encoding import ByteCodec, Codec, LetterCodec, get_codec, registered_codecs
from hgchan.encoding.base import digits_needed
from hgchan.errors import InputError


def test_decode_accepts_lists_and_integral_floats():
    assert LetterCodec(3).decode([1, 2, 1]) == "P"
    assert LetterCodec(3).decode(np.array([1.0, 2.0, 1.0])) == "P"
    assert LetterCodec(3).decode([]) == ""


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


def test_registry_holds_builtin_codecs():
    codecs = registered_codecs()
    assert codecs["letters"] is LetterCodec
    assert codecs["bytes"] is ByteCodec
    codecs.pop("letters")  # a copy: the registry is unchanged
    assert "letters" in registered_codecs()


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


@given(radix=st.integers(2, 36), n_values=st.integers(1, 10**12))
def test_digits_needed_is_the_smallest_sufficient_width(radix, n_values):
    """radix^n >= n_values > radix^(n-1) (n >= 1), in exact integers."""
    n = digits_needed(radix, n_values)
    assert radix ** n >= n_values
    assert n == 1 or radix ** (n - 1) < n_values


def test_digits_needed_by_hand():
    # 27 letters: 3^3 = 27 (3 ternary digits), 2^5 = 32 (5 bits); 256 bytes: 16^2
    assert (digits_needed(3, 27), digits_needed(2, 27), digits_needed(16, 256)) == (3, 5, 2)
    assert digits_needed(3, 28) == 4
