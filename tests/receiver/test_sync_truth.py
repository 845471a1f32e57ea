"""Preamble sync against the truth: the located frame start and slot length are compared
with the offset and the clock error the sender was given, for both signs of clock error and
messages of 3, ~30 and ~300 slots; the search uses neither the record's end nor the
message length.

Tolerances: the frame start within 5e-3 of a slot and the slot length within 2.5e-4 of it
relative. Measured on these cases: at most 2.5e-3 slot (0.16 tau of 250, 0.13 of 60) and
1.3e-4; the old grid's step (1/20 of a slot, which every earlier test let pass) is 10x the
start tolerance.
"""

from __future__ import annotations

import numpy as np
import pytest
from _phase import phase_crossings  # tests/helpers/_phase.py

from hgchan.errors import InputError
from hgchan.link import send
from hgchan.protocols import load_protocol
from hgchan.receiver.sync import SyncError, locate_frame
from hgchan.scenes import load_scene

DTAU = 100.0
TEXTS = {3: "P", 30: "SOFT MATTE", 300: "THE QUICK BROWN FOX JUMPS OVER THE LAZY DOG " * 2
         + "AND RUNS AWAY"}


@pytest.fixture(scope="module")
def setup():
    return load_scene("paper-send-signal"), load_protocol("paper-ternary", {"dtau": DTAU})


@pytest.mark.parametrize("slots", [3, 30, 300])
@pytest.mark.parametrize("offset, clock", [(37.0, -0.02), (37.0, 0.02), (113.0, -0.03),
                                           (0.0, 0.03), (250.0, 0.0)])
def test_located_frame_matches_the_truth(setup, slots, offset, clock):
    scene, protocol = setup
    text = TEXTS[slots]
    assert abs(len(protocol.encode(text)) - slots) <= 12
    tx = send(text, scene.replace(start_offset=offset, clock_error=clock), protocol,
              decoder="viterbi", sync="preamble")
    f = tx.frame
    slot = (1 + clock) * DTAU
    assert abs(f.t0 - offset) <= 5e-3 * slot
    assert abs(f.slot / slot - 1) <= 2.5e-4
    assert tx.decoded_text == text


def test_a_fast_clock_no_longer_returns_a_negative_start(setup):
    """The case of the report: slots 2 % short, offset 37 tau, "SOFT MATTER"."""
    scene, _ = setup
    protocol = load_protocol("paper-ternary", {"dtau": 250.0})
    tx = send("SOFT MATTER", scene.replace(start_offset=37.0, clock_error=-0.02), protocol,
              decoder="viterbi", sync="preamble")
    assert tx.frame.t0 >= 0 and abs(tx.frame.t0 - 37.0) < 1.0
    assert tx.decoded_text == "SOFT MATTER"


def test_no_oscillation_is_refused_not_decoded():
    """A flat record has no crossings: the sync says so instead of returning a frame."""
    with pytest.raises(SyncError, match="no frame start"):
        locate_frame(np.empty(0), [0, 0, 1, 0, 2, 1, 1, 2, 2], 3, 100.0)


def test_an_offset_beyond_the_search_is_refused(setup):
    scene, protocol = setup
    with pytest.raises(InputError) as info:
        send("P", scene.replace(start_offset=9 * DTAU), protocol, decoder="viterbi",
             sync="preamble")
    assert info.value.field == "start_offset"


@pytest.mark.parametrize("field, value", [("start_offset", -1.0), ("clock_error", 0.5),
                                          ("clock_error", -0.1)])
def test_bad_sender_timing(setup, field, value):
    from hgchan.errors import InputError

    scene, _ = setup
    with pytest.raises(InputError, match=field):  # InvalidFields: Scene.replace's refusal
        scene.replace(**{field: value})


# ------------------------------------------------------------------ the search's edges
#: a de Bruijn preamble that starts with two slots of its first level: the idle hold before
#: it plays that level too, so the record is one held level until two slots in
DEBRUIJN = [0, 0, 1, 0, 2, 1, 1, 2, 2, 0]
def _crossings(symbols, t0, slot, *, hold=True, phase=0.3):
    """The upward crossings of the phase model (tests/helpers/_phase.py): ``symbols``
    from ``t0`` in slots of ``slot``, the first one's level held before (``hold``; else
    no crossing before ``t0``)."""
    bounds = t0 + slot * np.arange(len(symbols) + 1)
    return phase_crossings(symbols, bounds, hold=hold, phase=phase)


MESSAGE = list(np.random.default_rng(1).integers(0, 3, 30))


@pytest.mark.parametrize("t0, clock, hold", [
    (1920.0, 0.0, True), (1990.0, 0.03, True), (1950.0, -0.03, True),
    (1990.0, 0.03, False)])
