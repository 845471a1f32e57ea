"""Messages through networks: broadcast, pool, relays against passive chains, several
senders, and ``hgchan network send`` (a bad network is one line naming the field, exit 2;
the refusals themselves are in test_scene.py).

The expected texts are the texts sent: a link decodes when it returns them; the relay test
compares the same network with and without decode-and-forward.
"""

from __future__ import annotations

import numpy as np
import pytest

from hgchan.network import load_network, network_from_dict
from hgchan.network.link import check_relays, send_network
from hgchan.protocols import load_protocol

TERNARY = load_protocol("paper-ternary")


@pytest.mark.parametrize("name", ["chain-3", "chain-8", "star-1-4", "pool-3"])
def test_builtin_networks_carry_prr_to_every_receiver(name):
    net = load_network(name)
    tx = send_network("PRR", net, TERNARY)
    assert [link.name for link in tx.links] == [net.names[i] for i in net.receivers]
    for link in tx.links:
        assert link.decoded_text == "PRR" and link.symbol_errors == 0 and link.ok
    assert tx.ok


def test_a_relay_restores_what_the_passive_chain_loses():
    passive = send_network("PRR", load_network("passive-row"), TERNARY)
    relayed = send_network("PRR", load_network("relay-row"), TERNARY)
    assert passive.links[-1].symbol_errors > 0 and not passive.ok
    assert relayed.links[-1].decoded_text == "PRR" and relayed.ok
    assert relayed.relay_settled
    # each relay plays one slot after the gel before it: the end receiver's windows lag
    # the sender's by two slots
    slot = TERNARY.dtau + TERNARY.guard
    tx_first = relayed.schedules[0].switch_times
    last_relay = relayed.schedules[relayed.scene.index("h2")].switch_times
    assert last_relay[-1] == pytest.approx(tx_first[-1] + 2 * slot)


def test_a_relay_forwards_its_errors():
    """A relay that hears a gel no sender reaches decodes nothing right, and what it plays
    is what the end receiver gets: the receiver's symbols equal the relay's decisions.
    (f0 at Q 1e-4 from tx and 1e-5 from h1: with 0.003 to h1 it would hear the relay
    best, which :func:`check_relays` refuses.)"""
    net = load_network("relay-row")
    data = net.to_dict()
    for e in data["edges"]:
        if {e["a"], e["b"]} == {"tx", "f0"}:
            e["Q"] = 1e-4
        if {e["a"], e["b"]} == {"f0", "h1"}:  # weaker still: f0 must not hear h1 best
            e["Q"] = 1e-5  # f0 no longer hears the sender
    tx = send_network("PRR", network_from_dict(data), TERNARY, at=["all"])
    rx = next(link for link in tx.links if link.name == "rx")
    sent = tx.schedules[net.index("tx")]
    sent = sent.symbols[sent.preamble:]
    h1, h2 = (tx.schedules[net.index(r)] for r in ("h1", "h2"))
    played = h1.symbols[h1.preamble:]
    assert np.sum(played != sent) > 0 and rx.symbol_errors > 0  # h1 decided wrong ...
    np.testing.assert_array_equal(h2.symbols[h2.preamble:], played)  # ... h2 re-plays it
    # ... and the end receiver gets the relays' wrong symbols, not the sender's
    np.testing.assert_array_equal(rx.decoded, played)


@pytest.mark.parametrize("access", ["joint", "tdma"])
def test_two_senders_at_once(access):
    binary = load_protocol("binary")
    tx = send_network(["PRR", "HI"], load_network("two-senders"), binary, access=access)
    got = {link.sender: link.decoded_text for link in tx.links}
    assert got == {0: "PRR", 2: "HI"}
    rate = tx.sum_rate()
    factor = 2.0 if access == "joint" else 1.0
    assert rate["raw_bits_per_tau"] == pytest.approx(factor * rate["single_sender_bits_per_tau"])


def test_joint_levels_that_coincide_cannot_be_told_apart():
    """Two senders with identical levels, equally far from the receiver: (1, 0) and (0, 1)
    give one period, so joint decoding must confuse some symbols."""
    binary = load_protocol("binary")
    net = load_network("two-senders")
    data = net.to_dict()
    data["gels"][2].pop("levels")
    tx = send_network(["PRR", "HI"], network_from_dict(data), binary, access="joint")
    from hgchan.network.link import joint_separation

    assert joint_separation(tx.links[0].reference_periods) < 0.01
    assert sum(link.symbol_errors for link in tx.links) > 0
    assert any("cannot tell them apart" in w for w in tx.warnings), tx.warnings
    # with tx2 at half of tx1's levels the combinations are 0.17 apart (docs/networks.md §5)
    apart = send_network(["PRR", "HI"], net, binary, access="joint")
    assert joint_separation(apart.links[0].reference_periods) > 0.1 and not apart.warnings


