"""One-file extensions: a receiver and a decoder defined here, used by name in the link.

The two subclasses below are all it takes: defining them registers them, and
:func:`hgchan.link.send` runs the paper's "PRR" through the reduced channel with them.
"""

from __future__ import annotations

import numpy as np
import pytest

from hgchan.decoder import DecodedSymbols, Decoder, FormulaDecoder, decoder_names
from hgchan.errors import InputError
from hgchan.link import send
from hgchan.protocols import load_protocol
from hgchan.receiver import Receiver, WindowPeriod, WindowPeriods, receiver_names
from hgchan.scenes import load_scene


def _define_toys() -> tuple[type, type]:
    """Define (and so register) the toy receiver and decoder. The module's fixture calls
    it at run time, not at import: defined at import, the toys joined the registries while
    pytest collected, and a later module's contract tests, parametrised over every
    registered name, ran them through checks they were never meant to pass (``pytest
    tests/test_link.py tests/receiver``: test-mid-level failed
    test_periods_that_disagree_are_never_ok). The fixture takes them out again."""

    class MidLevelReceiver(Receiver):
        """Periods between upward crossings of the record's mid-level (max + min) / 2."""

        name = "test-mid-level"

        def measure(self, t, w, windows):
            d = w - 0.5 * (w.max() + w.min())
            j = np.flatnonzero((d[:-1] < 0) & (d[1:] >= 0))
            up = t[j] + (t[j + 1] - t[j]) * (-d[j] / (d[j + 1] - d[j]))
            out = []
            for k, (a, b) in enumerate(windows):
                c = up[(up >= a) & (up < b)]
                p = np.diff(c)
                used = p[self.settle_periods:] if p.size > self.settle_periods else p
                period = float(np.median(used)) if used.size else float("nan")
                status = "ok" if p.size > self.settle_periods else (
                    "unsettled" if p.size else "no-oscillation")
                out.append(WindowPeriod(k, a, b, c, p, used, period, float("nan"), status))
            return WindowPeriods(out)

    class NearestLogPeriodDecoder(Decoder):
        """The level whose strong-coupling period is nearest in log T."""

        name = "test-nearest-log-period"

        def decode(self, periods, n_preamble=0):
            T = np.asarray(periods.periods, dtype=float)[n_preamble:]
            formula = FormulaDecoder(self.scene, self.protocol)
            ref = np.array([formula.period_of_strain(E) for E in self.levels])
            ok = np.isfinite(T)
            symbols = np.full(T.shape, -1)
            symbols[ok] = np.argmin(np.abs(np.log(T[ok, None] / ref[None, :])), axis=1)
            strain = np.where(ok, self.levels[np.maximum(symbols, 0)], np.nan)
            return DecodedSymbols(symbols, strain, T, ref)

    return MidLevelReceiver, NearestLogPeriodDecoder


@pytest.fixture(autouse=True, scope="module")
def toys():
    from hgchan.decoder import base as decoder_base
    from hgchan.receiver import base as receiver_base

    rx, dec = _define_toys()
    yield rx, dec
    receiver_base._REGISTRY.pop(rx.name, None)
    decoder_base._REGISTRY.pop(dec.name, None)


def test_toy_receiver_and_decoder_are_registered_by_defining_them():
    assert "test-mid-level" in receiver_names()
    assert "test-nearest-log-period" in decoder_names()


def test_prr_through_the_channel_with_the_toy_receiver_and_decoder():
    tx = send("PRR", load_scene("paper-send-signal"), load_protocol("paper-ternary"),
              receiver="test-mid-level", decoder="test-nearest-log-period",
              rtol=1e-5, atol=1e-8)
    assert tx.decoded_text == "PRR"
    # the paper's code for PRR: P = 16 = 121, R = 18 = 200 in ternary
    assert tx.decoded.symbols.tolist() == [1, 2, 1, 2, 0, 0, 2, 0, 0]
    assert tx.receiver == "test-mid-level" and tx.to_dict()["receiver"] == "test-mid-level"
    assert tx.window_periods.status == ["ok"] * 9


def test_unknown_receiver_fails_before_the_channel_runs():
    with pytest.raises(InputError, match="unknown receiver"):
        send("PRR", load_scene("paper-send-signal"), load_protocol("paper-ternary"),
             receiver="psychic")


