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