def test_formula_decoder_on_every_gel_of_a_strong_chain():
    net = load_network("chain-3").replace(Q=400.0)
    tx = send_network("PRR", net, TERNARY, decoder="formula", at=["all"])
    assert all(link.decoded_text == "PRR" for link in tx.links)


def test_a_gel_that_keeps_its_own_period_is_not_called_locked():
    """passive-row: beyond the first weak link (Q = 0.003) the gels keep a period of their
    own (about 45 tau) while the sender's swings from 32 to 57 with its strain; their mean
    periods come out close to the sender's mean, but the phase difference runs away
    (many radians over the run's second half), which is no 1:1 locking."""
    from hgchan.api import send_network

    rows = {r["gel"]: r for r in send_network("PRR", "passive-row").to_dict()["locking"]}
    assert rows["f0"]["locked"] and rows["f0"]["phase_drift"] < 0.5  # same pair as tx
    for gel in ("h1", "f1", "h2", "rx"):
        assert not rows[gel]["locked"] and rows[gel]["phase_drift"] > 3.14, rows[gel]
    chain = send_network("PRR", "chain-3").to_dict()["locking"]
    assert all(r["locked"] and r["phase_drift"] < 0.5 for r in chain)


def _flags_every_error(link):
    """Every window decoded wrong has a status other than "ok" (the truth: link.sent)."""
    wrong = np.flatnonzero(link.decoded != link.sent)
    return all(link.statuses[k] != "ok" for k in wrong)


def test_a_gel_the_message_does_not_reach_flags_every_window():
    """passive-row: rx keeps its own period (about 45.8 tau) whatever the sender plays, so
    the preamble teaches it three levels within 0.1 % of each other in period (the
    receiver's jitter at this coupling is below 1e-3 of log T). It decodes 5 of 9 symbols
    wrong; none of them may be called "ok", and the run says why."""
    tx = send_network("PRR", load_network("passive-row"), TERNARY)
    rx = tx.links[-1]
    assert rx.symbol_errors > 0 and _flags_every_error(rx)
    assert set(rx.statuses) == {"uncertain"} and np.all(rx.confidence == 0)
    assert any("rx: two levels' periods" in w and "cannot tell them apart" in w
               for w in tx.warnings), tx.warnings
    # where the message arrives, the decisions keep their confidence
    relayed = send_network("PRR", load_network("relay-row"), TERNARY)
    assert relayed.links[-1].statuses.count("ok") == 9 and not relayed.warnings


@pytest.mark.parametrize("access", ["joint", "tdma"])
def test_several_senders_give_a_status_and_confidence_per_window(access):
    binary = load_protocol("binary")
    tx = send_network(["PR", "HI"], load_network("two-senders"), binary, access=access)
    for link in tx.links:
        assert len(link.statuses) == link.sent.size == len(link.confidence)
        assert link.ok and link.statuses.count("ok") == link.sent.size
        assert np.all((link.confidence > 0.5) & (link.confidence <= 1))


def test_relays_with_several_senders_are_refused_at_once():
    from hgchan.errors import InputError

    data = load_network("two-senders").to_dict()
    data["gels"].append({"name": "h", "role": "relay", "upstream": "rx", "position": 78.0})
    data["gels"].append({"name": "far", "role": "receiver", "position": 104.0})
    net = network_from_dict(data)
    for sync in (None, "known", "preamble"):
        with pytest.raises(InputError) as err:
            send_network(["PR", "OK"], net, load_protocol("binary"), sync=sync)
        k = net.index("h")
        assert err.value.field == f"gels[{k}].role" and "several" in str(err.value)


def test_relays_that_hear_each_other_are_refused():
    from hgchan.errors import InputError

    gels = [{"name": "tx", "role": "sender", "position": 0.0},
            {"name": "h1", "role": "relay", "position": 26.0, "upstream": "h2"},
            {"name": "h2", "role": "relay", "position": 52.0, "upstream": "h1"},
            {"name": "rx", "role": "receiver", "position": 78.0}]
    net = network_from_dict({"Q": 40.0, "gels": gels})
    with pytest.raises(InputError) as err:
        send_network("PRR", net, TERNARY)
    assert err.value.field == "gels[1].upstream" and "loop" in str(err.value)
    assert "h1 -> h2 -> h1" in str(err.value)


