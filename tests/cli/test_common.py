"""What the commands share (hgchan.cli.common): usage errors, ``python -m hgchan.cli``,
decoder names, and the helpers' doctests. Subprocesses where the console script's own
path (HgchanGroup.main, sys.exit) is what is tested."""

from __future__ import annotations

import doctest
import os
import subprocess
import sys

import pytest
from typer.testing import CliRunner

import hgchan.cli.common as common
import hgchan.decoder
from hgchan import __version__
from hgchan.cli import app

from _tree import SRC

runner = CliRunner()


def run_process(*args: str) -> subprocess.CompletedProcess:
    """``python -m hgchan.cli ARGS`` in a fresh process, as a user would run it."""
    env = {**os.environ, "PYTHONPATH": str(SRC), "COLUMNS": "100"}
    return subprocess.run([sys.executable, "-m", "hgchan.cli", *args], env=env,
                          capture_output=True, text=True, timeout=120)


def test_python_m_hgchan_cli_runs_every_command_group():
    for args in (["sweep", "--help"], ["send", "--help"], ["analyze", "locking", "--help"],
                 ["messages", "--help"]):
        out = run_process(*args)
        assert out.returncode == 0, (args, out.stderr)
        assert f"Usage: hgchan {' '.join(args[:-1])}" in out.stdout
    version = run_process("--version")
    assert (version.returncode, version.stdout.strip()) == (0, f"hgchan {__version__}")


@pytest.mark.parametrize("args, needles", [
    (["simulate", "--strain", "abc"], ["--strain", "'abc'", "hgchan simulate --help"]),
    (["simulate", "--strain=abc"], ["--strain", "'abc'"]),
    (["analyze", "locking", "--n", "many"], ["--n", "'many'"]),
    (["sweep", "--ci", "nope"], ["--ci", "'nope'", "wilson"]),
    (["send", "PRR", "--bogus"], ["--bogus"]),
    (["send", "PRR", "extra"], ["extra"]),
    (["scenes", "show"], ["Missing argument", "NAME|FILE"]),
    (["send"], ["TEXT", "--message"]),
    (["no-such-command"], ["no-such-command"]),
])
def test_usage_errors_are_one_plain_line_exit_2(args, needles):
    out = run_process(*args)
    assert out.returncode == 2, (out.returncode, out.stderr)
    assert out.stdout == ""
    lines = out.stderr.splitlines()
    assert len(lines) == 1, out.stderr  # no box, no "Usage:", no "Try ... for help"
    assert lines[0].startswith("error: ") and "╭" not in lines[0]
    for needle in needles:
        assert needle in lines[0], (needle, lines[0])


def test_usage_errors_through_the_test_runner_too():
    result = runner.invoke(app, ["simulate", "--strain", "abc"])
    assert result.exit_code == 2
    assert result.stderr.splitlines() == [
        "error: --strain: Input should be a valid number, unable to parse string as a "
        "number (got 'abc'); see 'hgchan simulate --help'"]


def test_decoder_names_follow_the_decoder_module():
    """One list: the registry's names when hgchan.decoder has one, else the names its
    lookup table knows (both read from hgchan.decoder, not from the CLI)."""
    names = common.decoder_names()
    if hasattr(hgchan.decoder, "decoder_names"):
        assert names == list(hgchan.decoder.decoder_names())
    else:
        assert sorted(names) == sorted(hgchan.decoder.DECODERS)
    for name in names:
        assert common.check_decoder(name) == name
    assert common.receiver_names()


def test_unknown_decoder_is_refused_with_the_known_names():
    for command in (["send", "PRR"], ["sweep"], ["compare-protocols", "paper-ternary"],
                    ["accuracy"]):
        result = runner.invoke(app, [*command, "--decoder", "bogus"])
        assert result.exit_code == 2, (command, result.output)
        assert result.stderr.splitlines() == [
            f"error: decoder: unknown decoder; known: {', '.join(common.decoder_names())} "
            "(got 'bogus')"]


def test_doctests_of_common():
    failures, tried = doctest.testmod(common)
    assert tried >= 3 and failures == 0


def _drive(callback, t_end=100.0):
    """A run's reports as the integrator gives them: partway, then at the end."""
    for t in (10.0, 50.0, t_end):
        callback(t, t_end)


def test_progress_bar_writes_nothing_where_stderr_is_not_a_terminal(capsys):
    """Issue 10: a transient rich bar ends with a lone "\\n" on a non-terminal stderr (a
    pipe, a file), so every run long enough to start the bar left a blank line there."""
    _drive(common.progress_callback("reduced model"))
    captured = capsys.readouterr()
    assert (captured.out, captured.err) == ("", "")


def test_progress_bar_is_drawn_on_a_terminal(monkeypatch):
    """The other side: on a terminal the bar is live (its label and tau reach stderr)."""
    import io

    from rich.console import Console

    screen = io.StringIO()
    monkeypatch.setattr(common, "console", lambda **_: Console(
        file=screen, force_terminal=True, width=80, color_system=None))
    _drive(common.progress_callback("reduced model"))
    assert "reduced model" in screen.getvalue()
