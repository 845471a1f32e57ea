"""The ``formula-storage`` decoder (hgchan.decoder.formula_storage): the formula decoder
with the container-wide rate of a gap that stores species."""

import pytest

from hgchan.decoder import FormulaDecoder, make_decoder
from hgchan.physics.periods import strong_coupling_period
from hgchan.protocols import load_protocol
from hgchan.scenes import load_scene


def test_it_is_the_formula_decoder_with_the_storage_weighting(window_periods):
    scene, proto = load_scene("paper-send-signal"), load_protocol("paper-ternary")
    dec = make_decoder("formula-storage", scene, proto)
    assert isinstance(dec, FormulaDecoder) and dec.weighting == "storage"
    s = scene
    storage = [strong_coupling_period(E, A=s.A, B=s.B, Y_star=s.Y_star, Phi_inf=s.Phi_inf,
                                      m=s.m, weighting="storage", ell=s.ell)
               for E in (0.0, 0.2, 0.4)]
    assert [dec.period_of_strain(E) for E in (0.0, 0.2, 0.4)] == pytest.approx(storage,
                                                                               rel=1e-12)
    # its own periods decode to their levels
    assert dec.decode(window_periods(storage)).symbols.tolist() == [0, 1, 2]