def test_a_relay_that_plays_before_it_has_decoded_is_not_ok():
    """relay-row with h1's clock 3 % fast: its wait assumes its nominal slot, so it plays
    late symbols before the windows they come from have ended (the causality warning).
    Such a run is not physical: whatever it decoded, it is not ok."""
    data = load_network("relay-row").to_dict()
    for g in data["gels"]:
        if g["name"] == "h1":
            g["clock_error"] = -0.03
    tx = send_network("PRR", network_from_dict(data), TERNARY)
    assert any("not causal" in w for w in tx.warnings), tx.warnings
    assert not tx.causal and not tx.ok and tx.to_dict()["ok"] is False


def test_joint_learned_period_is_the_geometric_mean_of_its_preamble_windows():
    """Under joint access each combination of the senders' symbols is learned as the
    geometric mean of the preamble windows that play it (docs/networks.md §5); with
    chemical noise those windows differ, so the mean is not any one of them."""
    import itertools

    binary = load_protocol("binary")
    net = load_network("two-senders").replace(chemical_noise=0.01)
    # preamble sync: its joint preamble, a de Bruijn sequence over the four combinations,
    # plays each of them more than once (the known frame's plays each once)
    tx = send_network(["PR", "HI"], net, binary, access="joint", sync="preamble")
    link = tx.links[0]
    n_pre = tx.schedules[0].preamble
    played = [tuple(int(tx.schedules[s].symbols[i]) for s in net.senders)
              for i in range(n_pre)]
    for c, learned in zip(itertools.product(range(2), repeat=2), link.reference_periods):
        mine = np.array([link.periods[i] for i in range(n_pre) if played[i] == c])
        assert mine.size >= 2 and np.ptp(mine) > 1e-3 * mine.mean()
        assert learned == pytest.approx(np.exp(np.mean(np.log(mine))), rel=1e-12)


def test_a_network_result_shows_one_line_per_link_and_its_verdict():
    """``repr(send_network(...))`` was the dataclass's dump (21.7k characters, arrays and
    all) and there was no notebook view: one line per decoded gel and the verdict, and an
    HTML table per gel, one row per message window, the wrong ones in red (as
    hgchan.link.Transmission). passive-row loses symbols at its far gels (the relay test
    above), so both verdicts show."""
    tx = send_network("PRR", load_network("passive-row"), TERNARY, at=["all"])
    assert len(tx.links) >= 2 and not tx.ok  # the first assertion of the relay test
    text = repr(tx)
    lines = text.splitlines()
    assert len(text) < 150 * len(lines) and len(lines) == 1 + len(tx.links)
    assert lines[0].startswith("<NetworkTransmission not ok: 0 of 1 receivers")
    for line, link in zip(lines[1:], tx.links):
        assert line.strip().startswith(f"{link.name} from tx: 'PRR' -> "
                                       f"{link.decoded_text!r}: {link.symbol_errors} of "
                                       f"{link.sent.size} symbol errors")
        assert line.rstrip(">").endswith("(ok)" if link.ok else "(not ok)")
    page = tx._repr_html_()
    assert page.count("<table>") == len(tx.links)
    assert page.count("<tr") == sum(1 + link.sent.size for link in tx.links)
    assert page.count('<tr style="color:#b00">') == sum(l.symbol_errors for l in tx.links)
    for link in tx.links:
        assert f"&#x27;PRR&#x27; -&gt; {link.decoded_text!r}".replace("'", "&#x27;") in page


def test_lower_case_is_compared_as_the_codec_carries_it_with_a_warning():
    """``network send prr`` said ok: false without a word ('prr' against the decoded
    'PRR'); as the two-gel send, the text compared is the codec's, with its warning."""
    from hgchan.link import send as send_two_gel
    from hgchan.scenes import load_scene

    tx = send_network("prr", load_network("chain-3"), TERNARY)
    two_gel = send_two_gel("prr", load_scene("paper-send-signal"), TERNARY)
    assert tx.ok and tx.texts == ["PRR"] and tx.links[0].text == "PRR"
    assert tx.links[0].decoded_text == "PRR"
    assert tx.warnings[0] == two_gel.warnings[0] == (
        "the letters codec carries 'PRR' for 'prr': that is the text compared")
    plain = send_network("PRR", load_network("chain-3"), TERNARY)
    assert not any("carries" in w for w in plain.warnings)


