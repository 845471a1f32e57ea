"""Decision boundaries of the decoders at their exact values, on both sides.

The formula decoders decide by the nearest level *in strain*: for paper-ternary (levels
0, 0.2, 0.4) the boundaries are the midpoints E = 0.1 and E = 0.3 (base.py, ``snap``).
Deciding by the nearest reference *period* instead would move them to where
T(E) = (T(E_d) + T(E_d+1))/2, i.e. E ~ 0.096 and 0.294 (paper weighting): a window at
E = 0.1 - 1e-3 would then decode to 1. The periods fed in come from the physics formula
:func:`hgchan.physics.periods.strong_coupling_period` directly, not from the decoder.
"""

import numpy as np
import pytest

from hgchan.decoder import make_decoder
from hgchan.physics.periods import strong_coupling_period
from hgchan.protocols import load_protocol
from hgchan.scenes import load_scene

DELTA = 1e-3  # well inside the 4e-3 / 6e-3 shift a period-nearest rule would make


class _Periods:
    def __init__(self, periods):
        self.periods = np.asarray(periods, dtype=float)


def _period(scene, E, weighting):
    s = scene
    return strong_coupling_period(E, A=s.A, B=s.B, Y_star=s.Y_star, Phi_inf=s.Phi_inf,
                                  m=s.m, weighting=weighting, kappa1=s.kappa1,
                                  kappa2=s.kappa2, rate_law=s.rate_law, ell=s.ell)


@pytest.mark.parametrize("name,weighting", [("formula", "paper"),
                                            ("formula-volume", "volume"),
                                            ("formula-storage", "storage")])
def test_formula_decoders_decide_at_the_strain_midpoints(name, weighting):
    scene, proto = load_scene("paper-send-signal"), load_protocol("paper-ternary")
    dec = make_decoder(name, scene, proto)
    strains = [0.1 - DELTA, 0.1 + DELTA, 0.3 - DELTA, 0.3 + DELTA]
    out = dec.decode(_Periods([_period(scene, e, weighting) for e in strains]))
    assert out.symbols.tolist() == [0, 1, 1, 2]
    assert np.allclose(out.strain, strains, atol=1e-7)


def test_the_period_midpoints_lie_off_the_strain_midpoints():
    # the premise of the test above: the period-nearest boundaries differ from 0.1 / 0.3
    # by more than DELTA (so the test distinguishes the two rules)
    from scipy.optimize import brentq

    scene = load_scene("paper-send-signal")
    T = [_period(scene, e, "paper") for e in (0.0, 0.2, 0.4)]
    b1 = brentq(lambda e: _period(scene, e, "paper") - (T[0] + T[1]) / 2, 0.0, 0.2)
    b2 = brentq(lambda e: _period(scene, e, "paper") - (T[1] + T[2]) / 2, 0.2, 0.4)
    assert 0.1 - b1 > 2 * DELTA and 0.3 - b2 > 2 * DELTA
    assert b1 == pytest.approx(0.096, abs=1e-3) and b2 == pytest.approx(0.294, abs=1e-3)


def test_calibrated_decoder_decides_at_the_geometric_mean_of_learned_periods():
    # nearest in log T: the boundary between learned periods Ta, Tb is sqrt(Ta*Tb)
    scene, proto = load_scene("paper-send-signal"), load_protocol("paper-ternary")
    dec = make_decoder("calibrated", scene, proto)
    pre = [int(d) for d in proto.preamble_symbols]
    learned = [(56.0, 42.0, 32.0)[d] for d in pre]  # one learned period per level
    b01, b12 = np.sqrt(56.0 * 42.0), np.sqrt(42.0 * 32.0)
    eps = 1e-6
    msg = [b01 * (1 + eps), b01 * (1 - eps), b12 * (1 + eps), b12 * (1 - eps)]
    out = dec.decode(_Periods(learned + msg), n_preamble=len(pre))
    assert out.symbols.tolist() == [0, 1, 1, 2]