@pytest.mark.parametrize("decoder", ["formula", "viterbi"])
def test_no_wrong_window_is_reported_ok_in_the_issues_reproducer(decoder):
    """Issue 20: "PRR" at dtau = 60 with 5 % measurement noise through crossing-times gave
    '?UR' with wrong windows flagged "ok" (8 over 8 seeds). Against the sent symbols: every
    wrong decision of seeds 1..8 is now flagged (status not "ok"), and each window's
    confidence lies in [0, 1]."""
    scene = load_scene("paper-send-signal", {"measurement_noise": 0.05})
    protocol = load_protocol("paper-ternary", {"dtau": 60.0})
    wrong = unflagged = 0
    for seed in range(1, 9):
        tx = send("PRR", scene.replace(seed=seed), protocol, decoder=decoder,
                  receiver="crossing-times")
        bad = tx.decoded.symbols != tx.sent_symbols
        wrong += int(bad.sum())
        unflagged += int(np.sum(bad & ~tx.flagged))
        c = tx.decoded.confidence
        assert c.shape == tx.sent_symbols.shape and np.all((c >= 0) & (c <= 1))
        rows = tx.to_dict()["windows"]
        assert [r["status"] for r in rows] == tx.status
    assert unflagged == 0
    if decoder == "formula":
        assert wrong > 0  # the case still has errors to flag (10 when written)


def test_decision_status_follows_its_rules_window_by_window():
    """hgchan.link.decision_status, each rule of its docstring on its own window (the
    statuses expected are those rules applied by hand). Found by the mutation exercise
    (docs/testing.md #35): an erasure that kept an "ok" status passed every link and
    decoder test."""
    from hgchan.link import decision_status

    def window(k, status):
        return WindowPeriod(k, 10.0 * k, 10.0 * k + 10, np.empty(0), np.empty(0),
                            np.empty(0), 40.0, 0.1, status)

    before = ["ok", "ok", "ok", "unsettled", "unsettled", "inconsistent"]
    periods = WindowPeriods([window(0, "ok"), *(window(k + 1, s) for k, s in
                                                enumerate(before))])
    symbols = [-1, 1, 2, 0, -1, 1]       # the first window (index 0) is not a decision
    confidence = [0.0, 0.2, 0.9, 0.9, 0.0, 0.9]
    after = decision_status(periods, symbols, confidence, 0.5, first=1)
    assert [w.status for w in after.windows] == [
        "ok",            # before first: untouched
        "uncertain",     # an erasure of an ok window
        "uncertain",     # confidence 0.2 below 0.5
        "ok",            # a confident decision keeps the receiver's status
        "unsettled",     # ... also when it is not ok (window_status)
        "unsettled",     # an erasure keeps a status that is not ok
        "inconsistent"]  # confident: the receiver's status
    by_events = decision_status(periods, symbols, confidence, 0.5, first=1,
                                window_status=False)
    assert [w.status for w in by_events.windows][3:] == [
        "ok", "ok", "unsettled",         # a decision from events does not use the period,
        "uncertain"]                     # but "inconsistent" doubles the threshold: 0.9 < 1
    assert [w.status for w in periods.windows] == ["ok", *before]  # a new object


def test_an_inconsistent_window_doubles_an_event_decoders_threshold():
    """decision_status with threshold 0.2 on three receiver-"inconsistent" windows and one
    "ok" window, decided from events: confidence 0.3 is below 2 x 0.2 (uncertain), 0.45
    and 0.4 are not (ok; 0.4 is the boundary, not below it), and the ok window's 0.3
    keeps the plain threshold (ok)."""
    from hgchan.link import INCONSISTENT_FACTOR, decision_status

    assert INCONSISTENT_FACTOR == 2.0
    windows = [WindowPeriod(k, 10.0 * k, 10.0 * k + 10, np.empty(0), np.empty(0),
                            np.empty(0), 40.0, 0.1, s)
               for k, s in enumerate(["inconsistent", "inconsistent", "inconsistent", "ok"])]
    got = decision_status(WindowPeriods(windows), [1, 1, 1, 1], [0.3, 0.45, 0.4, 0.3], 0.2,
                          window_status=False)
    assert [w.status for w in got.windows] == ["uncertain", "ok", "ok", "ok"]


def test_a_receiver_the_message_does_not_reach_calls_no_window_ok():
    """At Q = 0.003 the receiver keeps its own period (about 46 tau) whatever the sender
    plays: the calibrated decoder learns three levels within 0.4 % of each other in log T
    from the preamble and decodes most symbols wrong. No window may then be "ok", and the
    run says why (before, two wrong windows had confidences of 0.67 and 0.96, "ok")."""
    tx = send("PRR", load_scene("paper-send-signal").replace(Q=0.003),
              load_protocol("paper-ternary"), decoder="calibrated")
    assert tx.symbol_errors > 0
    assert all(s != "ok" for s in tx.status)
    assert any("cannot tell them apart" in w for w in tx.warnings), tx.warnings