@pytest.mark.parametrize("decoder", ["template", "viterbi"])
def test_a_decoder_with_its_own_preamble_gets_it_played(decoder):
    """template and viterbi learn from a de Bruijn preamble of their own (20 symbols
    ternary), not the protocol's three: the network plays theirs, as the two-gel link
    does (before: exit 2, "needs its preamble of 20 symbols ... got 3")."""
    from hgchan.decoder import make_decoder

    net = load_network("chain-3")
    tx = send_network("PRR", net, TERNARY, decoder=decoder)
    want = make_decoder(decoder, net.physics, TERNARY).preamble_symbols()
    assert len(want) > len(TERNARY.preamble_symbols)
    assert list(tx.schedules[0].symbols[:len(want)]) == want
    assert tx.links[-1].decoded_text == "PRR" and tx.ok


def _weak_chain(upstream, extra_edges=()):
    """tx =40= f0 -0.003- h1 =40= f1 =40= rx (relay-row's first weak link), the relay h1
    listening to ``upstream``."""
    gels = [{"name": "tx", "role": "sender"}, {"name": "f0"},
            {"name": "h1", "role": "relay", "upstream": upstream}, {"name": "f1"},
            {"name": "rx", "role": "receiver"}]
    edges = [{"a": "tx", "b": "f0", "Q": 40.0}, {"a": "f0", "b": "h1", "Q": 0.003},
             {"a": "h1", "b": "f1", "Q": 40.0}, {"a": "f1", "b": "rx", "Q": 40.0},
             *extra_edges]
    return network_from_dict({"Q": 40.0, "topology": "edges", "gels": gels, "edges": edges})


@pytest.mark.parametrize("upstream, words", [
    ("f1", "lies behind relay 'h1'"),     # beyond the relay: hears only its re-play
    ("rx", "lies behind relay 'h1'"),
    ("tx", "is held (sender)"),           # a held gel's width follows its actuator
])
def test_a_relay_that_cannot_hear_the_sender_is_refused(upstream, words):
    """Issue 21: a relay whose upstream gel lies downstream of it was accepted, and decoded
    its own re-play ('ZZZ' for 'PRR' at f1 and rx, measured before the refusal; with
    upstream f0 no error). Refused before anything runs, naming gels[2].upstream and the
    value."""
    from hgchan.errors import InputError

    with pytest.raises(InputError) as err:
        check_relays(_weak_chain(upstream))
    assert err.value.field == "gels[2].upstream" and err.value.value == upstream
    assert words in err.value.message


@pytest.mark.parametrize("extra", [
    [{"a": "f0", "b": "rx", "Q": 0.003}],   # a ring: f1 hears tx by a path of its own
    [{"a": "tx", "b": "f1", "Q": 1e-9}],    # a review's 1e-9 edge around the relay
])
def test_a_relay_whose_upstream_gel_hears_the_relay_best_is_refused(extra):
    """A path from the sender that avoids the relay is not enough: f1 is one hop from h1
    at Q 40, and hears it far better than the sender (3 hops through a 0.003 link, or one
    1e-9 link). Measured before this refusal, with the ring: f0 'PRR', f1 and rx 'ZZZ'
    (6 of 9 wrong): the relay decoded its own re-play. The relay listening to the gel
    before it is kept."""
    from hgchan.errors import InputError

    with pytest.raises(InputError) as err:
        check_relays(_weak_chain("f1", extra))
    assert err.value.field == "gels[2].upstream" and "its own re-play" in err.value.message
    assert check_relays(_weak_chain("f0", extra)) == {2: 0}


def test_a_relay_that_hears_itself_as_well_as_the_sender_is_refused():
    """A tie is refused too (issue 19, left by the last review): in pool-3 with a relay h
    listening to the receiver rx1, rx1 is two hops from the sender and two from the relay,
    through the same G = 40, so it hears both alike. Accepted before, both receivers
    decoded 'ZZZ' for 'PRR' (measured): the relay re-played what its own re-play had
    made of rx1. A relay listening to a gel that hears the sender better is kept: the
    same pool with the relay's G at 10 (rx1's paths: min(40, 40) to tx, min(40, 10) to
    h)."""
    from hgchan.errors import InputError

    gels = [{"name": "tx", "role": "sender"}, {"name": "rx1", "role": "receiver"},
            {"name": "h", "role": "relay", "upstream": "rx1"},
            {"name": "rx2", "role": "receiver"}]
    with pytest.raises(InputError) as err:
        check_relays(load_network("pool-3", {"gels": gels}))
    assert err.value.field == "gels[2].upstream" and err.value.value == "rx1"
    assert "as well as any other held gel" in err.value.message
    weaker = [{**g, "G": 10.0} if g["name"] == "h" else g for g in gels]
    assert check_relays(load_network("pool-3", {"gels": weaker})) == {2: 0}


