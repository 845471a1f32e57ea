"""The receiver's sensor (hgchan.receiver.sensor): camera frames, pixel quantisation and
baseline drift, against exact signals, the real channel and the command line.

Where each number comes from is said in each test: the frame bound from where linear
interpolation puts a crossing between the frames around a jump, the quantisation result
from the periodicity of a memoryless map of a periodic signal, the drift bound from the
running mean of a linear function, the swing of gel 1 from a1 = a0 / Phi1 with Phi1 in
{1, Phi_inf}.
"""

from __future__ import annotations

import doctest
import math

import numpy as np
import pytest
from _signals import square_width  # tests/helpers/_signals.py (PHASE = its phase, 3.1)
from typer.testing import CliRunner

import hgchan.receiver.sensor as sensor_module
from hgchan.cli import app
from hgchan.errors import InputError
from hgchan.link import observe_width
from hgchan.receiver import make_receiver
from hgchan.receiver.sensor import NOISE_FRAME, Sensor, check_frame_interval

T = 50.0         # period of the test signals [tau]
DTAU = 250.0     # window: five periods
N_WINDOWS = 4
T_END = N_WINDOWS * DTAU


def windows():
    return np.array([[k * DTAU, (k + 1) * DTAU] for k in range(N_WINDOWS)])


def test_doctests():
    assert doctest.testmod(sensor_module).failed == 0


def test_ideal_sensor_returns_the_trace_itself():
    t, w = square_width(T, 0.05, T_END)
    out = Sensor().observe(t, w)
    assert out[0] is t and out[1] is w


def test_noise_alone_is_the_former_observation():
    # before the sensor fields, observe_width sampled every 0.05 tau and added
    # N(0, (noise * swing)^2) from default_rng(seed): the same numbers must come out
    t, w = square_width(T, 0.05, T_END)
    got_t, got_w = observe_width(t, w, 0.03, 7)
    grid = np.arange(t[0], t[-1], 0.05)
    expect = np.interp(grid, t, w) + np.random.default_rng(7).normal(
        0.0, 0.03 * (w.max() - w.min()), grid.size)
    assert NOISE_FRAME == 0.05
    np.testing.assert_array_equal(got_t, grid)
    np.testing.assert_array_equal(got_w, expect)


@pytest.mark.parametrize("duty", [0.05, 0.5])
@pytest.mark.parametrize("frame", [0.7, 1.0, 2.3])
def test_square_wave_sampled_at_frame_interval_gives_the_period_within_a_frame(duty, frame):
    """Frames f_j = j*frame; a jump at t_u lies in [f_j, f_{j+1}). Linear interpolation
    puts the crossing of the (here constant) running mean m at f_j + frame*(m - lo)/(hi - lo),
    the same fraction c for every upward jump, so each crossing is off by
    f_j + c*frame - t_u, in (c*frame - frame, c*frame]: an interval of length frame. Two
    such errors differ by less than one frame: |period - T| < frame (the running mean, and
    with it c, varies a little along the record; the largest error here is 0.75 frame).
    It needs a frame inside every pulse, duty * T > frame: a 2.5 tau pulse seen every
    3.7 tau is missed now and then, and the period doubles."""
    assert duty * T > frame
    t, w = square_width(T, duty, T_END)
    ft, fw = Sensor(frame_interval=frame).observe(t, w)
    assert np.allclose(np.diff(ft), frame)
    out = make_receiver("zero-crossing").receive(ft, fw, windows())
    for wp in out:
        assert wp.periods.size >= 3, wp
        assert np.all(np.abs(wp.periods - T) < frame), (frame, wp.periods)
        assert abs(wp.period - T) < frame
        assert wp.status == "ok"


