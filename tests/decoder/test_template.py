"""The template and viterbi decoders: de Bruijn preamble, the phase model against exact
crossing times, the Viterbi recursion against brute force, and a recorded channel trace."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from hgchan.decoder import make_decoder
from hgchan.decoder.template import de_bruijn
from hgchan.decoder.viterbi import viterbi_path
from hgchan.errors import InputError
from hgchan.protocols import load_protocol
from hgchan.receiver.base import periods_from_events
from hgchan.scenes import load_scene


@pytest.mark.parametrize("k", [2, 3, 4])
def test_de_bruijn_holds_every_pair_once(k):
    seq = de_bruijn(k)
    pairs = list(zip(seq[:-1], seq[1:]))
    assert len(seq) == k * k + 1
    assert sorted(pairs) == sorted(itertools.product(range(k), repeat=2))


def test_viterbi_path_is_the_brute_force_minimum():
    rng = np.random.default_rng(7)
    cost = rng.normal(size=(6, 3, 3))
    best = min(itertools.product(range(3), repeat=6),
               key=lambda p: sum(cost[k, ([1] + list(p))[k], p[k]] for k in range(6)))
    assert viterbi_path(cost, 1).tolist() == list(best)


def phase_model_crossings(symbols, periods, dtau, offset=0.3):
    """Exact crossings of an oscillator whose phase advances at 1/T(symbol): the phase
    after slot j is offset + sum of dtau / T; a crossing where it passes an integer."""
    rates = 1.0 / np.asarray(periods)[symbols]
    phase_at = offset + np.concatenate([[0.0], np.cumsum(rates * dtau)])
    out = []
    for n in range(int(np.ceil(phase_at[0])), int(phase_at[-1]) + 1):
        j = int(np.searchsorted(phase_at, n, side="right") - 1)
        if j < len(symbols):
            out.append(j * dtau + (n - phase_at[j]) / rates[j])
    return np.array(out)


@pytest.mark.parametrize("name", ["template", "viterbi"])
@pytest.mark.parametrize("dtau", [60.0, 100.0])
def test_phase_model_decodes_exact_crossings(name, dtau):
    # periods of the three paper-ternary levels at Q = 40 (protocol file); about one
    # period per symbol at dtau 60. The model is exact while dtau exceeds every period
    # (no interval spans three slots), so the learned rates are the true ones
    scene, protocol = load_scene("paper-send-signal"), load_protocol("paper-ternary")
    T = [56.57, 42.02, 32.51]
    dec = make_decoder(name, scene, protocol)
    message = np.random.default_rng(3).integers(0, 3, 80)
    sent = np.r_[dec.preamble_symbols(), message]
    c = phase_model_crossings(sent, T, dtau)
    windows = np.c_[dtau * np.arange(sent.size), dtau * np.arange(1, sent.size + 1)]
    periods = periods_from_events(c, windows, settle_periods=1, tolerance=0.15)
    out = dec.decode(periods, len(dec.preamble_symbols()))
    assert out.symbols.tolist() == message.tolist()
    assert np.allclose(out.reference_periods, T, rtol=1e-9)  # rates learned exactly


def test_bad_options_name_the_field():
    scene, protocol = load_scene("paper-send-signal"), load_protocol("paper-ternary")
    with pytest.raises(InputError) as info:
        make_decoder("template", scene, protocol, repeats=0)
    assert info.value.field == "repeats"
    with pytest.raises(InputError) as info:
        make_decoder("viterbi", scene, protocol, model="magic")
    assert info.value.field == "model"


def test_missing_preamble_is_an_input_error():
    scene, protocol = load_scene("paper-send-signal"), load_protocol("paper-ternary")
    dec = make_decoder("viterbi", scene, protocol)
    periods = periods_from_events(np.arange(0.0, 500.0, 50.0), np.array([[0.0, 250.0]]),
                                  settle_periods=1, tolerance=0.15)
    with pytest.raises(InputError) as info:
        dec.decode(periods, 0)
    assert info.value.field == "decoder"


@pytest.fixture(scope="module")
def recorded():
    """A real channel trace: 90 random symbols at dtau = 60 through the reduced model."""
    from hgchan.link import send_symbols

    scene = load_scene("paper-send-signal")
    protocol = load_protocol("paper-ternary", {"dtau": 60.0})
    symbols = np.random.default_rng(12).integers(0, 3, 90)
    tx = send_symbols(symbols, scene, protocol, decoder="viterbi", receiver="crossing-times")
    return scene, protocol, symbols, tx


@pytest.mark.parametrize("receiver", ["crossing-times", "zero-crossing"])
@pytest.mark.parametrize("decoder", ["template", "viterbi"])
def test_recorded_trace_at_dtau_60_decodes(recorded, receiver, decoder):
    from hgchan.receiver import make_receiver

    scene, protocol, symbols, tx = recorded
    periods = make_receiver(receiver).receive(*tx.observed, tx.schedule.windows())
    dec = make_decoder(decoder, scene, protocol)
    # the record holds the viterbi decoder's tail slot; the template decoder has none
    # and decodes it as one more window
    n_tail = len(dec.tail_symbols())
    out = (dec.decode(periods, tx.schedule.preamble, n_tail) if n_tail
           else dec.decode(periods, tx.schedule.preamble))
    assert out.symbols[:symbols.size].tolist() == symbols.tolist()
    assert out.symbols.size == symbols.size + tx.tail - n_tail


def test_recorded_trace_defeats_the_per_window_decoder(recorded):
    # the known answer the sequence decoders improve on: with about one period per symbol
    # the zero-crossing receiver measures no settled period in most windows (issue 12:
    # SER 0.75 at dtau 50, 0.39 at 70)
    from hgchan.receiver import make_receiver

    scene, protocol, symbols, tx = recorded
    periods = make_receiver("zero-crossing").receive(*tx.observed, tx.schedule.windows())
    out = make_decoder("formula", scene, protocol).decode(periods, tx.schedule.preamble)
    assert np.mean(out.symbols[:symbols.size] != symbols) > 0.2  # the tail slot left out


# --------------------------------------------------------------- confidence: look-ahead


def test_template_confidence_looks_one_window_ahead():
    """Two windows after a preamble ending in 0. Window 0's own costs are 1, 1.5, 100
    for b = 0, 1, 2, so decision feedback takes 0, with margin tanh(0.25) from the window
    alone. Window 1's cost depends only on its previous symbol: log 3 when it is 0.
    By hand (TemplateDecoder.soft), the look-ahead adds log sum_c e^{-cost[1, b, c]} =
    0 for b = 0 and log 3 for b = 1, 2: p_0(0) : p_0(1) = e^{-1} : 3 e^{-1.5} = e^{0.5}/3,
    so the decided 0 is the less probable one and its margin is 0 (flagged)."""
    import math

    dec = make_decoder("template", load_scene("paper-send-signal"),
                       load_protocol("paper-ternary"))
    cost = np.zeros((2, 3, 3))
    cost[0, :, 0], cost[0, :, 1], cost[0, :, 2] = 1.0, 1.5, 100.0
    cost[1, 0, :] = math.log(3.0)          # window 1: its previous symbol 0 is 3x less likely
    symbols, alone = dec.decide_soft(cost, 0)
    assert symbols.tolist() == [0, 0]
    from hgchan.decoder.base import posterior_margin

    assert posterior_margin(alone, symbols)[0] == pytest.approx(math.tanh(0.25), rel=1e-9)
    ahead = dec.soft(cost, 0, symbols)
    p = np.exp(ahead[0] - ahead[0].max())
    p /= p.sum()
    r = math.exp(0.5) / 3.0                 # p(0) / p(1)
    assert p[:2] == pytest.approx([r / (1 + r), 1 / (1 + r)], rel=1e-6)
    assert posterior_margin(ahead, symbols).tolist() == [0.0, pytest.approx(0.0)]


def test_viterbi_confidence_keeps_the_forward_backward_posteriors():
    """viterbi's posteriors already hold every window: soft() is symbol_posteriors."""
    from hgchan.decoder.viterbi import symbol_posteriors

    dec = make_decoder("viterbi", load_scene("paper-send-signal"),
                       load_protocol("paper-ternary"))
    cost = np.random.default_rng(5).exponential(1.0, (6, 3, 3))
    assert dec.soft(cost, 1, viterbi_path(cost, 1)) == pytest.approx(
        symbol_posteriors(cost, 1), rel=1e-12)


