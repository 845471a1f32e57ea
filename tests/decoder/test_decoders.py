"""Decoder against synthetic window periods with known strains."""

import math

import numpy as np
import pytest

from hgchan.decoder import ERASURE, CalibratedDecoder, FormulaDecoder, make_decoder
from hgchan.errors import InputError
from hgchan.link import decode_text
from hgchan.protocols import load_protocol
from hgchan.scenes import load_scene


class FakePeriods:
    def __init__(self, periods):
        self.periods = np.asarray(periods, dtype=float)


@pytest.fixture
def scene():
    return load_scene("paper-send-signal")


@pytest.fixture
def proto():
    return load_protocol("paper-ternary")


@pytest.mark.parametrize("weighting", ["paper", "volume"])
def test_formula_decoder_inverts_its_own_periods(scene, proto, weighting):
    dec = FormulaDecoder(scene, proto, weighting)
    strains = np.array([0.0, 0.2, 0.4, 0.2, 0.05, 0.33])
    periods = [dec.period_of_strain(e) for e in strains]
    out = dec.decode(FakePeriods(periods))
    assert np.allclose(out.strain, strains, atol=1e-8)
    assert out.symbols.tolist() == [0, 1, 2, 1, 0, 2]


def test_missing_period_is_an_erasure(scene, proto):
    out = FormulaDecoder(scene, proto).decode(FakePeriods([50.0, math.nan]))
    assert out.symbols[1] == ERASURE and math.isnan(out.strain[1])
    assert decode_text(proto, np.array([1, 2, 1, ERASURE, 0, 0])) == "P?"


def test_calibrated_decoder_learns_levels_from_the_preamble(scene, proto):
    # a channel whose periods are 20 % longer than the formula's: calibration absorbs it
    formula = FormulaDecoder(scene, proto)
    true = {s: 1.2 * formula.period_of_strain(e) for s, e in enumerate(proto.levels)}
    message = [2, 0, 1, 1]
    periods = [true[s] for s in proto.preamble_symbols] + [true[s] * 1.01 for s in message]
    out = CalibratedDecoder(scene, proto).decode(FakePeriods(periods),
                                                 n_preamble=len(proto.preamble_symbols))
    assert out.symbols.tolist() == message
    assert np.allclose(out.reference_periods, [true[s] for s in range(3)])
    assert np.all(np.abs(out.strain - np.array(proto.levels)[message]) < 0.02)
    # the formula decoder, biased by 20 %, misreads the middle level
    biased = formula.decode(FakePeriods([true[1]]))
    assert biased.symbols.tolist() != [1]


def test_calibrated_decoder_needs_its_preamble(scene, proto):
    with pytest.raises(InputError, match="preamble"):
        CalibratedDecoder(scene, proto).decode(FakePeriods([50.0, 40.0]), n_preamble=0)


def test_unknown_decoder(scene, proto):
    with pytest.raises(InputError, match="unknown decoder"):
        make_decoder("psychic", scene, proto)
