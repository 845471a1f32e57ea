"""hgchan.messages: the built-in sample texts and user text files."""

from __future__ import annotations

import doctest
import string
from pathlib import Path

import pytest

import hgchan.messages
from hgchan.encoding import get_codec
from hgchan.errors import InputError
from hgchan.messages import Message, list_messages, load_message

REPO = Path(__file__).resolve().parents[1]
#: the letters codec's alphabet, written out here: space and A-Z, values 0..26 (the paper)
ALPHABET = " " + string.ascii_uppercase


def test_doctests():
    result = doctest.testmod(hgchan.messages)
    assert result.attempted > 0 and result.failed == 0


def test_list_messages_matches_the_folder():
    messages = list_messages()
    assert [m.name for m in messages] == sorted(p.stem for p in (REPO / "messages").glob("*.toml"))
    assert {"prr", "hello-world", "pangram", "utf8", "long"} <= {m.name for m in messages}
    for m in messages:
        assert isinstance(m, Message)
        assert m.description and m.text, m.name
        assert m.path.name == f"{m.name}.toml"  # the repository's file or its wheel copy
        assert m.path.read_bytes() == (REPO / "messages" / f"{m.name}.toml").read_bytes()
        assert load_message(m.name) == m.text


def test_the_papers_message_and_hello_world():
    assert load_message("prr") == "PRR"
    assert load_message("hello-world") == "HELLO WORLD"


def test_pangram_covers_all_27_letter_values():
    text = load_message("pangram")
    assert set(text) == set(ALPHABET)
    # radix 27: one symbol per character, so the symbols are the letter values themselves
    assert set(get_codec("letters", 27).encode(text).tolist()) == set(range(27))
    # ternary (the paper's): three digits per character, most significant first
    digits = get_codec("letters", 3).encode(text).reshape(-1, 3)
    assert set((9 * digits[:, 0] + 3 * digits[:, 1] + digits[:, 2]).tolist()) == set(range(27))


def test_utf8_text_is_non_ascii_and_round_trips_through_bytes():
    text = load_message("utf8")
    assert any(ord(ch) > 127 for ch in text)
    assert len(text.encode("utf-8")) > len(text)  # some characters take several bytes
    codec = get_codec("bytes", 4)
    symbols = codec.encode(text)
    assert len(symbols) == 4 * len(text.encode("utf-8"))  # 256 values = 4 quaternary digits
    assert codec.decode(symbols) == text
    with pytest.raises(InputError):
        get_codec("letters", 3).encode(text)


def test_long_text_is_long_and_in_the_letters_alphabet():
    text = load_message("long")
    assert len(text) >= 2000
    assert set(text) <= set(ALPHABET)
    codec = get_codec("letters", 3)
    symbols = codec.encode(text)
    assert len(symbols) == 3 * len(text)
    assert codec.decode(symbols) == text


def test_text_file_read_whole_with_trailing_newlines_stripped(tmp_path):
    path = tmp_path / "msg.txt"
    path.write_bytes(b"HELLO\nWORLD \r\n\n")
    assert load_message(str(path)) == "HELLO\nWORLD "
    path.write_text("Zürich ☃", encoding="utf-8")
    assert load_message(str(path)) == "Zürich ☃"


def test_builtin_name_wins_over_a_file_of_that_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("prr").write_text("NOT THIS")
    assert load_message("prr") == "PRR"
    assert load_message("./prr") == "NOT THIS"


def test_non_utf8_file_names_message(tmp_path):
    path = tmp_path / "latin1.txt"
    path.write_bytes("Grüße".encode("latin-1"))
    with pytest.raises(InputError, match="UTF-8") as info:
        load_message(str(path))
    assert info.value.field == "message" and info.value.value == str(path)
    assert str(info.value).startswith("message: ")


@pytest.mark.parametrize("make,reason", [
    (lambda d: str(d / "missing.txt"), "unknown message"),
    (lambda d: str(d), "cannot be read"),
    (lambda d: (d / "empty.txt").write_text("\n") and str(d / "empty.txt"), "is empty"),
])
def test_bad_names_and_files_name_message(tmp_path, make, reason):
    value = make(tmp_path)
    with pytest.raises(InputError, match=reason) as info:
        load_message(value)
    assert info.value.field == "message" and info.value.value == value


def test_unknown_name_lists_the_builtins():
    with pytest.raises(InputError, match="prr") as info:
        load_message("PRR!")
    assert info.value.field == "message"


def test_malformed_builtin_file_is_reported(tmp_path, monkeypatch):
    bad = tmp_path / "bad.toml"
    bad.write_text('description = "x"\ntext = "A"\nextra = 1\n')
    monkeypatch.setattr(hgchan.messages, "builtin_paths", lambda kind: {"bad": bad})
    with pytest.raises(InputError, match="extra") as info:
        list_messages()
    assert info.value.field == "message" and info.value.value == str(bad)
