"""Every registered decoder on stored channel traces with a known answer (issue 12).

The traces in ``data/`` are real transmissions through the reduced channel (scene
``paper-send-signal``, protocol ``paper-ternary``, dtau = 250; re-recorded by
``data/record.py``): a preamble and 30 known symbols, the first 9 spelling "PRR". At
dtau = 250 every window holds four to seven periods, so every decoder must return exactly
the symbols that were sent; the stored trace keeps the channel out of the comparison.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from hgchan.decoder import decoder_names, make_decoder
from hgchan.protocols import load_protocol
from hgchan.receiver import make_receiver, receiver_names
from hgchan.scenes import load_scene

DATA = Path(__file__).resolve().parent / "data"
#: the sequence decoders learn from a de Bruijn preamble and read crossing times
SEQUENCE = {"template", "viterbi"}
#: receivers that estimate one period per window (the per-window decoders' input)
PERIOD_RECEIVERS = ["zero-crossing", "hilbert", "pll", "autocorrelation"]


#: decoders of another physics than this trace's, with the reason (and where they are tested)
OTHER_PHYSICS = {
    "formula-storage": "the period formula of a gap that stores species (the full model); "
                       "on this reduced trace its levels are off by design. Tested at its "
                       "boundaries (test_boundaries.py) and through the full model at "
                       "dtau = 2400 (hgchan paper, send_signal)",
}


def _load(decoder: str) -> dict:
    name = "de_bruijn_preamble" if decoder in SEQUENCE else "short_preamble"
    with np.load(DATA / f"{name}.npz") as f:
        return {k: f[k] for k in f.files}


def _decode(decoder: str, receiver: str) -> tuple[np.ndarray, np.ndarray]:
    rec = _load(decoder)
    scene = load_scene("paper-send-signal")
    protocol = load_protocol("paper-ternary")
    periods = make_receiver(receiver).receive(rec["t"], rec["w"], rec["windows"])
    out = make_decoder(decoder, scene, protocol).decode(periods, int(rec["preamble"]))
    return out.symbols, rec["symbols"]


def test_the_stored_traces_hold_the_message():
    for decoder in ("formula", "template"):
        rec = _load(decoder)
        assert rec["symbols"][:9].tolist() == [1, 2, 1, 2, 0, 0, 2, 0, 0]  # P R R
        assert rec["windows"].shape[0] == int(rec["preamble"]) + rec["symbols"].size


@pytest.mark.parametrize("decoder", [d for d in decoder_names() if d not in OTHER_PHYSICS])
def test_every_decoder_returns_the_sent_symbols(decoder):
    receiver = "crossing-times" if decoder in SEQUENCE else "zero-crossing"
    got, sent = _decode(decoder, receiver)
    assert got.tolist() == sent.tolist()


def test_only_the_listed_decoders_are_left_out():
    # a new decoder is tested here unless it is listed with its reason
    assert set(OTHER_PHYSICS) <= set(decoder_names())


@pytest.mark.parametrize("receiver", PERIOD_RECEIVERS)
def test_every_period_receiver_feeds_the_formula_decoder(receiver):
    assert receiver in receiver_names()
    got, sent = _decode("formula", receiver)
    assert got.tolist() == sent.tolist()
