"""The ``formula`` decoder (hgchan.decoder.formula) against synthetic window periods with
known strains: it inverts the strong-coupling period T(E) and snaps to the nearest level."""

import math

import numpy as np
import pytest

from hgchan.decoder import ERASURE, FormulaDecoder, make_decoder
from hgchan.errors import InputError
from hgchan.link import decode_text
from hgchan.physics.periods import strong_coupling_period
from hgchan.protocols import load_protocol
from hgchan.scenes import load_scene


@pytest.mark.parametrize("weighting", ["paper", "volume"])
def test_formula_decoder_inverts_its_own_periods(scene, proto, weighting, window_periods):
    dec = FormulaDecoder(scene, proto, weighting)
    strains = np.array([0.0, 0.2, 0.4, 0.2, 0.05, 0.33])
    periods = [dec.period_of_strain(e) for e in strains]
    out = dec.decode(window_periods(periods))
    assert np.allclose(out.strain, strains, atol=1e-8)
    assert out.symbols.tolist() == [0, 1, 2, 1, 0, 2]


def test_missing_period_is_an_erasure(scene, proto, window_periods):
    out = FormulaDecoder(scene, proto).decode(window_periods([50.0, math.nan]))
    assert out.symbols[1] == ERASURE and math.isnan(out.strain[1])
    assert decode_text(proto, np.array([1, 2, 1, ERASURE, 0, 0])) == "P?"


def test_period_of_strain_is_the_physics_formula_with_the_scenes_parameters():
    """The decoder passes the scene's own A, B, Y*, Phi_inf, m, kappas to the formula:
    with kappa2 = 3 and A = 2 (not the built-in 1 and 1), a dropped parameter shows."""
    sc = load_scene("paper-send-signal").replace(A=2.0, kappa2=3.0, Y_star=5.0)
    dec = FormulaDecoder(sc, load_protocol("paper-ternary"))
    for E in (0.0, 0.2, 0.4):
        expected = strong_coupling_period(E, A=2.0, B=sc.B, Y_star=5.0, Phi_inf=sc.Phi_inf,
                                          m=sc.m, kappa1=sc.kappa1, kappa2=3.0)
        assert dec.period_of_strain(E) == pytest.approx(expected, rel=1e-12)
    assert dec.period_of_strain(0.0) != pytest.approx(
        FormulaDecoder(load_scene("paper-send-signal"), load_protocol("paper-ternary"))
        .period_of_strain(0.0), rel=1e-3)


def test_a_shorter_period_reads_as_a_harder_squeeze(scene, proto, window_periods):
    """T(E) falls with E (a denser sender oscillates faster), so the estimate rises as the
    measured period falls; the confidence is 1 on a level and 0 half-way between two."""
    dec = FormulaDecoder(scene, proto)
    t0, t1 = dec.period_of_strain(0.0), dec.period_of_strain(0.2)
    assert t1 < t0
    ts = np.linspace(t0, t1, 7)
    out = dec.decode(window_periods(ts))
    assert np.all(np.diff(out.strain) > 0)
    assert out.confidence[0] == pytest.approx(1.0, abs=1e-6)
    assert out.confidence[-1] == pytest.approx(1.0, abs=1e-6)
    mid = dec.decode(window_periods([dec.period_of_strain(0.1)]))
    assert mid.confidence[0] == pytest.approx(0.0, abs=1e-6)


def test_the_preamble_windows_are_skipped(scene, proto, window_periods):
    dec = FormulaDecoder(scene, proto)
    periods = [dec.period_of_strain(e) for e in (0.4, 0.4, 0.0, 0.2)]
    out = dec.decode(window_periods(periods), n_preamble=2)
    assert out.symbols.tolist() == [0, 1] and out.periods.size == 2


def test_a_bad_weighting_names_the_field(scene, proto):
    with pytest.raises(InputError) as info:
        FormulaDecoder(scene, proto, "harmonic")
    assert info.value.field == "weighting" and info.value.value == "harmonic"
    assert make_decoder("formula", scene, proto).weighting == "paper"


def test_a_period_beyond_the_formulas_range_has_no_confidence(scene, proto, window_periods):
    """A review's case: ``send P --set Phi_inf=10`` measures 25.7 tau where the formula's
    longest period (E = 0) is 15.7 tau; the inversion clips at E = 0, whose margin was 1,
    and every window was "ok" and wrong. A period beyond the outermost level's formula
    period by more than the widest gap between two levels (in log T) now has confidence 0;
    one within it keeps its margin. The formula periods and their gaps come from
    :func:`strong_coupling_period` itself (the decoder's own table is not consulted)."""
    dec = FormulaDecoder(scene, proto)
    ref = [dec.period_of_strain(float(e)) for e in proto.levels]
    logs = np.sort(np.log(ref))
    gap = np.max(np.diff(logs))
    inside_long = math.exp(logs[-1] + 0.9 * gap)
    outside_long = math.exp(logs[-1] + 1.1 * gap)
    outside_short = math.exp(logs[0] - 1.1 * gap)
    out = dec.decode(window_periods([inside_long, outside_long, outside_short, ref[0]]))
    assert out.confidence[0] > 0 or out.strain[0] == 0.0
    assert out.confidence[1] == 0.0 and out.confidence[2] == 0.0
    assert out.confidence[3] == pytest.approx(1.0, abs=1e-6)


def test_phi_inf_10_is_flagged_end_to_end():
    """The review's command through the channel: every window wrong, and none "ok"."""
    from hgchan.link import send

    tx = send("P", load_scene("paper-send-signal").replace(Phi_inf=10.0),
              load_protocol("paper-ternary"))
    assert tx.symbol_errors > 0
    assert "ok" not in tx.status, tx.status
