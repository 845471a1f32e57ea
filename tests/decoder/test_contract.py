"""Contract every registered decoder meets: exact periods decode to the levels they came
from, and a window without a period is an erasure.

The exact period of level ``E_d`` is the strong-coupling period of
:func:`hgchan.physics.periods.strong_coupling_period` (the decoder's own weighting, paper
for decoders without one). A decoder that learns from the preamble is given the same
periods in its preamble windows, so it is checked against the same numbers.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from hgchan.decoder import ERASURE, decoder_names, make_decoder
from hgchan.physics.periods import strong_coupling_period
from hgchan.protocols import load_protocol
from hgchan.scenes import load_scene

MESSAGE = [2, 0, 1, 1, 0, 2]


class Periods:
    """The one attribute a decoder reads from the receiver's output."""

    def __init__(self, periods):
        self.periods = np.asarray(periods, dtype=float)


def exact_period(scene, E, weighting):
    s = scene
    return strong_coupling_period(E, A=s.A, B=s.B, Y_star=s.Y_star, Phi_inf=s.Phi_inf, m=s.m,
                                  weighting=weighting, kappa1=s.kappa1, kappa2=s.kappa2,
                                  rate_law=s.rate_law, ell=s.ell)


def windows(decoder, scene, protocol, message_periods):
    """Window periods as the link hands them over: preamble (if needed), then message."""
    weighting = getattr(decoder, "weighting", "paper")
    ref = [exact_period(scene, E, weighting) for E in protocol.levels]
    pre = [ref[s] for s in decoder.preamble_symbols()] if decoder.needs_preamble else []
    return Periods(pre + list(message_periods)), len(pre), ref


@pytest.fixture(scope="module")
def scene():
    return load_scene("paper-send-signal")


@pytest.fixture(scope="module")
def protocol():
    return load_protocol("calibrated-ternary")


def test_builtin_decoders_are_registered():
    assert {"formula", "formula-volume", "formula-storage", "calibrated"} <= set(
        decoder_names())


@pytest.mark.parametrize("name", decoder_names())
def test_exact_periods_decode_to_their_levels(name, scene, protocol):
    dec = make_decoder(name, scene, protocol)
    _, _, ref = windows(dec, scene, protocol, [])
    periods, n_pre, _ = windows(dec, scene, protocol, [ref[s] for s in MESSAGE])
    out = dec.decode(periods, n_pre)
    assert out.symbols.tolist() == MESSAGE
    atol = type(dec).contract_atol  # stated by the decoder in its own file
    assert 0 < atol <= 0.05  # no decoder opts out by stating a useless one
    assert np.allclose(out.strain, np.asarray(protocol.levels)[MESSAGE], atol=atol)
    assert len(out.periods) == len(MESSAGE) == len(out.strain)
    assert len(out.reference_periods) == protocol.radix


@pytest.mark.parametrize("name", decoder_names())
def test_missing_period_is_an_erasure(name, scene, protocol):
    dec = make_decoder(name, scene, protocol)
    _, _, ref = windows(dec, scene, protocol, [])
    periods, n_pre, _ = windows(dec, scene, protocol, [ref[1], math.nan, ref[2]])
    out = dec.decode(periods, n_pre)
    assert out.symbols.tolist() == [1, ERASURE, 2]
    assert math.isnan(out.strain[1])


def test_unknown_decoder_lists_the_registry(scene, protocol):
    from hgchan.errors import InputError

    with pytest.raises(InputError) as info:
        make_decoder("psychic", scene, protocol)
    assert info.value.field == "decoder"
    assert str(info.value) == (f"decoder: unknown decoder; known: "
                               f"{', '.join(decoder_names())} (got 'psychic')")


def test_sweep_accepts_every_registered_decoder_and_only_those():
    """Sweep settings and NAME@DECODER read the registry (formula-storage was offered by the
    CLI and then rejected by the sweep before)."""
    from hgchan.analysis.sweep import SweepSettings
    from hgchan.analysis.sweep_compare import parse_protocol_spec
    from hgchan.errors import InputError

    for name in decoder_names():
        assert SweepSettings(decoder=name).decoder == name
        assert parse_protocol_spec(f"paper-ternary@{name}", "formula") == ("paper-ternary", name)
    with pytest.raises(InputError, match="unknown decoder"):
        SweepSettings(decoder="psychic")
    with pytest.raises(InputError, match="decoder after '@'"):
        parse_protocol_spec("paper-ternary@psychic", "formula")