def _noisy_pll_template(n, seed, receiver="pll", decoder="template"):
    from hgchan.link import send_symbols

    scene = load_scene("paper-send-signal", {"measurement_noise": 0.1})
    protocol = load_protocol("paper-ternary", {"dtau": 60.0})
    symbols = np.random.default_rng(seed).integers(0, 3, n)
    tx = send_symbols(symbols, scene, protocol, decoder=decoder, receiver=receiver,
                      noise_seed=seed)
    wrong = tx.decoded.symbols != tx.sent_symbols
    return wrong, tx.flagged


def test_pll_template_flags_its_wrong_decisions_small_case():
    """pll/template, 10 % camera noise, dtau 60, 12 random symbols of seed 27: 2 wrong
    decisions, both flagged. Before the look-ahead (decision feedback's own window only)
    the wrong decision at window 2, a slow level after a fast one read from its one
    interval, had margin above 0.2 and was reported "ok" (measured when written; the
    shares over 2000 symbols on independent seeds are in docs/receivers.md)."""
    wrong, flagged = _noisy_pll_template(12, 27)
    assert wrong.sum() >= 1
    assert not np.any(wrong & ~flagged)


@pytest.mark.parametrize("decoder", ["template", "viterbi"])
def test_crossing_times_flags_a_noise_crossing_small_case(decoder):
    """crossing-times, 10 % camera noise, dtau 60, 15 random symbols of seed 34: one wrong
    decision (window 14), flagged by template and viterbi. Before the too-fast rule
    (TemplateDecoder.too_fast) both reported it "ok" (measured when written; the shares
    over 2000 symbols on independent seeds are in docs/receivers.md)."""
    wrong, flagged = _noisy_pll_template(15, 34, "crossing-times", decoder)
    assert wrong.sum() >= 1
    assert not np.any(wrong & ~flagged)


