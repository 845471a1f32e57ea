"""Round-trip honesty: through an ideal channel (the symbols decoded as sent) every built-in
protocol returns the text, or refuses it up front naming the character it cannot carry.
The letters codec carries upper case: it returns the text upper-cased, and says so
(``Codec.carried``); nothing else may change. A run whose text does not come back is never
ok."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hgchan.errors import InputError
from hgchan.link import decode_text
from hgchan.protocols import list_protocols, load_protocol

PROTOCOLS = {p.name: p for p in list_protocols()}


@pytest.mark.parametrize("name", sorted(PROTOCOLS))
@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(text=st.text(alphabet=st.characters(blacklist_categories=("Cs",)), min_size=1,
                    max_size=12))
def test_round_trip_or_a_refusal_naming_the_character(name, text):
    protocol = PROTOCOLS[name]
    try:
        symbols = protocol.encode(text)
    except InputError as err:
        assert err.field.startswith("text")
        bad = [c for c in text if c not in " ABCDEFGHIJKLMNOPQRSTUVWXYZ"]
        assert bad and any(repr(c)[1:-1] in str(err) or c in str(err) for c in bad)
        return
    # (encode accepted it, so a letters text is ASCII letters and spaces only)
    expected = text.upper() if protocol.codec.split("+")[0] == "letters" else text
    assert protocol.codec_instance.carried(text) == expected
    assert decode_text(protocol, symbols) == expected


def test_multibyte_characters_survive_the_bytes_codec():
    protocol = load_protocol("bytes-quaternary")
    for text in ("Ü", "日本語", "emoji 🧪 ok", "ÄÖÜß"):
        assert decode_text(protocol, protocol.encode(text)) == text


def test_a_run_whose_text_does_not_come_back_is_not_ok():
    from hgchan.link import Transmission

    class Fake:  # the fields ok reads
        text, decoded_text = "Ü", "��"
        symbol_errors = 0

    assert Transmission.ok.fget(Fake()) is False
