"""A linear baseline drift of either sign, up to half the swing over the record (issue 20,
item 5), against the true sent symbols.

The drift is applied by the sensor model (:class:`hgchan.receiver.sensor.Sensor`,
``baseline_drift`` in width units per tau) to the channel's clean trace; its size is stated
as a fraction of the trace's swing (max - min of the receiver width after the first tenth
of the record) per record length.
"""

from __future__ import annotations

import numpy as np
import pytest

from hgchan.decoder import make_decoder
from hgchan.link import send_symbols
from hgchan.protocols import load_protocol
from hgchan.receiver import make_receiver
from hgchan.receiver.sensor import Sensor
from hgchan.scenes import load_scene

RECEIVERS = ["zero-crossing", "crossing-times", "hilbert", "pll", "autocorrelation"]


def run(dtau: float, decoder: str, n: int, seed: int = 3):
    scene = load_scene("paper-send-signal")
    protocol = load_protocol("paper-ternary", {"dtau": dtau})
    symbols = np.random.default_rng(seed).integers(0, 3, n)
    tx = send_symbols(symbols, scene, protocol, decoder=decoder)
    t, w = tx.trace.t, tx.trace.receiver_width
    swing = float(np.ptp(w[t > 0.1 * t[-1]]))
    return scene, protocol, symbols, tx, swing / (t[-1] - t[0])


def errors(scene, protocol, symbols, tx, drift, receiver, decoder):
    observed = Sensor(baseline_drift=drift).observe(tx.trace.t, tx.trace.receiver_width)
    periods = make_receiver(receiver).receive(*observed, tx.schedule.windows())
    dec = make_decoder(decoder, scene, protocol)
    pre = tx.schedule.preamble
    out = dec.decode(periods, pre, tx.tail) if tx.tail else dec.decode(periods, pre)
    return int(np.sum(out.symbols != symbols))


@pytest.fixture(scope="module")
def at_250():
    return run(250.0, "formula", 30)


@pytest.mark.parametrize("sign", [-1.0, 1.0])
def test_half_a_swing_of_drift_at_dtau_250_leaves_every_receiver_error_free(at_250, sign):
    scene, protocol, symbols, tx, per_tau = at_250
    got = {r: errors(scene, protocol, symbols, tx, 0.5 * sign * per_tau, r, "formula")
           for r in RECEIVERS}
    assert got == {r: 0 for r in RECEIVERS}


def test_without_the_detrending_the_drift_breaks_the_trigger(at_250, monkeypatch):
    """The control: with the line never removed, a quarter swing of drift of either sign
    breaks the zero-crossing trigger (45 of 60 symbols wrong on a 60-symbol message when
    measured; 84 of 349 crossings confirmed)."""
    import hgchan.receiver.zero_crossing as zc

    scene, protocol, symbols, tx, per_tau = at_250
    monkeypatch.setattr(zc, "DRIFT_FRACTION", np.inf)
    for sign in (-1.0, 1.0):
        assert errors(scene, protocol, symbols, tx, 0.25 * sign * per_tau, "zero-crossing",
                      "formula") > 5


@pytest.mark.parametrize("sign", [-1.0, 1.0])
def test_half_a_swing_of_drift_at_dtau_60_on_the_sequence_decoder(sign):
    scene, protocol, symbols, tx, per_tau = run(60.0, "viterbi", 60)
    for receiver in ("crossing-times", "zero-crossing", "hilbert"):
        assert errors(scene, protocol, symbols, tx, 0.5 * sign * per_tau, receiver,
                      "viterbi") == 0, receiver
