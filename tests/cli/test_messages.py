"""``hgchan messages list|show`` and ``--message NAME|FILE`` on the commands that send text."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from hgchan.cli import app
from hgchan.messages import list_messages

runner = CliRunner()


def run(*args: str):
    return runner.invoke(app, list(args))


def one_line_error(result, *needles: str) -> str:
    assert result.exit_code == 2, (result.exit_code, result.output)
    assert result.stdout == ""
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    for needle in needles:
        assert needle in lines[0], (needle, lines[0])
    return lines[0]


def test_messages_list_shows_every_builtin():
    result = runner.invoke(app, ["messages", "list"], env={"COLUMNS": "200"})
    assert result.exit_code == 0, result.output
    builtins = list_messages()
    assert "prr" in [m.name for m in builtins]
    for m in builtins:  # (descriptions may fold in a narrow table: names only)
        assert m.name in result.stdout
    assert "the paper's send-signal message" in result.stdout  # messages/prr.toml


def test_messages_show_prints_the_text(tmp_path):
    result = run("messages", "show", "prr")
    assert result.exit_code == 0, result.output
    assert result.stdout == "PRR\n"  # messages/prr.toml: the paper's send-signal text
    path = tmp_path / "note.txt"
    path.write_text("HELLO THERE\n", encoding="utf-8")
    shown = run("messages", "show", str(path))
    assert shown.stdout == "HELLO THERE\n"  # the trailing newline is the file's, stripped once
    one_line_error(run("messages", "show", "no-such-message"), "message",
                   "'no-such-message'", "prr")


def test_send_message_by_name_and_by_file(tmp_path):
    by_name = run("send", "--message", "prr", "--json")
    assert by_name.exit_code == 0, by_name.output
    data = json.loads(by_name.stdout)
    assert data["text"] == "PRR" and data["decoded_text"] == "PRR"
    # P = 16 = 121 and R = 18 = 200 in base 3 (letters A = 1 .. Z = 26, space 0)
    assert data["symbols"] == [1, 2, 1, 2, 0, 0, 2, 0, 0]

    path = tmp_path / "hi.txt"
    path.write_text("HI\n", encoding="utf-8")
    by_file = run("send", "-m", str(path), "--json")
    assert by_file.exit_code == 0, by_file.output
    data = json.loads(by_file.stdout)
    # H = 8 = 022 and I = 9 = 100 in base 3
    assert data["text"] == "HI" and data["symbols"] == [0, 2, 2, 1, 0, 0]


@pytest.mark.parametrize("command", [["send"], ["accuracy", "--no-full"],
                                     ["error-budget"]])
def test_text_and_message_are_exclusive(command):
    one_line_error(run(*command, "PRR", "--message", "prr"), "message", "TEXT",
                   "exactly one")
    one_line_error(run(*command, "--message", "nope"), "message", "'nope'")


def test_an_empty_message_file_is_refused(tmp_path):
    path = tmp_path / "empty.txt"
    path.write_text("\n", encoding="utf-8")
    one_line_error(run("send", "--message", str(path)), "message", "empty")


def test_send_without_text_or_message():
    one_line_error(run("send"), "TEXT", "--message")
