"""Stop signals (hgchan.signals), the parts that are plain functions: each signal's exit
code (128 + its number) and name, the one line a stopped command prints, and finding the
interrupt behind an error raised while handling it. The handlers themselves, in real
processes, are in tests/faults/test_signals.py. The module's state (the signals received,
the progress note) is swapped for fresh values per test."""

import signal

import pytest

from hgchan import signals
from hgchan.errors import Interrupted
from hgchan.signals import (
    STOP_SIGNALS,
    code_of,
    exit_code,
    interrupt_behind,
    progress,
    progress_note,
    signal_name,
    stopped_line,
)


@pytest.fixture(autouse=True)
def fresh_state(monkeypatch):
    monkeypatch.setattr(signals, "_received", [])
    monkeypatch.setattr(signals, "_note", [])


def test_codes_and_names_of_the_stop_signals():
    # the module's table: SIGINT 130, SIGTERM 143, SIGHUP 129, SIGQUIT 131
    table = {signal.SIGINT: 130, signal.SIGTERM: 143, signal.SIGHUP: 129,
             signal.SIGQUIT: 131}
    assert set(STOP_SIGNALS) == set(table)
    for s, code in table.items():
        assert exit_code(s) == code and signal_name(s) == s.name
    assert signal_name(200) == "signal 200"


def test_code_of_prefers_the_first_signal_received():
    assert code_of(KeyboardInterrupt()) == 130                  # Ctrl-C by default
    assert code_of(Interrupted("x", 143)) == 143                # its own code
    assert code_of(Interrupted("x", 2)) == 130                  # not a signal's code
    signals.received(signal.SIGTERM)
    signals.received(signal.SIGINT)                             # arrived while stopping
    assert code_of(KeyboardInterrupt()) == 143 and signals.last() == signal.SIGINT


def test_progress_keeps_the_latest_note():
    assert progress_note() is None
    progress("symbol 10 of 50")
    progress("symbol 20 of 50")
    assert progress_note() == "symbol 20 of 50"


def test_the_stopped_line_says_which_signal_and_how_far():
    line = stopped_line(KeyboardInterrupt())
    assert line.startswith("interrupted (SIGINT) while starting")
    assert line.endswith(" s)") and "(after " in line
    signals.received(signal.SIGTERM)
    progress("symbol 20 of 50")
    assert stopped_line(KeyboardInterrupt("in the sweep")).startswith(
        "interrupted (SIGTERM): in the sweep symbol 20 of 50 (after ")
    # a line that says how far it got already is left as it is
    done = "interrupted (SIGTERM) after 3 cells (1.0 s)"
    assert stopped_line(Interrupted(done, 143)) == done


def test_the_interrupt_behind_an_error():
    def raised_while_handling(inner, outer):
        try:
            try:
                raise inner
            except BaseException:
                raise outer
        except BaseException as err:
            return err

    stop = Interrupted("interrupted (SIGINT)", 130)
    err = raised_while_handling(stop, KeyError(1))
    assert interrupt_behind(err) is stop
    assert interrupt_behind(raised_while_handling(ValueError(), KeyError(1))) is None
    assert interrupt_behind(None) is None
    caused = RuntimeError("wrapped")
    caused.__cause__ = KeyboardInterrupt()
    assert isinstance(interrupt_behind(caused), KeyboardInterrupt)
    loop = ValueError("a")                                      # a cycle ends the search
    loop.__context__ = ValueError("b")
    loop.__context__.__context__ = loop
    assert interrupt_behind(loop) is None