def test_a_relay_strongly_coupled_back_to_its_upstream_gel_is_warned_of():
    """star-1-4 with rx2 a relay listening to rx1: the graph tests keep it (rx1 is one hop
    from the sender, two from the relay), and every receiver decoded 'ZVV' for 'PRR'
    (measured while writing): the relay, coupled back at Q = 40, is a second sender one
    slot late. The run warns, names both gels and the coupling, and is not ok; relay-row,
    whose relays sit behind links of 0.003, gets no such warning and decodes PRR (its
    test above)."""
    from hgchan.network.link import RELAY_BACK_COUPLING, relay_backflow

    star = load_network("star-1-4", {"gels[rx2].role": "relay", "gels[rx2].upstream": "rx1"})
    tx = send_network("PRR", star, load_protocol("paper-ternary"))
    warned = [w for w in tx.warnings if "couples back" in w]
    assert len(warned) == 1 and "rx2" in warned[0] and "rx1" in warned[0], tx.warnings
    assert "Q = 40" in warned[0]
    assert not all(link.ok for link in tx.links)
    assert relay_backflow(load_network("relay-row")) == []
    assert 0.003 < RELAY_BACK_COUPLING < 0.015  # between the measured working and failing q


def test_a_run_that_decodes_no_receiver_is_judged_by_the_gels_it_decoded():
    """A review's case: ``--at h1`` on passive-row decodes only h1 (6 of 9 wrong, measured),
    and the verdict was "ok: 0 of 0 receivers", by an empty ``all``. Now the decoded gels
    are judged when no receiver is among them."""
    tx = send_network("PRR", load_network("passive-row"), load_protocol("paper-ternary"),
                      at=["h1"])
    assert [link.name for link in tx.links] == ["h1"]
    assert tx.links[0].symbol_errors > 0
    assert not tx.ok and tx.verdict().startswith("not ok: 0 of 1 decoded gels")


def test_relays_that_did_not_settle_are_not_ok(monkeypatch):
    """A review's case: with one relay pass allowed, relay-row at weak links of 0.012
    ended unsettled and was reported ok with 'PRR', where the settled run gives 'ZRR' (2 of
    9 wrong, measured). An unsettled run's schedules are not one simulation of the
    network, so nothing it decoded is ok."""
    import hgchan.network.link as nl

    net = load_network("relay-row", {"edges[2].Q": 0.012, "edges[4].Q": 0.012})
    monkeypatch.setattr(nl, "MAX_RELAY_PASSES", 1)
    tx = send_network("PRR", net, load_protocol("paper-ternary"))
    assert not tx.relay_settled
    assert not tx.ok and "did not settle" in tx.verdict()
    assert any("did not settle" in w for w in tx.warnings)


def test_a_frame_interval_of_a_whole_symbol_is_refused_from_python_too():
    """As on the two-gel link: a camera that takes no frame inside a symbol cannot decode
    it (the command line refused it already; from Python a network ran frame_interval =
    dtau and decoded 9 of 9 wrong)."""
    from hgchan.errors import InputError

    net = load_network("chain-3")
    protocol = load_protocol("paper-ternary")
    slow = net.replace(frame_interval=protocol.dtau)
    with pytest.raises(InputError, match="frame_interval"):
        send_network("PRR", slow, protocol)


def test_the_order_the_gels_are_listed_in_does_not_choose_a_gels_source():
    """relay-row with the relay h1 listed first (a review): f0 is one hop from tx (Q 40)
    and one from h1 (Q 0.003). By hops alone, ties to the first listed, f0 heard h1's
    re-play and decoded 'JA ' (4 of 9 wrong at f0 and rx); the stronger link is tx's."""
    order = [("h1", "relay", "f0"), ("tx", "sender", None), ("f0", "passive", None),
             ("f1", "passive", None), ("h2", "relay", "f0"), ("rx", "receiver", None)]
    gels = [{"name": n, "role": r, **({"upstream": u} if u else {})} for n, r, u in order]
    net = load_network("relay-row", {"gels": gels})
    tx = send_network("PRR", net, load_protocol("paper-ternary"), at=["f0", "f1", "rx"])
    assert {link.name: link.decoded_text for link in tx.links} == {
        "f0": "PRR", "f1": "PRR", "rx": "PRR"}
