"""Preamble synchronisation: an unknown start offset in [0, dtau), a sender clock 2 % fast
or slow, leading silence; bad input names the field.

A drifting clock (issue 20): the sender's slot boundaries lie at
B_k = lead + (1 + c0) k dtau + d (k dtau)^2 / (2 N dtau) (hgchan.link.sender_schedule, N
slots), so the slot at the frame start is (1 + c0) dtau and it grows by g = d dtau / N per
slot. One slot length fitted to the preamble and extrapolated put a 2 % drift's start
7.5 tau early (PRR at 250 tau; reported resolution 0.06 tau) and the windows of 300 slots
1-3 slots off (126-131 of 300 symbols wrong, 36-115 of them called "ok"). Each located
value is compared with the sender's and with the uncertainty it reports.
"""

from __future__ import annotations

import numpy as np
import pytest
from _phase import phase_crossings  # tests/helpers/_phase.py

from hgchan.errors import InputError
from hgchan.link import send
from hgchan.protocols import load_protocol
from hgchan.scenes import load_scene

DTAU = 100.0


@pytest.fixture(scope="module")
def setup():
    return load_scene("paper-send-signal"), load_protocol("paper-ternary", {"dtau": DTAU})


@pytest.mark.parametrize("sender", [
    {"start_offset": 0.37 * DTAU},
    {"start_offset": 0.93 * DTAU},
    {"clock_error": 0.02},
    {"clock_error": -0.02, "start_offset": 0.6 * DTAU},
    {"silence": 3 * DTAU, "start_offset": 0.2 * DTAU},
])
def test_preamble_sync_decodes_prr(setup, sender):
    scene, protocol = setup
    tx = send("PRR", scene, protocol, decoder="viterbi", sync="preamble", sender=sender)
    assert tx.decoded_text == "PRR"


def test_known_sync_is_fooled_by_the_same_offset(setup):
    # the receiver's fixed windows straddle two symbols each: the control that shows
    # the preamble search above does the work
    scene, protocol = setup
    tx = send("PRR", scene, protocol, decoder="viterbi", sync="known",
              sender={"clock_error": 0.02})
    assert tx.decoded_text != "PRR"


def test_preamble_too_short_to_synchronise(setup):
    scene, protocol = setup  # the protocol's preamble is 0, 1, 2
    with pytest.raises(InputError) as info:
        send("PRR", scene, protocol, decoder="calibrated", sync="preamble")
    assert info.value.field == "preamble"


def test_unknown_sync(setup):
    scene, protocol = setup
    with pytest.raises(InputError) as info:
        send("PRR", scene, protocol, sync="telepathy")
    assert info.value.field == "sync"


# ------------------------------------------------------------------ a drifting clock
#: the de Bruijn preamble of the viterbi decoder (ternary, order 2, twice)
PREAMBLE = [0, 0, 1, 0, 2, 1, 1, 2, 2, 0] * 2


def _sender_bounds(n_slots, dtau, offset, c0, d):
    """The sender's slot boundaries (hgchan.link.sender_schedule's time model)."""
    s = np.arange(n_slots + 1) * dtau
    return offset + (1 + c0) * s + d * s**2 / (2 * n_slots * dtau)


def _follow(n, dtau, offset, c0, d, seed=0):
    from hgchan.receiver.sync import follow_clock, locate_frame

    symbols = PREAMBLE + list(np.random.default_rng(seed).integers(0, 3, n))
    bounds = _sender_bounds(len(symbols), dtau, offset, c0, d)
    c = phase_crossings(symbols, bounds)
    frame = locate_frame(c, PREAMBLE, 3, dtau, max_offset=offset + dtau)
    return frame, follow_clock(c, frame, PREAMBLE, 3, len(symbols), dtau), bounds


@pytest.mark.parametrize("dtau, n, c0, d", [
    (60.0, 300, 0.0, 0.035), (60.0, 300, 0.0, -0.035), (250.0, 3, 0.0, 0.03),
    (250.0, 3, 0.0, -0.03), (60.0, 29, 0.035, -0.07), (250.0, 29, -0.035, 0.07)])
def test_the_followed_clock_is_the_senders(dtau, n, c0, d):
    """Crossings of the phase model itself on the sender's boundaries: the model the fit
    assumes, so the start, the slot and its drift come out exact (to the Gauss-Newton
    stopping step, 1e-6 of a slot) and every window boundary with them; the clock range's
    extremes (c0 and c0 + d at -+3.5 %) included."""
    frame, followed, bounds = _follow(n, dtau, 100.0, c0, d)
    N = len(PREAMBLE) + n
    assert followed.followed == N
    assert followed.t0 == pytest.approx(100.0, abs=1e-4 * dtau)
    assert followed.slot == pytest.approx((1 + c0) * dtau, rel=1e-6)
    assert followed.drift == pytest.approx(d * dtau / N, rel=1e-4)
    np.testing.assert_allclose(followed.boundaries, bounds, rtol=0, atol=1e-3 * dtau)
    assert abs(followed.t0 - 100.0) <= followed.t0_uncertainty


def test_one_slot_length_over_the_message_misses_the_drifting_slots():
    """The control: the preamble's start and slot with the old constant slot (the
    clock's drift dropped) put the 300-slot frame's last boundary d N dtau / 2 = 3.2
    slots off; the followed boundaries are the sender's (above)."""
    frame, followed, bounds = _follow(300, 60.0, 100.0, 0.0, 0.02)
    N = len(PREAMBLE) + 300
    constant = frame.t0 + N * frame.slot
    assert abs(constant - bounds[-1]) > 3 * 60.0
    assert abs(followed.boundaries[-1] - bounds[-1]) < 1e-3 * 60.0


