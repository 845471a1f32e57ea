"""Imperfect held gels in networks: every receiving gel and relay finds the frame from the
preamble it measures, with no knowledge of the true start offset or clock error.

The located frame start and slot are compared with the truth: the offset and the clock
error the sender was given (slot (1 + clock_error) (dtau + guard)), or, behind a relay,
the start and slot the relay actually played.

Tolerances:

- **A receiver that hears the sender** (chain-3 through a passive gel, each receiver of
  the star): the two-gel test's (tests/receiver/test_sync_truth.py), t0 within 5e-3 of a
  slot and the slot within 2.5e-4 of itself. Measured here: t0 0.19-0.25 tau early
  (7.7e-4 to 9.7e-4 of a slot), the slot within 9.7e-5.
- **A gel behind a weak link of relay-row** (f0 hearing the sender, f1 hearing h1, rx
  hearing h2): t0 within 2e-2 of a slot (5 tau) and the slot within 5e-3. Each pair there
  also hears the other pairs, which play other symbols at the same time, through links
  of Q = 0.003; the preamble then fits about 2-3 times worse (rms phase residual
  0.010-0.017 cycles against 0.005). Measured over five relay-row runs (the sender 60
  tau late, clocks of -3 %, 0 and +3 %, relays' clocks of 0 and +-2 %): t0 within 1.2e-2
  of a slot (3.0 tau), the slot within 2.3e-3. The receiver leaves out the first period
  of every window (about 45 tau, 18 % of a slot), so a frame 5 tau off moves no
  decision.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from hgchan.errors import InputError
from hgchan.network import load_network, network_from_dict
from hgchan.network.link import (START_TOL, _frame_wait, _played_frame_model,
                                 send_network)
from hgchan.protocols import load_protocol

TERNARY = load_protocol("paper-ternary")
SLOT = TERNARY.dtau + TERNARY.guard


def _recorded_wait(f, n):
    """The wait a located frame's record calls for: the relay plays symbol k from
    B_1 + w + k SLOT and has decided it at B_{k+1}, with the frame's boundaries
    B_k = t0 + slot k + drift k^2 / 2 (with no drift, (n - 1)(slot - own))."""
    k = np.arange(n + 1)
    bounds = f["t0"] + f["slot"] * k + 0.5 * f["drift"] * k**2
    return max(0.0, float(np.max(bounds[1:] - bounds[1] - k[:-1] * SLOT)))


def _with_gels(net, **per_gel):
    """``net`` with fields set in the [[gels]] tables of the named gels."""
    data = net.to_dict()
    for g in data["gels"]:
        g.update(per_gel.get(g["name"], {}))
    return network_from_dict(data)


@pytest.mark.parametrize("scene, offset, clock", [
    ("chain-3", 40.0, 0.03), ("chain-3", 113.0, -0.03), ("star-1-4", 70.0, -0.03)])
def test_located_frame_matches_the_true_offset_and_clock(scene, offset, clock):
    net = load_network(scene).replace(start_offset=offset, clock_error=clock)
    tx = send_network("PRR", net, TERNARY)
    assert tx.sync == "preamble" and not tx.warnings
    slot = (1 + clock) * SLOT
    assert len(tx.links) == len(net.receivers)
    for link in tx.links:
        assert link.decoded_text == "PRR", link.name
        assert abs(link.frame.t0 - offset) <= 5e-3 * slot, (link.name, link.frame)
        assert abs(link.frame.slot / slot - 1) <= 2.5e-4, (link.name, link.frame)
        record = link.to_dict()["sync"]  # what the decode table and --json report
        assert record["t0"] == link.frame.t0 and record["slot"] == link.frame.slot
        assert record["source_t0"] == pytest.approx(offset)
        assert record["source_slot"] == pytest.approx(slot)


def test_the_nominal_windows_are_fooled_by_the_same_offset_and_clock():
    # the control: with sync = known the receiver decodes the ideal clock's windows,
    # which drift off the slots played; the preamble search above does the work
    net = load_network("chain-3").replace(start_offset=40.0, clock_error=0.03)
    tx = send_network("PRR", net, TERNARY, sync="known")
    assert tx.links[0].frame is None and tx.links[0].symbol_errors > 0


def test_a_relay_chain_with_an_offset_decodes_at_the_end():
    """relay-row, the sender 60 tau late: each relay finds the frame at the gel it listens
    to and plays one located slot later; the end receiver finds the last relay's frame,
    two slots and the offset after t = 0, and decodes PRR."""
    net = load_network("relay-row").replace(start_offset=60.0)
    tx = send_network("PRR", net, TERNARY)
    assert tx.sync == "preamble" and tx.relay_settled and not tx.warnings
    rx = tx.links[-1]
    assert rx.name == "rx" and rx.decoded_text == "PRR"
    h1, h2 = net.index("h1"), net.index("h2")
    starts = {r: tx.relay_frames[r]["start"] for r in (h1, h2)}
    truth = {"f0": (60.0, SLOT),  # what each listening gel should find
             "f1": (starts[h1], SLOT), "rx": (starts[h2], SLOT)}
    located = {tx.relay_frames[h1]["upstream"]: tx.relay_frames[h1]["frame"],
               tx.relay_frames[h2]["upstream"]: tx.relay_frames[h2]["frame"],
               "rx": rx.to_dict()["sync"]}
    for gel, (t0, slot) in truth.items():
        assert abs(located[gel]["t0"] - t0) <= 2e-2 * slot, (gel, located[gel])
        assert abs(located[gel]["slot"] / slot - 1) <= 5e-3, (gel, located[gel])
    # the latency carries: each relay starts one located slot after the frame it heard,
    # plus its wait (the largest its frames called for, at least this frame's causal
    # one); the start played may be the pass before's (START_TOL)
    n = tx.nominal[h1].n_slots
    for r, gel in ((h1, "f0"), (h2, "f1")):
        f = located[gel]
        wait = tx.relay_frames[r]["wait"]
        assert wait >= _recorded_wait(f, n) - 1e-9
        late = starts[r] - (f["t0"] + f["slot"] + 0.5 * f["drift"])  # boundary 1
        assert abs(late - wait) <= START_TOL * SLOT
    assert rx.frame.t0 >= 60.0 + 2 * SLOT - 2e-2 * SLOT
    # each relay played on its own (ideal) clock from where it started
    for r in (h1, h2):
        sched = tx.schedules[r]
        n = tx.nominal[r].n_slots
        np.testing.assert_allclose(np.diff(sched.switch_times[-n - 1:]), SLOT)
        assert sched.switch_times[-n - 1] == pytest.approx(starts[r])


def test_relays_play_on_their_own_clocks():
    """The sender 3 % slow, h1 2 % slow and h2 1 % slow with 10 tau of its own offset
    (fields of their [[gels]] tables): each relay's slots are its own clock's, the gel
    behind it finds that slot, and PRR reaches the end; each relay waits long enough to
    decide every symbol before it plays it (no causality warning)."""
    net = _with_gels(load_network("relay-row").replace(start_offset=60.0, clock_error=0.03),
                     h1={"clock_error": 0.02}, h2={"clock_error": 0.01, "start_offset": 10.0})
    assert net.timing(net.index("h1"))["clock_error"] == 0.02
    assert net.timing(net.index("rx")) == net.timing(net.index("f0"))  # free: none of its own
    tx = send_network("PRR", net, TERNARY)
    assert tx.links[-1].decoded_text == "PRR" and not tx.warnings, tx.warnings
    for name, clock in (("h1", 0.02), ("h2", 0.01)):
        r = net.index(name)
        n = tx.nominal[r].n_slots
        np.testing.assert_allclose(np.diff(tx.schedules[r].switch_times[-n - 1:]),
                                   (1 + clock) * SLOT)
    f1 = tx.relay_frames[net.index("h2")]["frame"]  # f1 hears h1's clock
    assert abs(f1["slot"] / (1.02 * SLOT) - 1) <= 5e-3
    assert abs(tx.links[-1].frame.slot / (1.01 * SLOT) - 1) <= 5e-3


def test_a_relay_whose_clock_runs_fast_is_reported_not_causal():
    # h1's clock is 3 % fast and it does not know it: it waits for the frame it hears
    # (the sender's ideal slot) and then overtakes it, playing symbols before it has
    # decoded them; the run says so instead of passing off a relay that sees the future
    net = _with_gels(load_network("relay-row").replace(start_offset=60.0),
                     h1={"clock_error": -0.03})
    tx = send_network("PRR", net, TERNARY)
    assert any("relay h1" in w and "not causal" in w for w in tx.warnings), tx.warnings


def test_relay_errors_carry_to_the_end_under_preamble_sync():
    """f0 no longer hears the sender (Q = 1e-4): h1 finds no frame there and forwards
    erasures (sent as symbol 0). h2 synchronises on h1's preamble and forwards what h1
    played, and the end receiver gets the relays' symbols, not the sender's."""
    net = load_network("relay-row").replace(start_offset=60.0)
    data = net.to_dict()
    for e in data["edges"]:
        if {e["a"], e["b"]} == {"tx", "f0"}:
            e["Q"] = 1e-4
        if {e["a"], e["b"]} == {"f0", "h1"}:  # weaker still: f0 must not hear h1 best
            e["Q"] = 1e-5
    net = network_from_dict(data)
    tx = send_network("PRR", net, TERNARY)
    h1, h2 = net.index("h1"), net.index("h2")
    assert tx.relay_frames[h1]["frame"]["failed"]
    assert any(w.startswith("relay h1: sync failed") for w in tx.warnings)
    assert not tx.relay_frames[h2]["frame"]["failed"]
    rx = tx.links[-1]
    forwarded = [tx.nominal[r].message_symbols for r in (h1, h2)]
    np.testing.assert_array_equal(forwarded[0], forwarded[1])
    np.testing.assert_array_equal(rx.decoded, forwarded[1])
    assert rx.symbol_errors > 0


def test_strain_jitter_is_played_and_seeded():
    net = load_network("chain-3").replace(strain_jitter=0.01)
    tx = send_network("PRR", net, TERNARY)
    assert tx.sync == "known"  # jitter moves no slot boundary
    played, nominal = tx.schedules[0], tx.nominal[0]
    np.testing.assert_array_equal(played.switch_times, nominal.switch_times)
    diff = played.levels - nominal.levels
    # every slot jittered (a level 0 pushed below 0 is clipped to 0)
    assert np.all((diff != 0) | (played.levels == 0)) and np.max(np.abs(diff)) < 5 * 0.01
    again = send_network("PRR", net, TERNARY)
    np.testing.assert_array_equal(again.schedules[0].levels, played.levels)
    assert tx.links[0].decoded_text == "PRR"
    # several senders may jitter (only their timing is refused)
    assert load_network("two-senders").replace(strain_jitter=0.01).timing(0)[
        "strain_jitter"] == 0.01


GOOD = ('Q = 40.0\ntopology = "row"\n[[gels]]\nname = "a"\nrole = "sender"\nposition = 0.0\n'
        '{a}[[gels]]\nname = "b"\nrole = "receiver"\nposition = 26.0\n{b}')


@pytest.mark.parametrize("args, field, words", [
    (["--set", "clock_error=0.6"], "clock_error", "less than 0.1"),
    (["--set", "clock_error=-0.5"], "clock_error", "greater than -0.1"),
    (["--set", "start_offset=-5"], "start_offset", "greater than or equal to 0"),
    (["--set", "strain_jitter=0.2"], "strain_jitter", "0.1"),
    (["--set", "start_offset=2300"], "start_offset", "preamble search"),
    # P3: a clock the slot search cannot find (it reported the frame on the search's
    # edge as synchronised, 15 of 33 symbols wrong)
    (["--set", "clock_error=0.08"], "clock_error", "preamble sync finds slots"),
    (["--set", "clock_error=-0.04"], "clock_error", "(got -0.04)"),
    (["--set", "clock_error=0.03", "--set", "clock_drift=0.01"], "clock_drift",
     "beyond what preamble sync searches"),
    # P4: the scene validator's refusal named the whole scene
    (["--set", "clock_error=0.09", "--set", "clock_drift=0.02"], "clock_drift",
     "clock_error + clock_drift = 0.11"),
    # P4: the sender's offset and the latency added, not the relay's own offset of 0
    (["--scene", "relay-row", "--set", "start_offset=1999"], "start_offset",
     "sender tx's start offset plus 250 tau of relay latency"),
    # P5: a bound whatever the sync (1e6 ran for 26 s on chain-3, minutes on relay-row)
    (["--set", "start_offset=1e6", "--sync", "known"], "start_offset", "bound on start"),
    (["--scene", "relay-row", "--set", "start_offset=1e6", "--sync", "known"],
     "start_offset", "(got 1000000.0)"),
    (["--sync", "telepathy"], "sync", "must be one of"),
    # several senders share one clock: a sender's own start is refused, naming it
    (["--two", 'start_offset = 10.0\n'], "gels[2].start_offset", "must equal a's (0)"),
    (["--two", 'clock_error = 0.01\n'], "gels[2].clock_error", "clocks of their own"),
    (["--file", "clock_error = 0.6\n", ""], "gels[0].clock_error", "less than 0.1"),
    (["--file", "clock_error = 0.05\nclock_drift = 0.06\n", ""], "gels[0].clock_drift",
     "(-0.1, 0.1)"),
    (["--file", "", "start_offset = 3.0\n"], "gels[1].start_offset", "held gel"),
])
def test_bad_sender_values_exit_2_naming_the_field(tmp_path, args, field, words):
    from typer.testing import CliRunner

    from hgchan.cli import app

    if args[0] == "--file":
        path = tmp_path / "net.toml"
        path.write_text(GOOD.format(a=args[1], b=args[2]))
        args = ["--scene", str(path)]
    elif args[0] == "--two":  # two senders, a and c, c with its own timing
        path = tmp_path / "net.toml"
        path.write_text(GOOD.format(a="", b="") + '[[gels]]\nname = "c"\nrole = "sender"\n'
                        'position = 52.0\n' + args[1])
        args = ["--scene", str(path), "--protocol", "binary"]
    elif "--scene" not in args:
        args = ["--scene", "chain-3", *args]
    res = CliRunner().invoke(app, ["network", "send", "PRR", *args])
    assert res.exit_code == 2, res.output
    assert "Traceback" not in res.output
    line = next(x for x in res.output.splitlines() if field in x)
    assert line.startswith(f"error: {field}:") and words in line, res.output


def test_the_json_reports_the_frames():
    from typer.testing import CliRunner

    from hgchan.cli import app

    res = CliRunner().invoke(app, ["network", "send", "PRR", "--scene", "chain-3", "--set",
                                   "start_offset=40", "--set", "clock_error=0.03", "--json"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    assert data["sync"] == "preamble"
    sync = data["links"][0]["sync"]
    assert abs(sync["t0"] - 40.0) < 5e-3 * 257.5 and sync["failed"] is None
    assert data["links"][0]["decoded_text"] == "PRR"
    # the preamble actually sent: paper-ternary's 0, 1, 2 is too short, the de Bruijn one
    assert data["preamble"] == {"tx": [0, 0, 1, 0, 2, 1, 1, 2, 2, 0]}
    # per message slot, and over the whole run (offset and preamble counted)
    rate = data["rate"]
    assert rate["raw_bits_per_tau"] == pytest.approx(np.log2(3) / SLOT)
    end = 40.0 + (10 + 9) * 1.03 * SLOT
    assert rate["frame_bits_per_tau"] == pytest.approx(9 * np.log2(3) / end, rel=1e-9)


def test_network_scene_checks_name_the_gel_field():
    net = load_network("chain-3")
    with pytest.raises(InputError) as info:
        _with_gels(net, g2={"clock_error": 0.01})
    assert info.value.field == "gels[1].clock_error"
    with pytest.raises(InputError) as info:
        _with_gels(net, tx={"clock_error": 0.6})
    assert info.value.field == "gels[0].clock_error"


# ------------------------------------------------------------------ the review's cases
@pytest.mark.parametrize("protocol, offset, clock", [
    ("paper-ternary", 1920.0, 0.0), ("paper-ternary", 1990.0, 0.03),
    ("binary", 1750.0, 0.0)])
def test_a_start_near_the_bound_is_found_not_the_idle_hold(protocol, offset, clock):
    """P1: within ~2.4 slots of the 8-slot bound a whole search window lay on the one level
    the idle hold and the de Bruijn preamble's first slots play (0, 0; binary 0, 0, 0);
    the fit set every rate equal with a residual of 7e-8 and the old search reported
    t0 = 0, slot 240.6 and 'MMM' (binary 'HP') with no warning. The start is found."""
    pr = load_protocol(protocol)
    net = load_network("chain-3").replace(start_offset=offset, clock_error=clock)
    tx = send_network("PRR", net, pr)
    link = tx.links[0]
    slot = (1 + clock) * (pr.dtau + pr.guard)
    assert abs(link.frame.t0 - offset) <= 5e-3 * slot, link.frame
    assert abs(link.frame.slot / slot - 1) <= 2.5e-4, link.frame
    assert link.decoded_text == "PRR" and not tx.warnings


def test_the_windows_are_the_located_frame():
    """A gel measures the windows of the frame it reports (a mutant that shifted the
    windows by slot/20, the reported frame not, survived every other test)."""
    from hgchan.network.link import receive_gel

    net = load_network("chain-3").replace(start_offset=40.0, clock_error=0.03)
    tx = send_network("PRR", net, TERNARY)
    rx = net.index("rx")
    stream = tx.nominal[0]
    got = receive_gel(tx.trace, rx, stream, net, tx.protocol, "zero-crossing",
                      "calibrated", net.physics.seed + rx, sync="preamble")
    assert got.frame == tx.links[0].frame
    f = got.frame
    k = np.arange(stream.n_slots)
    windows = got.periods.windows
    np.testing.assert_allclose([w.start for w in windows], f.boundary(k), atol=1e-9)
    np.testing.assert_allclose([w.end for w in windows], f.boundary(k + 1), atol=1e-9)


def test_relays_settle_on_a_longer_message_with_a_slow_sender():
    """P2: "HELLO" through relay-row, the sender 900 tau late and 3 % slow. Each relay's
    wait multiplies its located slot's pass-to-pass swing by n - 1 = 24; the starts took
    turns and the old loop ended unsettled after 12 passes. A relay now waits the largest
    wait its located frames called for (more is causal; it costs latency), and the run
    settles, each relay causal for the frame it reports."""
    net = load_network("relay-row").replace(start_offset=900.0, clock_error=0.03)
    tx = send_network("HELLO", net, TERNARY)
    assert tx.relay_settled and tx.relay_passes <= 6, tx.relay_passes
    assert not tx.warnings, tx.warnings
    assert tx.links[-1].decoded_text == "HELLO"
    n = tx.nominal[0].n_slots
    for r, rec in tx.relay_frames.items():
        f = rec["frame"]
        assert rec["wait"] >= _recorded_wait(f, n) - 1e-9
        played = tx.schedules[r]
        assert played.switch_times[played.n_slots - n] == pytest.approx(rec["start"])


def test_an_unsettled_run_reports_the_schedules_it_played(monkeypatch):
    """P2: a run that stops unsettled (here after one pass) reports the relays' schedules,
    starts and symbols that the trace played, not those re-planned after it: the trace
    is reproduced by simulating the reported schedules."""
    from hgchan.channel import channel_for
    from hgchan.network import link as netlink

    monkeypatch.setattr(netlink, "MAX_RELAY_PASSES", 1)
    net = load_network("relay-row").replace(start_offset=60.0)
    tx = send_network("PRR", net, TERNARY)
    assert not tx.relay_settled and tx.relay_passes == 1
    assert any("did not settle" in w for w in tx.warnings)
    h1, h2 = net.index("h1"), net.index("h2")
    n = tx.nominal[0].n_slots
    # the first guess played: one nominal slot per relay from t = 0
    for r, start in ((h1, SLOT), (h2, 2 * SLOT)):
        assert tx.relay_frames[r]["start"] == pytest.approx(start)
        sched = tx.schedules[r]
        assert sched.switch_times[sched.n_slots - n] == pytest.approx(start)
        np.testing.assert_array_equal(tx.nominal[r].symbols[-n:], sched.symbols[-n:])
    assert tx.links[-1].to_dict()["sync"]["source_t0"] == pytest.approx(2 * SLOT)
    again = channel_for(net).transmit(tx.schedules)
    np.testing.assert_allclose(again.width, tx.trace.width, rtol=0, atol=1e-12)


#: slot of the binary protocol (what two-senders is sent with)
BINARY = load_protocol("binary")


@pytest.mark.parametrize("access, offset, clock, ternary", [
    ("joint", 300.0, 0.02, False), ("tdma", 113.0, -0.03, False),
    ("joint", 300.0, 0.02, True)])
def test_several_senders_on_one_clock_are_found_from_their_preambles(access, offset, clock,
                                                                     ternary):
    """Two senders played by one controller: one start offset and one clock. Every
    receiving gel finds the frame from the slots where it knows what each sender plays
    (the joint preamble: a de Bruijn sequence over the four binary combinations, or the
    nine ternary ones forward and backward; or the interleaved preambles of tdma), with
    each combination one label of the search. Tolerances: the one-sender case's above
    (the receiver hears both senders directly). Measured (joint 300/+2 %, 113/-3 %; tdma
    300/+2 %, 70/+3 %; ternary joint 300/+2 %): t0 0.03-0.16 tau early, the slot within
    2.5e-5. Before the ternary preamble recurred, each of its nine combinations played
    once fitted at every shift, and t0 came out at 555 tau, reported synchronised."""
    net = load_network("two-senders").replace(start_offset=offset, clock_error=clock)
    protocol = BINARY
    if ternary:  # tx2 at half of paper-ternary's levels
        data = net.to_dict()
        data["gels"][2]["levels"] = [0.0, 0.07, 0.14]
        net, protocol = network_from_dict(data), TERNARY
    tx = send_network(["PR", "OK"], net, protocol, access=access)
    assert tx.sync == "preamble" and not tx.warnings
    slot = (1 + clock) * (protocol.dtau + protocol.guard)
    assert [link.decoded_text for link in tx.links] == ["PR", "OK"]
    for link in tx.links:
        assert abs(link.frame.t0 - offset) <= 5e-3 * slot, (link.name, link.frame)
        assert abs(link.frame.slot / slot - 1) <= 2.5e-4, (link.name, link.frame)
        assert link.source_frame == pytest.approx((offset, slot))
    if offset > slot:  # the nominal windows, more than a slot off, learn the wrong periods
        known = send_network(["PR", "OK"], net, protocol, access=access, sync="known")
        assert [link.decoded_text for link in known.links] != ["PR", "OK"]


# ------------------------------------------------------------------ a drifting clock
def test_the_wait_for_a_drifting_frame():
    """The relay plays symbol k from B_1 + w + k own and has decided it at B_{k+1}; with
    B_k = t0 + s k + g k^2 / 2, B_{k+1} - B_1 - k own = k (s - own) + g k (k + 2) / 2,
    largest at k = n - 1 for s >= own and g >= 0; with g = 0 it is (n - 1)(s - own)."""
    from hgchan.receiver.sync import Frame

    n, own = 25, 250.0
    flat = Frame(40.0, 255.0, 0.06, 0.003, 0.0, np.inf)
    assert _frame_wait(flat, n, own) == pytest.approx((n - 1) * (255.0 - own))
    drifting = Frame(40.0, 255.0, 0.06, 0.003, 0.0, np.inf, drift=0.2)
    assert _frame_wait(drifting, n, own) == pytest.approx(
        (n - 1) * (255.0 - own) + 0.2 * (n - 1) * (n + 1) / 2)
    # the reach check's model of a source's frame: sender_schedule's clock, from t = 0
    played = _played_frame_model({"clock_error": 0.02, "clock_drift": 0.01}, own, n)
    assert played.boundary(n) == pytest.approx(n * own * (1 + 0.02 + 0.01 / 2))
    assert _frame_wait(played, n, own) == pytest.approx(
        (n - 1) * 0.02 * own + 0.01 * own / n * (n - 1) * (n + 1) / 2)


@pytest.mark.parametrize("d", [0.03, pytest.param(-0.03, marks=pytest.mark.slow)])
def test_a_receiver_follows_a_drifting_sender(d):
    """chain-3, the sender 40 tau late, its clock drifting by d over the frame: the
    receiver locates the start, the slot at the start (the nominal one: no clock error)
    and the drift g = d SLOT / N per slot, each within the uncertainty it reports (and
    the start within the two-gel tolerance, 5e-3 of a slot), and decodes PRR. Before,
    one slot length fitted the preamble: the start came out biased by about
    d P^2 SLOT / 12 N (1.3 tau)."""
    net = load_network("chain-3").replace(start_offset=40.0, clock_drift=d)
    tx = send_network("PRR", net, TERNARY)
    assert tx.sync == "preamble" and not tx.warnings, tx.warnings
    (link,) = tx.links
    f, N = link.frame, tx.nominal[0].n_slots
    assert link.decoded_text == "PRR" and f.followed == N
    assert abs(f.t0 - 40.0) <= min(f.t0_uncertainty, 5e-3 * SLOT), f
    assert abs(f.slot - SLOT) <= f.slot_uncertainty, f
    assert abs(f.drift - d * SLOT / N) <= f.drift_uncertainty, f
    record = link.to_dict()["sync"]
    assert record["drift"] == f.drift and record["followed_slots"] == N


@pytest.mark.slow
@pytest.mark.parametrize("access", ["joint", "tdma"])
def test_several_senders_on_one_drifting_clock(access):
    """two-senders on one controller, 300 tau late, its clock from 0 to +3 % (joint) or
    0 to -3 % (tdma) over the frame: each receiver follows the clock from the combinations
    it knows in the preambles and decodes both texts."""
    d = 0.03 if access == "joint" else -0.03
    net = load_network("two-senders").replace(start_offset=300.0, clock_drift=d)
    tx = send_network(["PR", "OK"], net, BINARY, access=access)
    slot = BINARY.dtau + BINARY.guard
    assert tx.sync == "preamble" and not tx.warnings, tx.warnings
    assert [link.decoded_text for link in tx.links] == ["PR", "OK"]
    N = tx.nominal[net.senders[0]].n_slots
    for link in tx.links:
        f = link.frame
        assert f.followed == N
        assert abs(f.t0 - 300.0) <= min(f.t0_uncertainty, 5e-3 * slot), (link.name, f)
        assert abs(f.slot - slot) <= f.slot_uncertainty, (link.name, f)
        assert abs(f.drift - d * slot / N) <= f.drift_uncertainty, (link.name, f)


@pytest.mark.slow
def test_a_relay_chain_follows_a_drifting_sender():
    """relay-row, the sender 60 tau late and drifting by +2 % over the frame: each relay
    follows the frame it hears and waits for its slowest slots (_frame_wait); PRR
    reaches the end with no causality warning."""
    net = load_network("relay-row").replace(start_offset=60.0, clock_drift=0.02)
    tx = send_network("PRR", net, TERNARY)
    assert tx.relay_settled and not tx.warnings, tx.warnings
    assert tx.links[-1].decoded_text == "PRR"
    f0 = tx.relay_frames[net.index("h1")]["frame"]  # f0 hears the sender
    N = tx.nominal[0].n_slots
    assert abs(f0["t0"] - 60.0) <= f0["t0_uncertainty"]
    assert abs(f0["drift"] - 0.02 * SLOT / N) <= f0["drift_uncertainty"]
