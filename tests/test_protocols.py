"""Tests of hgchan.protocols: validation, builtin files, TOML round trips, overrides."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydantic import ValidationError

from hgchan.encoding import ByteCodec, LetterCodec
from hgchan.errors import InputError, InvalidFields
from hgchan.protocols import (
    Protocol,
    builtin_protocol_dir,
    list_protocols,
    load_protocol,
    protocol_to_toml,
)

from pathlib import Path

# the repository's protocol files, listed independently of the loader
BUILTIN_NAMES = sorted(p.stem for p in (Path(__file__).parents[1] / "protocols").glob("*.toml"))
assert {"binary", "bytes-quaternary", "paper-ternary", "quaternary"} <= set(BUILTIN_NAMES)
TERNARY = dict(radix=3, levels=[0.0, 0.15, 0.3])


def only_error(err: ValidationError) -> dict:
    errors = err.errors()
    assert len(errors) == 1, errors
    return errors[0]


# --- the model ---------------------------------------------------------------------------

def test_defaults_and_derived_properties():
    p = Protocol(**TERNARY)
    assert (p.name, p.codec, p.dtau, p.guard, p.preamble) == ("custom", "letters", 250.0,
                                                             0.0, None)
    assert p.preamble_symbols == [0, 1, 2]
    assert p.bits_per_symbol == pytest.approx(math.log2(3))
    assert isinstance(p.codec_instance, LetterCodec) and p.codec_instance.radix == 3
    assert p.codec_instance is p.codec_instance


def test_encode_decode_through_protocol():
    p = Protocol(**TERNARY)
    assert p.encode("PRR").tolist() == [1, 2, 1, 2, 0, 0, 2, 0, 0]
    assert p.decode(np.array([1, 2, 1, 2, 0, 0, 2, 0, 0])) == "PRR"


def test_explicit_preamble_and_bytes_codec():
    p = Protocol(codec="bytes", radix=4, levels=[0, 0.1, 0.2, 0.3], preamble=[3, 0, 3])
    assert p.preamble_symbols == [3, 0, 3]
    assert isinstance(p.codec_instance, ByteCodec)
    assert Protocol(**TERNARY, preamble=[]).preamble_symbols == []


def test_frozen_and_hashable():
    p = Protocol(**TERNARY)
    with pytest.raises(ValidationError):
        p.dtau = 100.0  # type: ignore[misc]
    assert hash(p) == hash(Protocol(**TERNARY))
    assert p == Protocol(**TERNARY)
    assert p != Protocol(**TERNARY, dtau=100.0)


def test_every_field_documents_its_unit():
    for key, field in Protocol.model_fields.items():
        assert field.description, key
        assert field.description.endswith("]"), key
        assert "dimensionless" in field.description or "tau" in field.description, key


@pytest.mark.parametrize("levels, fragment", [
    ([0.0, 0.5, 1.0], "levels[2] = 1.0 must lie in [0, 1)"),
    ([-0.1, 0.1, 0.2], "levels[0] = -0.1 must lie in [0, 1)"),
    ([0.0, 0.2, 0.1], "levels must be strictly increasing (levels[2] = 0.1 <= levels[1] = 0.2)"),
    ([0.0, 0.2, 0.2], "levels[2] = 0.2 <= levels[1] = 0.2"),
    ([0.0, 0.2], "expected 3 levels"),
    ([0.0, 0.1, 0.2, 0.3], "expected 3 levels"),
    ([0.0, float("nan"), 0.2], "levels[1] = nan"),
])
def test_bad_levels(levels, fragment):
    with pytest.raises(ValidationError) as info:
        Protocol(radix=3, levels=levels)
    error = only_error(info.value)
    assert error["loc"] == ("levels",)
    assert fragment in error["msg"]


@pytest.mark.parametrize("changes, loc", [
    (dict(dtau=-1.0), ("dtau",)),
    (dict(dtau=0.0), ("dtau",)),
    (dict(dtau=float("inf")), ("dtau",)),
    (dict(guard=-5.0), ("guard",)),
    (dict(colour="red"), ("colour",)),
    (dict(radix=1, levels=[0.0]), ("radix",)),
    (dict(radix=37, levels=[i / 40 for i in range(37)]), ("radix",)),
    (dict(name=""), ("name",)),
])
def test_bad_fields(changes, loc):
    with pytest.raises(ValidationError) as info:
        Protocol(**{**TERNARY, **changes})
    assert only_error(info.value)["loc"] == loc


def test_unknown_key_is_rejected():
    with pytest.raises(ValidationError) as info:
        Protocol(**TERNARY, dtua=100.0)
    assert only_error(info.value)["type"] == "extra_forbidden"


def test_unknown_codec_lists_known():
    with pytest.raises(ValidationError) as info:
        Protocol(**TERNARY, codec="morse")
    error = only_error(info.value)
    assert error["loc"] == ("codec",)
    from hgchan.encoding import registered_codecs

    known = ", ".join(sorted(registered_codecs()))
    assert error["msg"] == f"unknown codec 'morse'; known: {known}"


@pytest.mark.parametrize("preamble, fragment", [([0, 1, 3], "preamble[2] = 3"),
                                                ([-1], "preamble[0] = -1")])
def test_preamble_out_of_range(preamble, fragment):
    with pytest.raises(ValidationError) as info:
        Protocol(**TERNARY, preamble=preamble)
    error = only_error(info.value)
    assert error["loc"] == ("preamble",)
    assert fragment in error["msg"] and "[0, 3)" in error["msg"]


def test_validation_error_has_title():
    with pytest.raises(ValidationError) as info:
        Protocol(radix=3, levels=[0.0])
    assert info.value.title == "protocol"


# --- builtin protocols -------------------------------------------------------------------

def test_builtin_dir_holds_the_protocol_files():
    folder = builtin_protocol_dir()
    assert folder.is_dir()
    assert sorted(p.stem for p in folder.glob("*.toml")) == BUILTIN_NAMES


def test_list_protocols_sorted_by_name():
    assert [p.name for p in list_protocols()] == BUILTIN_NAMES


def test_paper_ternary_is_the_papers_protocol():
    p = load_protocol("paper-ternary")
    assert (p.codec, p.radix, p.levels, p.dtau, p.guard) == ("letters", 3, [0.0, 0.2, 0.4],
                                                             250.0, 0.0)
    assert p.encode("PRR").tolist() == [1, 2, 1, 2, 0, 0, 2, 0, 0]


@pytest.mark.parametrize("name", BUILTIN_NAMES)
def test_builtin_loads_round_trips_and_codes(name, tmp_path):
    p = load_protocol(name)
    assert p.name == name
    assert p.description
    path = tmp_path / f"{name}.toml"
    path.write_text(protocol_to_toml(p), encoding="utf-8")
    assert load_protocol(path) == p
    assert load_protocol(str(path)) == p
    for text in ("PRR", "HELLO WORLD"):
        symbols = p.encode(text)
        assert symbols.max() < p.radix
        assert p.decode(symbols) == text


def test_toml_comments_each_key():
    text = protocol_to_toml(load_protocol("binary"))
    lines = text.splitlines()
    for key, field in Protocol.model_fields.items():
        prefix = f"{key} = " if key != "preamble" else "# preamble = "
        (k,) = [i for i, line in enumerate(lines) if line.startswith(prefix)]
        assert lines[k - 1] == f"# {field.description}"


def test_round_trip_awkward_values(tmp_path):
    p = Protocol(name="odd \"name\"\\", description="tabs\tnewline\nunicode é ☃ \x7f \x01",
                 codec="bytes", radix=5, levels=[0.0, 1e-5, 0.1 + 0.2, 0.5, 0.999999],
                 dtau=1.000001, guard=12.5, preamble=[4, 0, 4])
    path = tmp_path / "odd.toml"
    path.write_text(protocol_to_toml(p), encoding="utf-8")
    assert load_protocol(path) == p


# --- load_protocol -----------------------------------------------------------------------

def test_overrides_merge_before_validation():
    p = load_protocol("paper-ternary", {"dtau": 400.0, "guard": 20.0})
    assert (p.dtau, p.guard, p.levels) == (400.0, 20.0, [0.0, 0.2, 0.4])
    q = load_protocol("binary", {"radix": 3, "levels": [0.0, 0.1, 0.2]})
    assert q.radix == 3 and q.encode("P").tolist() == [1, 2, 1]


def test_bad_override_raises_an_input_error_naming_the_field():
    """pydantic's ValidationError reached the Python user raw; it is an InputError (its
    subclass InvalidFields) naming the field and the value, one line each for the CLI."""
    with pytest.raises(InvalidFields) as info:
        load_protocol("paper-ternary", {"radix": 4})
    assert info.value.field == "protocol.levels" and info.value.value == [0.0, 0.2, 0.4]
    assert len(info.value.lines) == 1
    with pytest.raises(InvalidFields) as info:
        load_protocol("paper-ternary", {"speed": 1})
    assert info.value.field == "protocol.speed" and info.value.value == 1


def test_replace_validates_and_names_the_field():
    p = load_protocol("paper-ternary")
    assert p.replace(dtau=60).dtau == 60 and p.replace(dtau=60).levels == p.levels
    with pytest.raises(InvalidFields) as info:
        p.replace(dtau=-1, guard="x")
    err = info.value
    assert isinstance(err, InputError) and (err.field, err.value) == ("protocol.dtau", -1)
    assert "also refused: protocol.guard" in err.message and len(err.lines) == 2
    assert str(err).startswith("protocol.dtau: ") and str(err).endswith("(got -1)")


def test_overrides_must_be_a_dict():
    with pytest.raises(InputError) as info:
        load_protocol("binary", [("dtau", 1.0)])  # type: ignore[arg-type]
    assert info.value.field == "overrides"


def test_unknown_protocol_name_lists_known():
    with pytest.raises(InputError) as info:
        load_protocol("paper-quinary")
    assert info.value.field == "protocol"
    assert info.value.value == "paper-quinary"
    assert "unknown protocol; known: " + ", ".join(BUILTIN_NAMES) in str(info.value)


def test_name_cannot_escape_builtin_dir():
    with pytest.raises(InputError, match="unknown protocol"):
        load_protocol("../protocols/binary")


def test_missing_toml_file(tmp_path):
    with pytest.raises(InputError) as info:
        load_protocol(tmp_path / "nope.toml")
    assert info.value.field == "protocol"
    assert "no such file" in str(info.value)


def test_malformed_toml(tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text("radix = 3\nlevels = [0.0, 0.1\n", encoding="utf-8")
    with pytest.raises(InputError) as info:
        load_protocol(path)
    assert info.value.field == "protocol"
    assert info.value.value == str(path)
    assert "is not valid TOML: " in str(info.value)


def test_invalid_values_in_file(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('radix = 2\nlevels = [0.3, 0.0]\n', encoding="utf-8")
    with pytest.raises(InvalidFields) as info:
        load_protocol(path)
    assert len(info.value.lines) == 1 and info.value.field == "protocol.levels"
    assert "strictly increasing" in info.value.message


def test_file_without_name_is_custom(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text("radix = 2\nlevels = [0.0, 0.2]\n", encoding="utf-8")
    p = load_protocol(path)
    assert (p.name, p.codec, p.dtau) == ("custom", "letters", 250.0)


def test_a_level_out_of_range_gets_the_reason_of_its_side():
    """Issue 10, item 11: a negative level was told "E = 1 would compress the sender
    gel"; each side of [0, 1) now has its own reason."""
    from hgchan.protocols import load_protocol

    with pytest.raises(InvalidFields, match="E >= 0") as below:
        load_protocol("paper-ternary", {"levels": [-0.1, 0.2, 0.4]})
    assert "would compress" not in str(below.value)
    with pytest.raises(InvalidFields, match="E = 1 would compress"):
        load_protocol("paper-ternary", {"levels": [0.0, 0.2, 1.0]})


@pytest.mark.parametrize("noise, symbols", [
    (0.0, 1000), pytest.param(0.05, 5000, marks=pytest.mark.slow)])
def test_more_bits_per_tau_where_capacity_has_room(noise, symbols):
    """Issue 20 item 8: the octal protocol (3 bits per 50 tau, 0.06 bit/tau with the tail
    slot) through the sweep path decodes without error, counted against the sent random
    symbols; with 5000 symbols the upper 95 % bound of the SER is below 1e-3."""
    import hgchan

    table = hgchan.sweep({"dtau": [50.0]}, protocol="octal", receiver="crossing-times",
                         decoder="viterbi", max_symbols=symbols, batch=500,
                         measurement_noise=noise)
    cell = table.iloc[0]
    assert cell["symbols"] == symbols and cell["errors"] == 0
    if symbols >= 5000:
        assert cell["ser_high"] < 1e-3
    protocol = hgchan.load_protocol("octal")
    assert protocol.bits_per_symbol / protocol.dtau * 500 / 501 > 0.05
