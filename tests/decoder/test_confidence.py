"""Per-decision confidence: the geometric margin, the posterior margin, the forward-backward
posteriors of the viterbi decoder, and the decoder's tail slot.

Expected values come from the definitions (hgchan.decoder.base docstring), from brute-force
enumeration of every symbol sequence, or from the true sent symbols.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from hgchan.decoder import make_decoder
from hgchan.decoder.base import nearest_margin, posterior_margin
from hgchan.decoder.viterbi import symbol_posteriors
from hgchan.protocols import load_protocol
from hgchan.scenes import load_scene


def test_geometric_margin_from_its_definition():
    levels = [0.0, 0.2, 0.4]
    # at a level 1; a quarter of the way to the next 0.5 (h = 0.1, distance 0.05); at the
    # boundary 0; outside the outermost level the inner half-gap is the scale (0.05 out:
    # 0.5, 0.1 or more out: 0); an erasure 0; the middle level both sides
    x = [0.0, 0.05, 0.1, -0.05, 0.45, -0.3, 0.7, np.nan, 0.17, 0.23]
    assert nearest_margin(x, levels) == pytest.approx([1, 0.5, 0, 0.5, 0.5, 0, 0, 0, 0.7,
                                                       0.7])
    # uneven spacing: h is half the gap on the side of x
    assert nearest_margin([0.3, 0.6], [0.0, 0.2, 1.0]) == pytest.approx([1 - 0.1 / 0.4,
                                                                        1 - 0.4 / 0.4])


def test_posterior_margin_of_the_decided_symbol():
    p = np.array([[0.7, 0.2, 0.1], [0.2, 0.5, 0.3], [0.3, 0.3, 0.4]])
    assert posterior_margin(np.log(p) + 5.0, [0, 1, 0]) == pytest.approx([0.5, 0.2, 0.0])
    assert posterior_margin(np.log(p), [-1, 1, 2]) == pytest.approx([0.0, 0.2, 0.1])


def test_forward_backward_equals_brute_force_marginals():
    """P(b_k = b) by summing exp(-total cost) over all r^n paths from the start state."""
    rng = np.random.default_rng(3)
    n, r, start = 5, 3, 1
    cost = rng.exponential(1.0, (n, r, r))
    marg = np.zeros((n, r))
    for path in itertools.product(range(r), repeat=n):
        prev = (start,) + path[:-1]
        w = np.exp(-sum(cost[k, prev[k], path[k]] for k in range(n)))
        for k, b in enumerate(path):
            marg[k, b] += w
    marg /= marg.sum(axis=1, keepdims=True)
    p = np.exp(symbol_posteriors(cost, start))
    assert p / p.sum(axis=1, keepdims=True) == pytest.approx(marg, rel=1e-12)


def test_forward_backward_with_a_forbidden_state():
    """An infinite cost (the tail's known state) gets probability 0, and the rest is the
    brute-force sum over the allowed paths."""
    cost = np.zeros((2, 2, 2))
    cost[1, :, 1] = np.inf
    cost[0, 0, 1] = np.log(3.0)  # from start 0: b_0 = 0 three times as likely as 1
    p = np.exp(symbol_posteriors(cost, 0))
    p /= p.sum(axis=1, keepdims=True)
    assert p == pytest.approx(np.array([[0.75, 0.25], [1.0, 0.0]]))


@pytest.fixture(scope="module")
def scene():
    return load_scene("paper-send-signal")


class Periods:
    def __init__(self, periods):
        self.periods = np.asarray(periods, dtype=float)


def test_formula_confidence_at_a_level_and_at_a_boundary(scene):
    """The formula decoder inverts T(E): its own period at a level gives margin 1, at the
    strain half-way between two levels margin 0 (to the inversion's accuracy)."""
    protocol = load_protocol("paper-ternary")
    dec = make_decoder("formula", scene, protocol)
    T = [dec.period_of_strain(E) for E in (0.0, 0.2, 0.4, 0.1, 0.3, 0.05)]
    out = dec.decode(Periods(T + [np.nan]))
    assert out.confidence[:3] == pytest.approx(1.0, abs=1e-6)
    assert out.confidence[3:5] == pytest.approx(0.0, abs=1e-6)
    assert out.confidence[5] == pytest.approx(0.5, abs=1e-6)
    assert dec.confidences(out)[6] == 0.0 and out.symbols[6] == -1


def test_calibrated_confidence_between_the_learned_periods(scene):
    """Preamble periods 50, 40, 30 for the levels; log-period margins from those."""
    protocol = load_protocol("paper-ternary")
    dec = make_decoder("calibrated", scene, protocol)
    learned = {0: 50.0, 1: 40.0, 2: 30.0}
    pre = [learned[s] for s in protocol.preamble_symbols]
    mid = float(np.sqrt(50.0 * 40.0))  # half-way in log T
    out = dec.decode(Periods(pre + [50.0, mid, 30.0]), len(pre))
    assert out.confidence == pytest.approx([1.0, 0.0, 1.0], abs=1e-12)


def test_viterbi_asks_for_a_tail_slot_only_below_two_periods(scene):
    # formula period at E = 0 is 52.2 tau on this scene: below 104.4 one slot at the
    # highest level, above none
    assert make_decoder("viterbi", scene, load_protocol(
        "paper-ternary", {"dtau": 60.0})).tail_symbols() == [2]
    assert make_decoder("viterbi", scene, load_protocol(
        "paper-ternary", {"dtau": 120.0})).tail_symbols() == []
    assert make_decoder("template", scene, load_protocol(
        "paper-ternary", {"dtau": 60.0})).tail_symbols() == []


def test_a_wrong_tail_count_is_refused(scene):
    from hgchan.errors import InputError

    dec = make_decoder("viterbi", scene, load_protocol("paper-ternary", {"dtau": 40.0}))
    pre = dec.preamble_symbols()
    with pytest.raises(InputError) as info:
        dec.decode(Periods([40.0] * (len(pre) + 3)), len(pre), 2)
    assert info.value.field == "decoder"


@pytest.mark.slow
def test_the_tail_slot_ends_the_tail_loss(scene, monkeypatch):
    """Delta tau = 40 < T(E = 0) = 56.6: the last window can hold no crossing. Over the
    first 12 random 12-symbol messages, with the tail every last symbol decodes to the sent
    one; without it (the control) at least one is erased (seed 8: measured when written)."""
    from hgchan.decoder.viterbi import ViterbiDecoder
    from hgchan.link import send_symbols

    protocol = load_protocol("paper-ternary", {"dtau": 40.0})
    messages = [np.random.default_rng(s).integers(0, 3, 12) for s in range(12)]
    with_tail = [send_symbols(m, scene, protocol, decoder="viterbi",
                              receiver="crossing-times") for m in messages]
    assert all(tx.tail == 1 and tx.schedule.n_slots == tx.schedule.preamble + 13
               for tx in with_tail)
    assert [tx.decoded.symbols.tolist() for tx in with_tail] == [m.tolist() for m in messages]
    monkeypatch.setattr(ViterbiDecoder, "tail_symbols", lambda self: [])
    without = [send_symbols(m, scene, protocol, decoder="viterbi",
                            receiver="crossing-times").decoded.symbols[-1] for m in messages]
    assert -1 in without


def test_confidence_fit_test_for_few_terms_tempered_margin_for_many(scene):
    """Two windows, each decided 0 over 1 at costs 10 against 12 (window 0, one term) and
    10 against 40 (window 1, eight terms). Window 0: margin tanh(1) = 0.762 times the
    chance of so bad a fit of one term, Q(1/2, 10) = erfc(sqrt(10)) = 7.7e-6. Window 1:
    its costs divided by s = 10 / median cost of eight terms (gammainccinv(4, 1/2) =
    3.672), margin tanh(30 / (2 s)) = 0.9966; the fit test alone would give Q(4, 10) =
    0.0103 and flag a decision that 30 cost units separate."""
    import math

    from scipy.special import gammainccinv

    dec = make_decoder("template", scene, load_protocol("paper-ternary"))
    cost = np.zeros((2, 3, 3))
    cost[:, :, 0], cost[:, :, 1], cost[:, :, 2] = 10.0, 12.0, 100.0
    cost[1, :, 1] = 40.0
    symbols, log_p = dec.decide_soft(cost, 0)
    assert symbols.tolist() == [0, 0]
    c = dec.confidence(cost, cost, log_p, symbols, 0, np.array([1, 8]))
    assert c[0] == pytest.approx(math.tanh(1.0) * math.erfc(math.sqrt(10.0)), rel=1e-6)
    s = 10.0 / gammainccinv(4.0, 0.5)
    assert c[1] == pytest.approx(math.tanh(30.0 / (2 * s)), rel=1e-6)
    assert c[0] < 1e-5 and c[1] > 0.99


def _noisy_record(monkeypatch, n=1050):
    """The crossing-times receiver's windows of the stored noisy transmission
    (``data/noisy_crossings.npz``, made by ``data/record.py``: 10 % camera noise, dtau 250,
    2000 symbols of seed 10, scene seed 0), the first ``n`` message windows: the
    receiver's own code judges them, fed the stored crossings (no candidate rejected)."""
    from pathlib import Path

    from hgchan.receiver import crossing_times, make_receiver

    with np.load(Path(__file__).resolve().parent / "data" / "noisy_crossings.npz") as f:
        steps = np.cumsum(np.r_[int(f["first"]), f["steps"].astype(np.int64)])
        crossings, mean_window, symbols = steps / 1000.0, float(f["mean_window"]), \
            f["symbols"].astype(int)[:n]
    monkeypatch.setattr(crossing_times, "trigger_crossings",
                        lambda t, w: (crossings, mean_window, crossings))
    protocol = load_protocol("paper-ternary", {"dtau": 250})
    pre = len(make_decoder("template", load_scene("paper-send-signal"),
                           protocol).preamble_symbols())
    windows = 250.0 * (np.arange(pre + symbols.size)[:, None] + np.array([0.0, 1.0]))
    periods = make_receiver("crossing-times").receive(np.array([0.0, windows[-1, 1]]),
                                                      np.zeros(2), windows)
    return periods, pre, symbols, protocol


@pytest.mark.parametrize("decoder, before", [("template", 1), ("viterbi", 2)])
def test_noisy_dtau_250_errors_are_all_flagged(monkeypatch, decoder, before):
    """At dtau 250 and 10 % camera noise a noise crossing splits cycles into pieces that
    fit the fastest level. On the first 1050 symbols of the stored record (a case the
    fix was made for: docs/receivers.md, "Flags at dtau 250") template and viterbi each
    make 8 errors (counted against the sent symbols when written); without the robust
    second opinion (TemplateDecoder.robust_margin) the status rule left ``before`` of
    them "ok" (1 and 2, measured: windows 1006, and 520 and 1006), with it every wrong
    decision must be flagged. The cost measured when written: 31 and 30 right windows
    flagged (3 %), the same as without it."""
    from hgchan.decoder.template import TemplateDecoder
    from hgchan.link import decision_status

    periods, pre, sent, protocol = _noisy_record(monkeypatch)
    dec = make_decoder(decoder, load_scene("paper-send-signal"), protocol)

    def unflagged():
        decoded = dec.decode(periods, pre)
        judged = decision_status(periods, decoded.symbols, dec.confidences(decoded),
                                 protocol.uncertain_below, pre, window_status=False)
        flagged = np.array([w.status != "ok" for w in judged.windows[pre:]])
        wrong = decoded.symbols != sent
        return int(wrong.sum()), int((wrong & ~flagged).sum()), int((flagged & ~wrong).sum())

    errors, missed, right = unflagged()
    assert errors >= 5 and missed == 0
    assert right <= 0.04 * (sent.size - errors)
    monkeypatch.setattr(TemplateDecoder, "robust_margin",
                        lambda self, robust, last, symbols: np.ones(symbols.shape))
    assert unflagged()[:2] == (errors, before)   # the same decisions; the old flags missed


@pytest.fixture(scope="module")
def noisy_dtau_250():
    """One transmission through the channel: 1000 random symbols of seed 50 (a seed no
    measurement or calibration of docs/receivers.md used), scene seed 50, 10 % camera
    noise, dtau 250, the template preamble (viterbi's too: no tail slot at dtau 250)."""
    from hgchan.link import send_symbols

    scene = load_scene("paper-send-signal", {"measurement_noise": 0.1, "seed": 50})
    protocol = load_protocol("paper-ternary", {"dtau": 250})
    symbols = np.random.default_rng(50).integers(0, 3, 1000)
    return send_symbols(symbols, scene, protocol, decoder="template",
                        receiver="crossing-times"), symbols


@pytest.mark.slow
@pytest.mark.parametrize("receiver", ["crossing-times", "zero-crossing"])
@pytest.mark.parametrize("decoder", ["template", "viterbi"])
def test_noisy_dtau_250_channel_errors_are_flagged(noisy_dtau_250, receiver, decoder):
    """The same pairs through the channel on a seed of its own: at least 90 % of the wrong
    decisions flagged (issue 20's target), at most 5 % of the right windows (measured when
    written: 13 errors with viterbi and 15 with template, none unflagged, 27-31 right
    windows flagged, 2.7-3.1 % of them)."""
    from hgchan.link import decision_status
    from hgchan.receiver import make_receiver

    tx, sent = noisy_dtau_250
    pre = tx.schedule.preamble
    periods = make_receiver(receiver).receive(*tx.observed, tx.schedule.windows())
    dec = make_decoder(decoder, tx.scene, tx.protocol)
    decoded = dec.decode(periods, pre)
    judged = decision_status(periods, decoded.symbols, dec.confidences(decoded),
                             tx.protocol.uncertain_below, pre, window_status=False)
    flagged = np.array([w.status != "ok" for w in judged.windows[pre:pre + sent.size]])
    wrong = decoded.symbols != sent
    assert wrong.sum() >= 1
    assert (wrong & ~flagged).sum() <= 0.1 * wrong.sum()
    assert (flagged & ~wrong).sum() <= 0.05 * (~wrong).sum()
