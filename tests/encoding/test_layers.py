"""Layered codecs (Gray, differential, repetition, Hamming(7,4)) and their protocol files;
each layer's own tests are in tests/encoding/layers/test_<layer>.py.

Coded protocols must correct exactly the errors they are designed for: errors are injected
into the symbol stream directly, no channel involved; one short channel run per new
protocol checks the text round trip end to end.
"""

from __future__ import annotations

import pytest

from hgchan.encoding import check_codec_spec, decode_groups, get_codec, layer_names
from hgchan.protocols import load_protocol

NEW_PROTOCOLS = ["gray-quaternary", "differential-ternary", "repeat3-ternary",
                 "hamming-binary", "guard-ternary", "calibrated-ternary"]
LAYERED = [("letters+gray", 4), ("bytes+gray", 2), ("letters+differential", 3),
           ("bytes+differential", 4), ("letters+repeat3", 3), ("bytes+repeat3", 2),
           ("letters+hamming74", 2), ("bytes+hamming74", 2)]
LETTERS = " ABCDEFGHIJKLMNOPQRSTUVWXYZ"


def test_layered_codecs_are_registered():
    assert {"gray", "differential", "repeat<n>", "hamming74"} <= set(layer_names())
    for name, _ in LAYERED:
        base, layers = check_codec_spec(name)
        assert base in ("letters", "bytes") and len(layers) == 1


@pytest.mark.parametrize("name,radix", LAYERED)
def test_round_trip(name, radix):
    codec = get_codec(name, radix)
    text = LETTERS if name.startswith("letters") else "héllo, wörld ∑"
    symbols = codec.encode(text)
    assert symbols.min() >= 0 and symbols.max() < radix
    assert symbols.size == codec.digits_per_char * len(text.encode() if name.startswith(
        "bytes") else text)
    assert codec.decode(symbols) == text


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
