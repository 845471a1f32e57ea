"""The Python side of the integrator (hgchan.channel.integrator), the parts that need no
compiled model: the line a stopped run prints, the stop signals turned into a flag while
compiled code runs (a second Ctrl-C raising at once), and a stop during the set-up. Whole
runs through ChunkedRun are in test_receiver_record.py and the models' own tests."""

import os
import signal

import pytest

from hgchan import signals
from hgchan.channel.integrator import FAILURES, interrupt_flag, preparing, stopped_line
from hgchan.errors import Interrupted


@pytest.fixture(autouse=True)
def fresh_signals(monkeypatch):
    """The signals noted here must not reach the other tests' ``signals.code_of``."""
    monkeypatch.setattr(signals, "_received", [])


def test_the_stopped_line_by_hand():
    assert stopped_line(signal.SIGTERM, 123.4567, 2250.0, "symbol 3 of 9", 1.25) == (
        "interrupted (SIGTERM) at tau = 123.457 of 2250 (symbol 3 of 9, 1.2 s)")
    assert stopped_line(signal.SIGINT, 0.0, 10.0, "", 0.0) == (
        "interrupted (SIGINT) at tau = 0 of 10 (0.0 s)")


def test_failure_codes_have_a_message_each():
    assert sorted(FAILURES) == list(range(1, 8))
    assert FAILURES[2] == "step size underflow" and FAILURES[3] == "non-finite value"


def test_a_signal_sets_the_flag_and_a_second_ctrl_c_raises():
    before = signal.getsignal(signal.SIGTERM)
    with interrupt_flag() as flag:
        os.kill(os.getpid(), signal.SIGTERM)
        assert flag == [signal.SIGTERM]                  # noted, not raised
        with pytest.raises(KeyboardInterrupt):
            os.kill(os.getpid(), signal.SIGINT)          # the flag is up: raise at once
    assert signal.getsignal(signal.SIGTERM) is before    # the handlers are put back
    assert signals.last() == signal.SIGINT


def test_an_ignored_signal_stays_ignored():
    old = signal.signal(signal.SIGHUP, signal.SIG_IGN)
    try:
        with interrupt_flag() as flag:
            os.kill(os.getpid(), signal.SIGHUP)
            assert flag == []
        assert signal.getsignal(signal.SIGHUP) is signal.SIG_IGN
    finally:
        signal.signal(signal.SIGHUP, old)


def test_a_stop_while_preparing_says_so():
    with pytest.raises(Interrupted) as info:
        with preparing(2250.0, "the reduced model"):
            raise KeyboardInterrupt
    assert info.value.exit_code == 130
    assert str(info.value).startswith(
        "interrupted (SIGINT) at tau = 0 of 2250 (the reduced model, preparing, ")
    signals.received(signal.SIGTERM)
    with pytest.raises(Interrupted) as info:
        with preparing(10.0, "x"):
            raise KeyboardInterrupt
    assert info.value.exit_code == 143 and "(SIGTERM)" in str(info.value)
