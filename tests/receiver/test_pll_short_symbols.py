"""Issue 20, item 1's last line: the ``pll`` receiver syncs and decodes at dtau = 60 (it
lost 12-19 of 33 symbols, even with a 113-tau offset and no skew). Against the sent
symbols, with the preamble sync locating the frame. (At 10 % measurement noise the sync
refuses this record as ambiguous, residual 0.127 against 0.150: every symbol erased and
said so, not decoded wrongly; the sync's noise margin is not this receiver's.)"""

from __future__ import annotations

import numpy as np
import pytest

from hgchan.link import send_symbols
from hgchan.protocols import load_protocol
from hgchan.scenes import load_scene


@pytest.mark.parametrize("noise", [0.0, 0.05])
def test_pll_decodes_33_symbols_at_dtau_60_after_an_offset(noise):
    scene = load_scene("paper-send-signal", {"measurement_noise": noise})
    protocol = load_protocol("paper-ternary", {"dtau": 60.0})
    symbols = np.random.default_rng(20).integers(0, 3, 33)
    tx = send_symbols(symbols, scene, protocol, decoder="viterbi", receiver="pll",
                      sync="preamble", sender={"start_offset": 113.0})
    assert tx.frame is not None
    assert abs(tx.frame.t0 - 113.0) < 0.05 * 60.0  # the located start (5e-3 slot measured)
    assert tx.decoded.symbols.tolist() == symbols.tolist()


def test_the_old_loop_bandwidth_loses_the_symbols():
    """The control: with the loop at a quarter of the typical frequency (the old default)
    the same record loses symbols (2 of these 33 when measured; 12 of 100 on another
    message, 14 with 10 % noise)."""
    from hgchan.decoder import make_decoder
    from hgchan.receiver import make_receiver

    scene = load_scene("paper-send-signal")
    protocol = load_protocol("paper-ternary", {"dtau": 60.0})
    symbols = np.random.default_rng(20).integers(0, 3, 33)
    tx = send_symbols(symbols, scene, protocol, decoder="viterbi", receiver="pll")
    wrong = {}
    for bw in (0.25, 1.0):
        periods = make_receiver("pll", bandwidth=bw).receive(*tx.observed,
                                                            tx.schedule.windows())
        out = make_decoder("viterbi", scene, protocol).decode(periods, tx.schedule.preamble,
                                                              tx.tail)
        wrong[bw] = int(np.sum(out.symbols != symbols))
    assert wrong[1.0] == 0 and wrong[0.25] >= 1