@pytest.mark.parametrize("quantum", [0.05 / 7, 0.03])
def test_quantisation_keeps_the_period_of_a_sinusoid(quantum):
    """w = 0.9 + 0.05 sin(2 pi t / T) on a grid of T/400 (a whole number of samples per
    period): rounding to multiples of q is a memoryless map, so the quantised record is
    periodic with the same 400 samples, and so are its running mean (a window of two
    periods) and its crossings: every period is T to round-off. q = 0.03 leaves only
    four levels (0.87 ... 0.96). (No sample may sit on a rounding tie, where round-off
    decides: q = 0.04 would put the tie 0.90 = 22.5 q on the samples t = k T.)"""
    h = T / 400
    t = np.arange(0.0, T_END + h / 2, h)
    w = 0.9 + 0.05 * np.sin(2 * np.pi * t / T)
    qt, qw = Sensor(width_quantum=quantum).observe(t, w)
    k = qw / quantum
    np.testing.assert_allclose(k, np.round(k), atol=1e-9)      # on the pixel grid
    assert np.max(np.abs(qw - w)) <= quantum / 2 + 1e-12         # rounding error <= q/2
    assert len(np.unique(np.round(k))) <= 0.1 / quantum + 2
    out = make_receiver("zero-crossing", mean_window=2 * T).receive(qt, qw, windows())
    for wp in out:
        assert wp.periods.size >= 3
        np.testing.assert_allclose(wp.periods, T, rtol=1e-9)


@pytest.mark.parametrize("drift", [2e-5, -2e-5, 8e-5, -8e-5])
def test_drift_does_not_change_the_zero_crossing_period_beyond_its_bound(drift):
    r"""w = c + A sin(2 pi t / T) + d t, running mean over W = 2T.

    Interior (the window [t - T, t + T] inside the record): the mean of the linear d t
    over a centred window is d t itself and the sinusoid's mean over two periods is c, so
    w - mean is the drift-free signal: the crossings, hence the periods, are those without
    drift (to round-off), provided the Schmitt trigger still arms and confirms. Its bands
    are at most h S' with h = 0.25 and S' <= 2A + |d| t_end the drifting record's swing,
    and the signal w - mean reaches +-A: it triggers while |d| t_end < (1/h - 2) A = 2A
    (here 0.08 < 0.1 at the largest drift).

    Ends (within T of them): the window is shifted inward, the mean is off by
    delta <= |d| T, a crossing of A sin = delta moves by at most
    T/(2 pi) arcsin(|d| T / A), and a period by twice that: (T/pi) arcsin(|d| T / A).
    """
    A = 0.05
    h = T / 400
    t = np.arange(0.0, T_END + h / 2, h)
    w = 0.9 + A * np.sin(2 * np.pi * t / T)
    assert abs(drift) * T_END < 2 * A
    rx = make_receiver("zero-crossing", mean_window=2 * T)
    clean = rx.receive(t, w, windows())
    dt, dw = Sensor(baseline_drift=drift).observe(t, w)
    np.testing.assert_allclose(dw - w, drift * t, atol=1e-15)
    drifted = rx.receive(dt, dw, windows())
    bound = T / math.pi * math.asin(abs(drift) * T / A)
    interior = 0
    for a, b in zip(clean, drifted):
        assert a.crossings.size == b.crossings.size
        assert np.all(np.abs(b.periods - a.periods) <= bound), (b.periods, bound)
        inside = (a.crossings[:-1] >= T) & (a.crossings[1:] <= T_END - T)
        np.testing.assert_allclose(b.periods[inside], a.periods[inside], rtol=1e-9)
        interior += int(inside.sum())
        assert b.status == "ok"
    assert interior >= 10


def test_observation_order_frames_drift_noise_quantum():
    # frames first (drift at the frame times), noise before the pixel grid
    t = np.array([0.0, 10.0])
    w = np.array([1.0, 1.0])
    ft, fw = Sensor(frame_interval=2.5, baseline_drift=0.01, width_quantum=0.001).observe(t, w)
    np.testing.assert_allclose(ft, [0.0, 2.5, 5.0, 7.5])
    np.testing.assert_allclose(fw, [1.0, 1.025, 1.05, 1.075])
    _, nw = Sensor(measurement_noise=0.1, width_quantum=0.25, seed=3).observe(
        np.array([0.0, 1.0, 1.0, 2.0]), np.array([0.0, 0.0, 1.0, 1.0]))
    np.testing.assert_allclose(nw / 0.25, np.round(nw / 0.25), atol=1e-12)