@pytest.mark.slow
@pytest.mark.parametrize("receiver,decoder", [("pll", "template"),
                                              ("crossing-times", "template"),
                                              ("crossing-times", "viterbi")])
def test_template_flags_nine_in_ten_wrong_decisions_at_10_percent_noise(receiver, decoder):
    """Target of issue 20: at least 90 % of wrong decisions flagged, here over 3 messages
    of 200 symbols (seeds 1, 3, 5; 10 % noise, dtau 60), while fewer than half of the
    right windows are flagged (a rule that flags most windows would meet the first half
    trivially). uncertain_below 0.2 was kept by calibration on seeds 0 and 1 of 2000
    symbols (docs/receivers.md); before the look-ahead pll left one error of each of these
    messages unflagged. Measured when written: crossing-times flags 168 of its 560 right
    windows (30 %)."""
    wrong, flagged = zip(*(_noisy_pll_template(200, s, receiver, decoder)
                           for s in (1, 3, 5)))
    wrong, flagged = np.concatenate(wrong), np.concatenate(flagged)
    assert wrong.sum() >= 5
    assert np.sum(wrong & ~flagged) <= 0.1 * wrong.sum()
    assert np.sum(~wrong & flagged) < 0.5 * np.sum(~wrong)


def test_a_period_faster_than_every_level_zeroes_the_confidence():
    """too_fast by its definition: fastest reference 32.5, so below 0.85 * 32.5 = 27.625;
    periods 30, 27, 40, nan, 20 are short at windows 1 and 4, and each short window also
    marks the window before it (the interval that ends there began in it)."""
    dec = make_decoder("template", load_scene("paper-send-signal"),
                       load_protocol("paper-ternary"))
    log_t = np.log([30.0, 27.0, 40.0, np.nan, 20.0])
    got = dec.too_fast(log_t, np.array([56.0, 42.0, 32.5]))
    assert got.tolist() == [True, True, False, True, True]
    assert not dec.too_fast(np.log([27.7, 50.0]), np.array([32.5, 56.0])).any()
