"""Preamble synchronisation: an unknown start offset in [0, dtau), a sender clock 2 % fast
or slow, leading silence; bad input names the field."""

from __future__ import annotations

import pytest

from hgchan.errors import InputError
from hgchan.link import send
from hgchan.protocols import load_protocol
from hgchan.scenes import load_scene

DTAU = 100.0


@pytest.fixture(scope="module")
def setup():
    return load_scene("paper-send-signal"), load_protocol("paper-ternary", {"dtau": DTAU})


@pytest.mark.parametrize("sender", [
    {"start_offset": 0.37 * DTAU},
    {"start_offset": 0.93 * DTAU},
    {"clock_error": 0.02},
    {"clock_error": -0.02, "start_offset": 0.6 * DTAU},
    {"silence": 3 * DTAU, "start_offset": 0.2 * DTAU},
])
def test_preamble_sync_decodes_prr(setup, sender):
    scene, protocol = setup
    tx = send("PRR", scene, protocol, decoder="viterbi", sync="preamble", sender=sender)
    assert tx.decoded_text == "PRR"


def test_known_sync_is_fooled_by_the_same_offset(setup):
    # the receiver's fixed windows straddle two symbols each: the control that shows
    # the preamble search above does the work
    scene, protocol = setup
    tx = send("PRR", scene, protocol, decoder="viterbi", sync="known",
              sender={"clock_error": 0.02})
    assert tx.decoded_text != "PRR"


def test_preamble_too_short_to_synchronise(setup):
    scene, protocol = setup  # the protocol's preamble is 0, 1, 2
    with pytest.raises(InputError) as info:
        send("PRR", scene, protocol, decoder="calibrated", sync="preamble")
    assert info.value.field == "preamble"


def test_unknown_sync(setup):
    scene, protocol = setup
    with pytest.raises(InputError) as info:
        send("PRR", scene, protocol, sync="telepathy")
    assert info.value.field == "sync"
