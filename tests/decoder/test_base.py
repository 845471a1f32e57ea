"""The decoder base (hgchan.decoder.base): the registry, the nearest-level snap, and the
two confidence margins (geometric and posterior), against values worked out by hand."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from hgchan.decoder import make_decoder
from hgchan.decoder.base import (
    ERASURE,
    DecodedSymbols,
    Decoder,
    check_decoder_name,
    decoder_names,
    nearest_margin,
    posterior_margin,
    registered_decoders,
)
from hgchan.errors import InputError


def test_unknown_decoder(scene, proto):
    with pytest.raises(InputError, match="unknown decoder"):
        make_decoder("psychic", scene, proto)


def test_the_registry_lists_the_built_in_decoders_sorted():
    names = decoder_names()
    assert names == sorted(names)
    assert {"formula", "formula-volume", "formula-storage", "calibrated", "template",
            "viterbi"} <= set(names)
    assert all(registered_decoders()[n].name == n for n in names)


@pytest.mark.parametrize("bad", ["psychic", 3, None])
def test_check_decoder_name_names_the_field(bad):
    with pytest.raises(InputError) as info:
        check_decoder_name(bad, field="cells.decoder")
    assert info.value.field == "cells.decoder" and info.value.value == bad
    assert "formula" in info.value.message
    assert check_decoder_name("viterbi") == "viterbi"


def test_snap_takes_the_nearest_level_and_erases_nan(scene, proto):
    dec = make_decoder("formula", scene, proto)          # levels 0, 0.2, 0.4
    got = dec.snap(np.array([-0.3, 0.09, 0.11, 0.31, 9.0, math.nan]))
    assert got.tolist() == [0, 0, 1, 2, 2, ERASURE]


def test_nearest_margin_by_hand():
    """Levels 0, 0.2, 0.4 (half-gap 0.1). 0.15: nearest 0.2, 0.05 away -> 1 - 0.5 = 0.5;
    0.43 is outside: its margin uses the inner gap, 1 - 0.03/0.1 = 0.7; unsorted levels
    give the same; a single level gives 1; no levels give 0."""
    got = nearest_margin([0.15, 0.43, 0.2], [0.4, 0.0, 0.2])
    assert got == pytest.approx([0.5, 0.7, 1.0])
    assert nearest_margin([3.0, math.nan], [1.0]).tolist() == [1.0, 0.0]
    assert nearest_margin([3.0], []).tolist() == [0.0]


@settings(max_examples=60, deadline=None)
@given(x=st.floats(-1, 2), levels=st.lists(st.floats(0, 1), min_size=2, max_size=5,
                                            unique=True))
def test_nearest_margin_lies_in_zero_one(x, levels):
    m = nearest_margin([x], levels)[0]
    assert 0.0 <= m <= 1.0
    if min(abs(x - v) for v in levels) == 0:
        assert m == 1.0


def test_posterior_margin_by_hand():
    """p = (0.5, 0.3, 0.2): deciding 0 leaves 0.5 - 0.3 = 0.2; deciding 2 (not the best)
    is clipped at 0; an erasure gets 0; unnormalised log p give the same."""
    lp = np.log([[0.5, 0.3, 0.2]] * 3) + 7.0
    assert posterior_margin(lp, [0, 2, ERASURE]) == pytest.approx([0.2, 0.0, 0.0])


def test_confidences_fall_back_to_the_strain_margin_and_zero_erasures(scene, proto):
    dec = make_decoder("formula", scene, proto)
    d = DecodedSymbols(np.array([1, ERASURE]), np.array([0.25, math.nan]),
                       np.array([50.0, math.nan]), np.zeros(3))
    # 0.25 is 0.05 from level 0.2, half-gap 0.1: 0.5
    assert dec.confidences(d) == pytest.approx([0.5, 0.0])
    own = DecodedSymbols(d.symbols, d.strain, d.periods, d.reference_periods,
                         np.array([0.9, 0.8]))
    assert dec.confidences(own) == pytest.approx([0.9, 0.0])


def test_the_base_decoder_has_no_tail_and_the_protocols_preamble(scene, proto):
    dec = make_decoder("formula", scene, proto)
    assert dec.tail_symbols() == [] and dec.warnings(None) == []
    assert dec.preamble_symbols() == list(proto.preamble_symbols)
    with pytest.raises(NotImplementedError):
        Decoder.decode(dec, None)


def test_levels_the_receiver_cannot_tell_apart_give_no_confidence():
    """Two reference periods 0.5 % apart in log T (below LEVEL_SEPARATION = 1 %): every
    decision's confidence is 0, however near a level its estimate lies; 2 % apart, the
    margins stand."""
    from hgchan.decoder import DecodedSymbols, make_decoder
    from hgchan.protocols import load_protocol
    from hgchan.scenes import load_scene

    dec = make_decoder("formula", load_scene("paper-send-signal"),
                       load_protocol("paper-ternary"))
    strain = np.array(dec.levels, dtype=float)  # each estimate on its level: margin 1
    symbols = np.arange(strain.size)
    close = DecodedSymbols(symbols, strain, np.full(3, 50.0),
                           np.array([50.0, 50.0 * np.exp(0.005), 40.0]))
    apart = DecodedSymbols(symbols, strain, np.full(3, 50.0),
                           np.array([50.0, 50.0 * np.exp(0.02), 40.0]))
    assert np.all(dec.confidences(close) == 0.0)
    assert np.allclose(dec.confidences(apart), 1.0)