def test_a_clock_that_slips_is_refused_not_followed():
    """A clock that slips 0.3 slot at slot 100 is not of the time model: no quadratic
    explains the slots after the slip, and the follower says it lost the clock instead
    of decoding the windows."""
    from hgchan.receiver.sync import SyncError, follow_clock, locate_frame

    symbols = PREAMBLE + list(np.random.default_rng(4).integers(0, 3, 300))
    bounds = _sender_bounds(len(symbols), 60.0, 100.0, 0.0, 0.0)
    bounds[100:] += 0.3 * 60.0
    c = phase_crossings(symbols, bounds)
    frame = locate_frame(c, PREAMBLE, 3, 60.0, max_offset=160.0)
    with pytest.raises(SyncError, match="slot clock was lost"):
        follow_clock(c, frame, PREAMBLE, 3, len(symbols), 60.0)


def _truth_check(tx, offset, c0, d, dtau):
    """The located frame against the sender's (each value within its reported
    uncertainty, and the start within the tolerance of tests/receiver/test_sync_truth.py,
    5e-3 of a slot), and no window decoded wrong and called ok."""
    f, N = tx.frame, tx.schedule.n_slots
    assert f.followed == N
    assert abs(f.t0 - offset) <= min(f.t0_uncertainty, 5e-3 * dtau), f
    assert abs(f.slot - (1 + c0) * dtau) <= f.slot_uncertainty, f
    assert abs(f.drift - d * dtau / N) <= f.drift_uncertainty, f
    end = _sender_bounds(N, dtau, offset, c0, d)[-1]
    assert abs(f.boundaries[-1] - end) <= f.end_uncertainty, f
    wrong = tx.decoded.symbols != tx.sent_symbols
    assert not np.any(wrong & ~tx.flagged)


def test_the_reported_drift_locates_the_true_start_from_the_cli():
    """The case of the report: ``hgchan send PRR --sync preamble --set start_offset=100
    --set clock_drift=0.02`` (dtau 250, 20 preamble and 9 message slots) located
    t0 = 92.5 (a resolution of 0.06 tau reported). Now within 5e-3 of a slot and within
    the uncertainty it reports; the --json record says how many slots it followed."""
    import json

    from typer.testing import CliRunner

    from hgchan.cli import app

    res = CliRunner().invoke(app, ["send", "PRR", "--decoder", "viterbi", "--sync",
                                   "preamble", "--set", "start_offset=100", "--set",
                                   "clock_drift=0.02", "--json"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    sync = data["sync"]
    assert data["decoded_text"] == "PRR" and data["unflagged_errors"] == 0
    N = len(data["preamble_windows"]) + len(data["symbols"]) + data["tail_slots"]
    assert sync["followed_slots"] == N == 29  # viterbi sends no tail slot at dtau 250
    assert abs(sync["t0"] - 100.0) <= min(sync["t0_uncertainty"], 5e-3 * 250.0)
    assert abs(sync["slot"] - 250.0) <= sync["slot_uncertainty"]
    assert abs(sync["drift"] - 0.02 * 250.0 / N) <= sync["drift_uncertainty"]


@pytest.mark.slow
@pytest.mark.parametrize("dtau, text, offset, d", [
    (250.0, "PRR", 100.0, -0.02), (250.0, "SOFT MATTER", 150.0, 0.03),
    (250.0, "SOFT MATTER", 0.0, -0.03)])
def test_a_drift_of_either_sign_is_followed(dtau, text, offset, d):
    scene = load_scene("paper-send-signal")
    protocol = load_protocol("paper-ternary", {"dtau": dtau})
    tx = send(text, scene, protocol, decoder="viterbi", sync="preamble",
              sender={"start_offset": offset, "clock_drift": d})
    _truth_check(tx, offset, 0.0, d, dtau)
    assert tx.decoded_text == text


@pytest.mark.slow
@pytest.mark.parametrize("d, c0", [(0.035, 0.0), (-0.035, 0.0), (0.07, -0.035)])
def test_300_slots_at_dtau_60_under_a_drift_decode_with_no_unflagged_error(d, c0):
    """300 message slots at dtau 60: before, 126-131 symbols wrong (a 2 % drift), most
    called ok; the clock range's extreme (-3.5 % to +3.5 % over the message) included."""
    from hgchan.link import send_symbols

    protocol = load_protocol("paper-ternary", {"dtau": 60.0})
    symbols = np.random.default_rng(300).integers(0, 3, 300)
    tx = send_symbols(symbols, load_scene("paper-send-signal"), protocol, decoder="viterbi",
                      sync="preamble",
                      sender={"start_offset": 100.0, "clock_error": c0, "clock_drift": d})
    _truth_check(tx, 100.0, c0, d, 60.0)
    assert tx.symbol_errors == 0


@pytest.mark.parametrize("drift", [0.04, -0.04])
def test_a_drift_beyond_the_clock_range_exits_2_in_one_line(drift):
    """A drift alone that ends the clock at +-4 %, beyond the +-3.5 % the slot search and
    the follower cover (hgchan.link.check_sync_clock): refused before the channel runs,
    one line naming clock_drift and its value."""
    from typer.testing import CliRunner

    from hgchan.cli import app

    res = CliRunner().invoke(app, ["send", "PRR", "--decoder", "viterbi", "--sync",
                                   "preamble", "--set", f"clock_drift={drift}"])
    assert res.exit_code == 2, res.output
    (line,) = res.output.strip().splitlines()
    assert line.startswith("error: clock_drift:") and f"(got {drift})" in line, line