def test_frame_interval_at_least_dtau_is_refused():
    check_frame_interval(0.0, 1.0)
    check_frame_interval(249.9, 250.0)
    for frame in (250.0, 300.0):
        with pytest.raises(InputError) as err:
            check_frame_interval(frame, 250.0)
        assert err.value.field == "frame_interval" and err.value.value == frame


def test_batch_path_refuses_every_observation_model():
    from hgchan.fastlink.batch import batch_unsupported
    from hgchan.protocols import load_protocol
    from hgchan.scenes import load_scene

    sc, pr = load_scene("paper-send-signal"), load_protocol("paper-ternary")
    assert batch_unsupported(sc, pr) is None
    for field, value in (("frame_interval", 1.0), ("width_quantum", 1e-3),
                         ("baseline_drift", 1e-6), ("baseline_drift", -1e-6)):
        reason = batch_unsupported(sc.replace(**{field: value}), pr)
        assert reason is not None and field in reason, (field, reason)


# --------------------------------------------------------------------------- the channel

def test_prr_decodes_with_one_tau_frames_and_one_percent_pixels():
    """Frames every 1 tau (about 30-57 frames a period) and a pixel of 1 % of gel 1's
    swing: a1 = a0/Phi1 with Phi1 in {1, Phi_inf} (instant swelling), swing 1 - 1/Phi_inf."""
    from hgchan.link import send
    from hgchan.protocols import load_protocol
    from hgchan.scenes import load_scene

    base = load_scene("paper-send-signal")
    swing = 1.0 - 1.0 / base.Phi_inf
    quantum = 0.01 * swing
    sc = base.replace(frame_interval=1.0, width_quantum=quantum)
    tx = send("PRR", sc, load_protocol("paper-ternary"))
    t, w = tx.observed
    np.testing.assert_allclose(np.diff(t), 1.0)
    np.testing.assert_allclose(w / quantum, np.round(w / quantum), atol=1e-9)
    np.testing.assert_allclose(tx.trace.receiver_width.max() - tx.trace.receiver_width.min(),
                               swing, rtol=1e-12)
    assert tx.decoded_text == "PRR" and tx.symbol_errors == 0


# --------------------------------------------------------------------------- the CLI

runner = CliRunner()


@pytest.mark.parametrize("item, field", [
    ("frame_interval=-1", "frame_interval"), ("frame_interval=nan", "frame_interval"),
    ("frame_interval=inf", "frame_interval"),
    ("frame_interval=250", "frame_interval"),   # = dtau of paper-ternary
    ("frame_interval=1000", "frame_interval"),  # > dtau
    ("width_quantum=-0.1", "width_quantum"), ("width_quantum=nan", "width_quantum"),
    ("width_quantum=2", "width_quantum"),
    ("baseline_drift=nan", "baseline_drift"), ("baseline_drift=5", "baseline_drift"),
])
def test_bad_sensor_values_exit_2_with_one_line(item, field):
    result = runner.invoke(app, ["send", "PRR", "--set", item])
    assert result.exit_code == 2, (result.exit_code, result.output)
    assert result.stdout == ""
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and field in lines[0], result.stderr
    assert item.partition("=")[2] in lines[0]


def test_sweep_refuses_a_frame_interval_of_a_grid_dtau(tmp_path):
    db = tmp_path / "s.sqlite"
    result = runner.invoke(app, ["sweep", "--grid", "dtau=50,100", "--set",
                                 "frame_interval=60", "-o", str(db), "--workers", "1"])
    assert result.exit_code == 2, result.output
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and "frame_interval" in lines[0] and "dtau = 50" in lines[0]
    assert not db.exists()
