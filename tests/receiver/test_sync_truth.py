"""Preamble sync against the truth: the located frame start and slot length are compared
with the offset and the clock error the sender was given, for both signs of clock error and
messages of 3, ~30 and ~300 slots; the search uses neither the record's end nor the
message length.

Tolerances: the frame start within 5e-3 of a slot and the slot length within 2.5e-4 of it
relative. Measured on these cases: at most 2.5e-3 slot (0.16 tau of 250, 0.13 of 60) and
1.3e-4; the old grid's step (1/20 of a slot, which every earlier test let pass) is 10x the
start tolerance.
"""

from __future__ import annotations

import numpy as np
import pytest

from hgchan.errors import InputError
from hgchan.link import send
from hgchan.protocols import load_protocol
from hgchan.receiver.sync import SyncError, locate_frame
from hgchan.scenes import load_scene

DTAU = 100.0
TEXTS = {3: "P", 30: "SOFT MATTE", 300: "THE QUICK BROWN FOX JUMPS OVER THE LAZY DOG " * 2
         + "AND RUNS AWAY"}


@pytest.fixture(scope="module")
def setup():
    return load_scene("paper-send-signal"), load_protocol("paper-ternary", {"dtau": DTAU})


@pytest.mark.parametrize("slots", [3, 30, 300])
@pytest.mark.parametrize("offset, clock", [(37.0, -0.02), (37.0, 0.02), (113.0, -0.03),
                                           (0.0, 0.03), (250.0, 0.0)])
def test_located_frame_matches_the_truth(setup, slots, offset, clock):
    scene, protocol = setup
    text = TEXTS[slots]
    assert abs(len(protocol.encode(text)) - slots) <= 12
    tx = send(text, scene.replace(start_offset=offset, clock_error=clock), protocol,
              decoder="viterbi", sync="preamble")
    f = tx.frame
    slot = (1 + clock) * DTAU
    assert abs(f.t0 - offset) <= 5e-3 * slot
    assert abs(f.slot / slot - 1) <= 2.5e-4
    assert tx.decoded_text == text


def test_a_fast_clock_no_longer_returns_a_negative_start(setup):
    """The case of the report: slots 2 % short, offset 37 tau, "SOFT MATTER"."""
    scene, _ = setup
    protocol = load_protocol("paper-ternary", {"dtau": 250.0})
    tx = send("SOFT MATTER", scene.replace(start_offset=37.0, clock_error=-0.02), protocol,
              decoder="viterbi", sync="preamble")
    assert tx.frame.t0 >= 0 and abs(tx.frame.t0 - 37.0) < 1.0
    assert tx.decoded_text == "SOFT MATTER"


def test_no_oscillation_is_refused_not_decoded():
    """A flat record has no crossings: the sync says so instead of returning a frame."""
    with pytest.raises(SyncError, match="no frame start"):
        locate_frame(np.empty(0), [0, 0, 1, 0, 2, 1, 1, 2, 2], 3, 100.0)


def test_an_offset_beyond_the_search_is_refused(setup):
    scene, protocol = setup
    with pytest.raises(InputError) as info:
        send("P", scene.replace(start_offset=9 * DTAU), protocol, decoder="viterbi",
             sync="preamble")
    assert info.value.field == "start_offset"


@pytest.mark.parametrize("field, value", [("start_offset", -1.0), ("clock_error", 0.5),
                                          ("clock_error", -0.1)])
def test_bad_sender_timing(setup, field, value):
    from pydantic import ValidationError

    scene, _ = setup
    with pytest.raises(ValidationError, match=field):
        scene.replace(**{field: value})
