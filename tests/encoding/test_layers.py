"""The protocol files of the layered codecs (Gray, differential, repetition, Hamming(7,4)):
one short channel run per protocol checks the text round trip end to end. The specs and
codecs are tested in test_layered.py, each layer in tests/encoding/layers/test_<layer>.py
(where the errors are injected into the symbol stream directly, no channel involved).
"""

from __future__ import annotations

import pytest

from hgchan.encoding import decode_groups
from hgchan.protocols import load_protocol

NEW_PROTOCOLS = ["gray-quaternary", "differential-ternary", "repeat3-ternary",
                 "hamming-binary", "guard-ternary", "calibrated-ternary"]


# --------------------------------------------------------------------------- protocol files

@pytest.mark.parametrize("name", NEW_PROTOCOLS)
def test_new_protocols_round_trip_through_the_channel(name):
    """Decoded with :func:`decode_groups`, which gives erasures to the codes that correct
    them (repeat3 and hamming at dtau = 100 see a few erased windows; link.decode_text
    would turn their characters into '?')."""
    from hgchan.link import send_symbols
    from hgchan.scenes import load_scene

    protocol = load_protocol(name)
    assert protocol.decode(protocol.encode("HELLO WORLD")) == "HELLO WORLD"
    decoder = "calibrated" if name == "calibrated-ternary" else "formula"
    tx = send_symbols(protocol.encode("PRR"), load_scene("paper-send-signal"), protocol,
                      decoder=decoder, rtol=1e-5, atol=1e-8)
    assert "".join(decode_groups(protocol.codec_instance, tx.decoded.symbols)) == "PRR"
