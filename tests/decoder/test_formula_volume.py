"""The ``formula-volume`` decoder (hgchan.decoder.formula_volume): the formula decoder
with the volume-weighted rate, a different T(E) from the paper's weighting."""

import pytest

from hgchan.decoder import FormulaDecoder, make_decoder
from hgchan.physics.periods import strong_coupling_period
from hgchan.protocols import load_protocol
from hgchan.scenes import load_scene


def test_it_is_the_formula_decoder_with_the_volume_weighting():
    scene, proto = load_scene("paper-send-signal"), load_protocol("paper-ternary")
    dec = make_decoder("formula-volume", scene, proto)
    assert isinstance(dec, FormulaDecoder) and dec.weighting == "volume"
    s = scene
    for E in (0.0, 0.2, 0.4):
        volume = strong_coupling_period(E, A=s.A, B=s.B, Y_star=s.Y_star, Phi_inf=s.Phi_inf,
                                        m=s.m, weighting="volume")
        assert dec.period_of_strain(E) == pytest.approx(volume, rel=1e-12)
    # the weighting matters: at E = 0.4 the two formulas differ
    paper = make_decoder("formula", scene, proto).period_of_strain(0.4)
    assert abs(dec.period_of_strain(0.4) / paper - 1) > 1e-3