def test_a_start_near_the_bound_is_found_not_the_held_level(t0, clock, hold):
    """Within 2.4 slots of the 8-slot bound a whole search window lies on the one level
    the idle hold and the preamble's first two slots play: every rate comes out equal and
    the residual near 0 (the old search returned t0 = 0.6-6 tau, slot 241.5). Such a
    window is no candidate; the truth is. Without the hold (no crossing before t0) the
    intervals of the last three slots alone fit a wrong frame exactly: a candidate must
    have intervals in most of the preamble's slots."""
    slot = (1 + clock) * 250.0
    frame = locate_frame(_crossings(DEBRUIJN + MESSAGE, t0, slot, hold=hold), DEBRUIJN, 3,
                         250.0)
    assert abs(frame.t0 - t0) <= 5e-3 * slot and abs(frame.slot / slot - 1) <= 2.5e-4


def test_a_record_on_one_level_is_refused():
    """Crossings of one held level: any assignment of the preamble's levels fits them with
    equal rates; the sync says it sees no level change instead of returning a frame."""
    with pytest.raises(SyncError, match="better than one common period"):
        locate_frame(52.99 * np.arange(1, 80), DEBRUIJN, 3, 250.0)


@pytest.mark.parametrize("clock", [0.06, -0.06, 0.08])
def test_a_clock_outside_the_slot_search_is_refused(clock):
    """The best slot of a clock beyond the search (+-3.5 %) lies on its edge: refused
    (the old search returned a frame 28-36 tau off, residual 0.024-0.030)."""
    with pytest.raises(SyncError, match="edge of the search"):
        locate_frame(_crossings(DEBRUIJN + MESSAGE, 300.0, (1 + clock) * 250.0), DEBRUIJN,
                     3, 250.0)


def test_a_clock_at_the_end_of_the_range_is_found():
    for clock in (0.035, -0.035):
        slot = (1 + clock) * 250.0
        frame = locate_frame(_crossings(DEBRUIJN + MESSAGE, 300.0, slot), DEBRUIJN, 3, 250.0)
        assert abs(frame.slot / slot - 1) <= 2.5e-4 and abs(frame.t0 - 300.0) <= 5e-3 * slot


@pytest.mark.parametrize("slots", [7.68, 7.96])
def test_two_gels_near_the_bound_decode_the_text(slots):
    """The review's case: ``hgchan send PRR --sync preamble --decoder calibrated --set
    protocol.preamble=[0,0,1,0,2,1,1,2,2,0] --set start_offset=1920`` gave PRR -> F (the
    frame at t0 = 0, slot 240.6, residual 7e-8)."""
    scene = load_scene("paper-send-signal")
    protocol = load_protocol("paper-ternary", {"preamble": DEBRUIJN})
    offset = slots * protocol.dtau
    tx = send("PRR", scene.replace(start_offset=offset), protocol, decoder="calibrated",
              sync="preamble")
    assert abs(tx.frame.t0 - offset) <= 5e-3 * protocol.dtau
    assert tx.decoded_text == "PRR" and not tx.warnings
    assert tx.to_dict()["sync"]["preamble"] == DEBRUIJN  # the preamble sent, in --json


@pytest.mark.parametrize("sender, field", [
    ({"clock_error": 0.05}, "clock_error"), ({"clock_error": -0.04}, "clock_error"),
    ({"clock_error": 0.03, "clock_drift": 0.01}, "clock_drift")])
def test_a_clock_the_search_cannot_find_is_refused_as_input(setup, sender, field):
    scene, protocol = setup
    with pytest.raises(InputError) as info:
        send("P", scene, protocol, decoder="viterbi", sync="preamble", sender=sender)
    assert info.value.field == field and info.value.value == sender[field]


def test_the_windows_are_the_located_frames(setup):
    """The receiver measures the windows of the frame it located (a mutant that shifted
    the windows by slot/20, the reported frame not, passed every other test): the
    boundaries of its followed clock, t0 + s k + g k^2 / 2, each window's guard scaled
    by its slot's length."""
    scene, protocol = setup
    tx = send("PRR", scene.replace(start_offset=37.0, clock_error=0.02, clock_drift=0.01),
              protocol, decoder="viterbi", sync="preamble")
    f = tx.frame
    k = np.arange(tx.schedule.n_slots + 1)
    bounds = f.t0 + k * f.slot + 0.5 * f.drift * k**2
    np.testing.assert_allclose(f.boundaries, bounds, rtol=0, atol=1e-9)
    np.testing.assert_allclose(f.boundary(k), bounds, rtol=0, atol=1e-9)
    starts = [w.start for w in tx.window_periods.windows]
    ends = [w.end for w in tx.window_periods.windows]
    np.testing.assert_allclose(starts, bounds[:-1] + protocol.guard * np.diff(bounds) / DTAU,
                               rtol=0, atol=1e-9)
    np.testing.assert_allclose(ends, bounds[1:], rtol=0, atol=1e-9)


def test_the_clock_at_the_end_is_refused_naming_clock_drift(setup):
    """``--set clock_error=0.09 --set clock_drift=0.02`` said ``scene: value error ...
    (got {the whole scene})``: the refusal names clock_drift and its value."""
    from hgchan.errors import InvalidFields

    scene, _ = setup
    with pytest.raises(InvalidFields) as info:
        scene.replace(clock_error=0.09, clock_drift=0.02)
    err = info.value
    assert err.field == "scene.clock_drift" and err.value == 0.02
    assert "clock_error + clock_drift = 0.11" in err.message
