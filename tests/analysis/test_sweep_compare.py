"""Protocols side by side (hgchan.analysis.sweep_compare): the ``NAME[@DECODER]`` spec, and
one small comparison whose rates follow from the protocol by hand."""

from __future__ import annotations

import math

import pytest

from hgchan.analysis.sweep_compare import compare_protocol, parse_protocol_spec
from hgchan.errors import InputError
from hgchan.protocols import load_protocol
from hgchan.scenes import load_scene

SCENE = load_scene("paper-send-signal")
PROTOCOL = load_protocol("paper-ternary")


def test_compare_protocol_refuses_batch_zero_and_a_negative_seed():
    with pytest.raises(InputError, match="batch"):
        compare_protocol(SCENE, PROTOCOL, batch=0)
    with pytest.raises(InputError, match="seed"):
        compare_protocol(SCENE, PROTOCOL, seed=-1)


def test_the_spec_names_a_protocol_and_maybe_a_decoder():
    assert parse_protocol_spec("paper-ternary", "formula") == ("paper-ternary", "formula")
    assert parse_protocol_spec("binary@viterbi", "formula") == ("binary", "viterbi")
    for bad in ("binary@psychic", "@formula"):
        with pytest.raises(InputError) as info:
            parse_protocol_spec(bad, "formula")
        assert info.value.field == "protocol" and info.value.value == bad


def test_a_small_comparison_by_hand():
    """paper-ternary: 3 symbols a letter, so 12 symbols are 4 letters, sent in messages of
    batch // 3 = 2 letters (two messages). Time per letter 3 (dtau + guard); bits per letter
    log2(27) = 4.755; at Q = 40 and the protocol's dtau no symbol is wrong, so the goodput
    is the information rate."""
    row = compare_protocol(SCENE, PROTOCOL, symbols=12, batch=6)
    slot = PROTOCOL.dtau + PROTOCOL.guard
    assert (row.symbols, row.chars, row.symbols_per_char) == (12, 4, 3)
    assert row.tau_per_char == pytest.approx(3 * slot)
    assert row.bits_per_char == pytest.approx(math.log2(27))
    assert row.info_rate == pytest.approx(math.log2(27) / (3 * slot))
    assert row.symbol_errors == row.char_errors == 0 and row.ser == 0.0
    assert row.goodput == pytest.approx(row.info_rate)
    assert 0 < row.ser_high < 1 and row.ser_low == 0.0
    again = compare_protocol(SCENE, PROTOCOL, symbols=12, batch=6)
    assert again.to_dict() | {"wall_time": 0} == row.to_dict() | {"wall_time": 0}
