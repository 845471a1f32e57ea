"""The ``calibrated`` decoder (hgchan.decoder.calibrated): each level's period learned
from the preamble (the median per level), decisions by the nearest learned log-period."""

import numpy as np
import pytest

from hgchan.decoder import ERASURE, CalibratedDecoder, FormulaDecoder
from hgchan.errors import InputError


def test_calibrated_decoder_learns_levels_from_the_preamble(scene, proto, window_periods):
    # a channel whose periods are 20 % longer than the formula's: calibration absorbs it
    formula = FormulaDecoder(scene, proto)
    true = {s: 1.2 * formula.period_of_strain(e) for s, e in enumerate(proto.levels)}
    message = [2, 0, 1, 1]
    periods = [true[s] for s in proto.preamble_symbols] + [true[s] * 1.01 for s in message]
    out = CalibratedDecoder(scene, proto).decode(window_periods(periods),
                                                 n_preamble=len(proto.preamble_symbols))
    assert out.symbols.tolist() == message
    assert np.allclose(out.reference_periods, [true[s] for s in range(3)])
    assert np.all(np.abs(out.strain - np.array(proto.levels)[message]) < 0.02)
    # the formula decoder, biased by 20 %, misreads the middle level
    biased = formula.decode(window_periods([true[1]]))
    assert biased.symbols.tolist() != [1]


def test_calibrated_decoder_needs_its_preamble(scene, proto, window_periods):
    with pytest.raises(InputError, match="preamble"):
        CalibratedDecoder(scene, proto).decode(window_periods([50.0, 40.0]), n_preamble=0)


def test_decisions_by_hand_in_log_period(scene, proto, window_periods):
    """Learned periods 100, 80, 64 (levels 0, 1, 2; one per preamble slot). In log T the
    midpoints are sqrt(100 * 80) = 89.44 and sqrt(80 * 64) = 71.55: 90 is level 0, 89 is
    level 1, 71 is level 2. The strain is interpolated linearly in T: at 90, between
    (80, 0.2) and (100, 0.0), E = 0.2 - 0.2 * (90 - 80) / 20 = 0.1."""
    pre = list(proto.preamble_symbols)
    learned = {0: 100.0, 1: 80.0, 2: 64.0}
    periods = [learned[s] for s in pre] + [90.0, 89.0, 71.0, np.nan]
    out = CalibratedDecoder(scene, proto).decode(window_periods(periods), n_preamble=len(pre))
    assert out.symbols.tolist() == [0, 1, 2, ERASURE]
    assert out.strain[0] == pytest.approx(0.1)
    assert out.reference_periods.tolist() == [100.0, 80.0, 64.0]


def test_a_preamble_without_two_levels_gives_all_erasures_and_says_so(scene, proto,
                                                                    window_periods):
    pre = list(proto.preamble_symbols)
    periods = [80.0 if s == 1 else np.nan for s in pre] + [80.0, 90.0]
    dec = CalibratedDecoder(scene, proto)
    out = dec.decode(window_periods(periods), n_preamble=len(pre))
    assert out.symbols.tolist() == [ERASURE, ERASURE]
    assert any("calibration failed" in w for w in dec.warnings(out))
