"""The sender's slow clock drift and strain jitter (scene fields clock_drift and
strain_jitter, hgchan.link.sender_schedule) against what they should do.

Clock drift: the clock error goes linearly from c0 to c0 + d over the transmission of
N nominal slots (duration S = N dtau), so nominal time s is played at
(1 + c0) s + d s^2 / 2S. The sync fits the start, the slot at the start and its drift
g = d dtau / N per slot (hgchan.receiver.sync, "Time model"). Before, it fitted one
slot to the P slots of the preamble: the least-squares line through s^2 on [0, L]
(L = P dtau) is L s - L^2/6, so the start moved by -d P^2 dtau / (12 N) (0.65 tau here;
7.5 tau for PRR at 250 tau), which the test allowed. Tolerances now: the
test_sync_truth ones (5e-3 of a slot, 2.5e-4 relative), and each value within the
uncertainty the frame reports.

Strain jitter: a window's period follows the strain of its slot, T_k ~ T(E) + T'(E)
(E_k - E), so the periods spread by |T'| times the spread of the played strains. T' is
measured on the channel itself (two constant-strain runs 0.04 apart), independently of
the jitter; the played strains come from sender_schedule with the same seed. Tolerance
5 %: the law's curvature over +-2 sigma (measured ratio 1.01-1.02 on three seeds).
"""

from __future__ import annotations

import numpy as np
import pytest
from typer.testing import CliRunner

from hgchan.cli import app
from hgchan.link import send, send_symbols, sender_schedule
from hgchan.protocols import load_protocol
from hgchan.scenes import load_scene
from hgchan.transmitter import transmit

SCENE = load_scene("paper-send-signal")


@pytest.mark.parametrize("drift", [0.01, -0.01])
def test_sync_locates_the_frame_under_a_slow_clock_drift(drift):
    dtau, offset = 100.0, 37.0
    protocol = load_protocol("paper-ternary", {"dtau": dtau})
    tx = send("SOFT MATTE", SCENE.replace(start_offset=offset, clock_drift=drift), protocol,
              decoder="viterbi", sync="preamble")
    P, N = tx.schedule.preamble, tx.schedule.n_slots
    assert (P, N) == (20, 51)  # the de Bruijn preamble twice, 30 symbols, the tail slot
    f = tx.frame
    assert abs(f.slot / dtau - 1) <= 2.5e-4 and abs(f.slot - dtau) <= f.slot_uncertainty
    assert abs(f.drift - drift * dtau / N) <= f.drift_uncertainty
    assert abs(f.t0 - offset) <= min(5e-3 * dtau, f.t0_uncertainty)
    assert tx.decoded_text == "SOFT MATTE"


def test_strain_jitter_spreads_the_periods_by_the_slope_of_the_period_law():
    dtau, sigma, E = 250.0, 0.02, 0.2
    periods = []
    for e in (E - 0.02, E + 0.02):
        p = load_protocol("paper-ternary", {"dtau": dtau, "levels": [e, 0.3, 0.4]})
        periods.append(send_symbols(np.zeros(3, int), SCENE, p).decoded.periods[-1])
    slope = (periods[1] - periods[0]) / 0.04                      # about -56 tau
    protocol = load_protocol("paper-ternary", {"dtau": dtau})     # level 1 = 0.2
    symbols = np.ones(40, int)
    tx = send_symbols(symbols, SCENE.replace(strain_jitter=sigma, seed=3), protocol)
    played = sender_schedule(transmit(symbols, protocol.levels, dtau), strain_jitter=sigma,
                             seed=3).levels
    assert np.std(played) == pytest.approx(sigma, rel=3 / np.sqrt(2 * 40))
    measured = tx.decoded.periods[1:]          # the first window holds the start-up
    assert np.std(measured) == pytest.approx(abs(slope) * np.std(played[1:]), rel=0.05)
    # without jitter the same channel's periods do not spread at all
    still = send_symbols(symbols[:6], SCENE, protocol).decoded.periods[1:]
    assert np.std(still) < 1e-3 * np.std(measured)


def test_jitter_is_seeded_and_the_nominal_schedule_is_kept_without_it():
    nominal = transmit([0, 1, 2, 1], [0.0, 0.2, 0.4], 60.0)
    assert sender_schedule(nominal) is nominal
    a = sender_schedule(nominal, strain_jitter=0.01, seed=5).levels
    assert np.array_equal(a, sender_schedule(nominal, strain_jitter=0.01, seed=5).levels)
    assert not np.array_equal(a, sender_schedule(nominal, strain_jitter=0.01, seed=6).levels)
    # the drift: the last switch at (1 + c0 + d/2) S, the first slot (1 + c0) dtau + O(d)
    drifted = sender_schedule(nominal, clock_error=0.01, clock_drift=0.02).switch_times
    assert drifted[-1] == pytest.approx(240.0 * (1 + 0.01 + 0.01))
    assert drifted[1] == pytest.approx(60.0 * 1.01 + 0.02 * 60.0**2 / 480.0)


@pytest.mark.parametrize("setting, field", [
    ("clock_drift=0.2", "clock_drift"), ("clock_drift=-0.1", "clock_drift"),
    ("clock_drift=nan", "clock_drift"), ("strain_jitter=-0.01", "strain_jitter"),
    ("strain_jitter=0.5", "strain_jitter"), ("strain_jitter=abc", "strain_jitter"),
    ("clock_drift=0.05", "clock_drift")])
def test_bad_values_are_refused_in_one_line(setting, field):
    extra = ["--set", "clock_error=0.08"] if setting == "clock_drift=0.05" else []
    res = CliRunner().invoke(app, ["send", "P", "--set", setting, *extra])
    assert res.exit_code == 2
    (line,) = res.output.strip().splitlines()
    assert field in line


def test_scenes_show_lists_the_new_fields():
    res = CliRunner().invoke(app, ["scenes", "show", "paper-send-signal"])
    assert res.exit_code == 0
    assert "clock_drift = 0.0" in res.stdout and "strain_jitter = 0.0" in res.stdout
