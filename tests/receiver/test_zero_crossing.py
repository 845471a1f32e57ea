"""Tests of the receiver: upward mean crossings and per-window periods."""

from __future__ import annotations

import json

import numpy as np
import pytest

from hgchan.errors import InputError
from hgchan.receiver import (
    WindowPeriods,
    find_upward_crossings,
    measure_periods,
    running_mean,
    swing,
)
from hgchan.transmitter import transmit

# --------------------------------------------------------------------------- signal builders


def square_wave(ups, high, t_end, *, fill=1.0, lo=0.0, hi=1.0, rng=None):
    """Piecewise-constant width with jump pairs: up at each ``ups[k]``, down ``high[k]`` later.

    Between jumps, extra samples every ~``fill`` (jittered if ``rng``) like an ODE output.
    """
    ups = np.asarray(ups, float)
    high = np.broadcast_to(np.asarray(high, float), ups.shape)
    jumps = np.sort(np.concatenate([ups, ups + high]))
    levels_after = np.where(np.isin(jumps, ups), hi, lo)
    t_list = [np.array([0.0])]
    w_list = [np.array([lo])]
    edges = np.concatenate([[0.0], jumps, [t_end]])
    for k in range(len(edges) - 1):
        a, b = edges[k], edges[k + 1]
        level = lo if k == 0 else levels_after[k - 1]
        m = max(int((b - a) / fill), 1)
        inner = a + (b - a) * (np.arange(1, m) / m)
        if rng is not None and inner.size:
            inner = inner + rng.uniform(-0.3, 0.3, inner.size) * (b - a) / m
        t_list.append(inner)
        w_list.append(np.full(inner.size, level))
        if k < len(jumps):  # jump pair at b: value before, value after
            t_list.append(np.array([b, b]))
            w_list.append(np.array([level, levels_after[k]]))
    t_list.append(np.array([t_end]))
    w_list.append(np.array([levels_after[-1]]))
    return np.concatenate(t_list), np.concatenate(w_list)


def jittered_grid(t_end, h, rng, jitter=0.4):
    n = int(round(t_end / h))
    t = h * np.arange(n + 1.0)
    t[1:-1] += rng.uniform(-jitter, jitter, n - 1) * h
    return t


# --------------------------------------------------------------------------- crossings


def test_square_wave_jump_pairs_exact():
    period, duty = 50.0, 0.3
    ups = 10.0 + period * np.arange(20)
    t, w = square_wave(ups, duty * period, ups[-1] + 30.0, rng=np.random.default_rng(1))
    assert np.any(np.diff(t) == 0)  # the representation under test
    for mw in (None, 2 * period, 137.0):
        c = find_upward_crossings(t, w, mean_window=mw)
        assert c.shape == ups.shape
        np.testing.assert_allclose(c, ups, rtol=0, atol=1e-12)
    res = measure_periods(t, w, [[0.0, t[-1]]], settle_periods=0)
    assert res[0].status == "ok"
    assert abs(res.periods[0] - period) < 1e-12
    assert abs(res.mean_window - 2 * period) < 1e-9


def test_running_mean_time_weighted_and_edges():
    # duty 0.3: the time-weighted mean over whole periods is 0.3, also at the record's
    # ends (the window is shifted inward, not cut) and despite the uneven sampling
    t, w = square_wave(50.0 * np.arange(10), 15.0, 500.0, fill=0.37)
    m = running_mean(t, w, 100.0)
    np.testing.assert_allclose(m, 0.3, atol=1e-12)
    # a window longer than the record is the global time-weighted mean
    np.testing.assert_allclose(running_mean(t, w, 1e6), 0.3, atol=1e-12)


def test_sine_nonuniform_sampling_second_order():
    period, amp, offset, phase = 50.0, 1.0, 3.0, 7.0
    omega = 2 * np.pi / period
    truth = phase + period * np.arange(12)
    errs = []
    for h in (0.4, 0.2):
        t = jittered_grid(600.0, h, np.random.default_rng(2))
        w = offset + amp * np.sin(omega * (t - phase))
        hmax = np.diff(t).max()
        c = find_upward_crossings(t, w)
        assert c.size == truth.size
        err = np.abs(c - truth).max()
        # trapezoid error of the mean <= hmax^2 max|w''| / 12, divided by the slope
        # A*omega at the crossing: hmax^2 omega / 12 in time; linear interpolation of the
        # root adds nothing at that order (w'' = 0 at the mean level); safety factor 4
        tol = 4 * hmax**2 * omega / 12
        assert err < tol, (h, err, tol)
        errs.append(err)
    assert errs[1] < errs[0]


def test_relaxation_sawtooth():
    # slow reswelling (linear rise 0 -> 1 over 0.9 T), fast deswelling (drop over 0.1 T);
    # mean 1/2, so the upward crossing is at 0.45 T into each rise; corners are samples,
    # so the trapezoid mean and the interpolated crossing are exact
    period = 40.0
    n = 15
    k = np.arange(n)
    corners_t = np.sort(np.concatenate([period * k, period * k + 0.9 * period, [n * period]]))
    corners_w = np.where(np.isclose(corners_t % period, 0.0), 0.0, 1.0)
    corners_w[-1] = 0.0
    t = np.unique(np.concatenate([corners_t, np.linspace(0, n * period, 901)]))
    w = np.interp(t, corners_t, corners_w)
    c = find_upward_crossings(t, w)
    np.testing.assert_allclose(c, 0.45 * period + period * k, rtol=0, atol=1e-9)
    res = measure_periods(t, w, [[0, 200], [200, 600]])
    np.testing.assert_allclose(res.periods, period, atol=1e-9)
    assert res.status == ["ok", "ok"]


def test_noisy_square_wave_no_false_crossings():
    rng = np.random.default_rng(3)
    period, duty, dt = 50.0, 0.3, 0.05
    t = np.arange(0.0, 2000.0, dt)
    ups = 12.34 + period * np.arange(40)
    clean = ((t[:, None] >= ups) & (t[:, None] < ups + duty * period)).any(axis=1) * 1.0
    s = swing(t, clean)
    assert s == 1.0
    w = clean + rng.normal(0.0, 0.02 * s, t.size)
    c = find_upward_crossings(t, w)
    assert c.size == ups.size  # no false and no missed crossings
    assert np.all(np.abs(c - ups) <= dt)
    res = measure_periods(t, w, [[0.0, 1000.0], [1000.0, 2000.0]])
    for wp in res:
        assert wp.status == "ok"
        assert np.all(np.abs(wp.periods - period) <= 2 * dt)


def test_noisy_sine_hysteresis_matters():
    rng = np.random.default_rng(4)
    period, dt = 50.0, 0.05
    t = np.arange(0.0, 1000.0 + dt / 2, dt)
    clean = np.sin(2 * np.pi * t / period)
    w = clean + rng.normal(0.0, 0.02 * swing(t, clean), t.size)
    truth = period * np.arange(1, 20)  # crossings at 0 and 1000 lie on the record's ends
    c = find_upward_crossings(t, w, hysteresis=0.1)
    assert c.size == truth.size
    # jitter: noise / slope = 0.04 / (2 pi / 50) ~ 0.3 time units
    assert np.all(np.abs(c - truth) < 1.5)
    assert abs(np.median(np.diff(c)) - period) < 0.5
    # without hysteresis the same noise produces chatter at every crossing
    assert find_upward_crossings(t, w, hysteresis=0.0).size > 2 * truth.size


def test_constant_signal_has_no_crossings():
    t = np.linspace(0.0, 500.0, 1001)
    for value in (0.0, 0.1, 7.3):
        w = np.full(t.size, value)
        for h in (0.0, 0.1):
            assert find_upward_crossings(t, w, hysteresis=h).size == 0
        res = measure_periods(t, w, [[0, 250], [250, 500]])
        assert res.status == ["no-oscillation"] * 2
        assert np.all(np.isnan(res.periods))


def test_degenerate_records():
    assert find_upward_crossings([], []).size == 0
    assert find_upward_crossings([1.0], [2.0]).size == 0
    assert find_upward_crossings([1.0, 1.0], [0.0, 1.0]).size == 0
    res = measure_periods([], [], [[0, 1]])
    assert res.status == ["no-oscillation"]
    assert len(measure_periods([0, 1], [0, 1], np.empty((0, 2)))) == 0


def test_every_crossing_of_1e5_noisy_samples():
    # a long record (its speed is benchmarks' business, not a unit test's): the sine
    # sin(2 pi t / 45) crosses zero upward at k * 45, 222 times in (0, 10000). Noise of
    # 0.02 at the slope 2 pi / 45 = 0.14 per tau moves an interpolated crossing by
    # sigma = 0.14 tau, so the largest of 222 errors is ~3 sigma = 0.43 (measured 0.33)
    # and their mean within ~sigma / sqrt(222) = 0.01 of zero
    rng = np.random.default_rng(5)
    t = np.sort(rng.uniform(0.0, 10000.0, 100_000))
    w = np.sin(2 * np.pi * t / 45.0) + rng.normal(0, 0.02, t.size)
    found = find_upward_crossings(t, w)
    k = np.arange(1, 223)
    assert found.size == k.size
    np.testing.assert_allclose(found, 45.0 * k, rtol=0, atol=0.6)
    assert abs(np.mean(found - 45.0 * k)) < 0.05


# --------------------------------------------------------------------------- periods


def _switching_signal():
    """Period 50 up to the switch at 250, then a 43 / 45 transient, then period 40."""
    ups = [10.0, 60.0, 110.0, 160.0, 210.0, 253.0, 298.0, 338.0, 378.0, 418.0, 458.0]
    high = np.diff(np.concatenate([ups, [498.0]])) * 0.3
    return square_wave(ups, high, 500.0, fill=0.7)


def test_period_change_between_windows_skips_settling():
    t, w = _switching_signal()
    res = measure_periods(t, w, [[0, 250], [250, 500]])
    assert isinstance(res, WindowPeriods) and len(res) == 2
    w1, w2 = res
    np.testing.assert_allclose(w1.periods, [50, 50, 50, 50], atol=1e-12)
    np.testing.assert_allclose(w1.used, [50, 50, 50], atol=1e-12)
    np.testing.assert_allclose(w2.periods, [45, 40, 40, 40, 40], atol=1e-12)
    np.testing.assert_allclose(w2.used, [40, 40, 40, 40], atol=1e-12)  # 45 skipped
    np.testing.assert_allclose(res.periods, [50, 40], atol=1e-12)
    assert res.status == ["ok", "ok"] and res.ok.tolist() == [True, True]
    assert w2.spread == 0.0
    # without settling the transient enters the mean
    mean0 = measure_periods(t, w, [[250, 500]], settle_periods=0, estimator="mean")
    assert abs(mean0.periods[0] - 41.0) < 1e-12
    assert abs(mean0[0].spread - np.std([45, 40, 40, 40, 40], ddof=1)) < 1e-12
    # settle_time: periods starting before start + 50 (at 253 and 298) are dropped
    st = measure_periods(t, w, [[250, 500]], settle_periods=0, settle_time=50.0)
    np.testing.assert_allclose(st[0].used, [40, 40, 40], atol=1e-12)


def test_windows_from_schedule():
    t, w = _switching_signal()
    sched = transmit([0, 1], [0.1, 0.3], 250.0)
    a = measure_periods(t, w, sched.windows())
    b = measure_periods(t, w, sched)
    np.testing.assert_array_equal(a.periods, b.periods)
    np.testing.assert_allclose(a.periods, [50, 40], atol=1e-12)


def test_short_windows_no_oscillation_and_unsettled():
    t, w = _switching_signal()
    windows = [[15, 55], [0, 20], [100, 170], [300, 300]]
    res = measure_periods(t, w, windows)
    assert res.status == ["no-oscillation", "no-oscillation", "unsettled", "no-oscillation"]
    assert np.isnan(res.periods[[0, 1, 3]]).all()
    assert res[0].crossings.size == 0 and res[1].crossings.tolist() == [10.0]
    # one full period (110 -> 160): only the settling period exists; estimate it, flagged
    assert abs(res.periods[2] - 50.0) < 1e-12 and np.isnan(res[2].spread)
    assert res.ok.tolist() == [False] * 4
    assert measure_periods(t, w, windows, settle_periods=0).status[2] == "ok"


def test_records_are_json():
    t, w = _switching_signal()
    res = measure_periods(t, w, [[0, 250], [250, 500], [0, 5]])
    recs = res.to_records()
    text = json.dumps(recs, allow_nan=False)
    back = json.loads(text)
    assert back[0]["period"] == 50.0 and back[1]["status"] == "ok"
    assert back[2]["period"] is None and back[2]["status"] == "no-oscillation"
    assert set(back[0]) == {"index", "start", "end", "crossings", "periods", "used",
                            "period", "spread", "status", "rejected", "quality"}


# --------------------------------------------------------------------------- bad input


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"t": [0, 1, 2], "w": [0, 1]}, "w"),
        ({"t": [0, 2, 1], "w": [0, 1, 0]}, "t[2]"),
        ({"t": [[0, 1]], "w": [[0, 1]]}, "t"),
        ({"w": [0, np.nan, 1]}, "w[1]"),
        ({"hysteresis": 0.5}, "hysteresis"),
        ({"hysteresis": -0.1}, "hysteresis"),
        ({"mean_window": 0.0}, "mean_window"),
        ({"mean_window": float("nan")}, "mean_window"),
    ],
)
def test_crossing_argument_errors(kwargs, field):
    args = {"t": [0.0, 1.0, 2.0], "w": [0.0, 1.0, 0.0], **kwargs}
    with pytest.raises(InputError) as err:
        find_upward_crossings(args.pop("t"), args.pop("w"), **args)
    assert err.value.field == field
    with pytest.raises(InputError):
        a = {"t": [0.0, 1.0, 2.0], "w": [0.0, 1.0, 0.0], **kwargs}
        measure_periods(a.pop("t"), a.pop("w"), [[0, 1]], **a)


@pytest.mark.parametrize(
    ("windows", "kwargs", "field"),
    [
        ([0.0, 1.0, 2.0], {}, "windows"),
        ([[0.0, 1.0, 2.0]], {}, "windows"),
        ([[2.0, 1.0]], {}, "windows[0]"),
        ([[0.0, np.inf]], {}, "windows[0]"),
        ([[0.0, 1.0]], {"settle_periods": -1}, "settle_periods"),
        ([[0.0, 1.0]], {"settle_periods": 1.5}, "settle_periods"),
        ([[0.0, 1.0]], {"settle_time": -1.0}, "settle_time"),
        ([[0.0, 1.0]], {"estimator": "mode"}, "estimator"),
    ],
)
def test_window_argument_errors(windows, kwargs, field):
    with pytest.raises(InputError) as err:
        measure_periods([0.0, 1.0, 2.0], [0.0, 1.0, 0.0], windows, **kwargs)
    assert err.value.field == field
    assert field in str(err.value)


def test_pulses_shorter_than_a_thousandth_of_the_record_are_found():
    # a gel that grazes Y*: deswollen for 0.02 tau of each 50-tau period (0.04 % duty)
    period, width = 50.0, 0.02
    starts = np.arange(10.0, 1000.0, period)
    t = np.repeat(np.concatenate([starts, starts + width]), 2)
    t.sort()
    w = np.ones_like(t)
    for k in range(0, len(t), 4):  # jump down at start, back up at start + width
        w[k + 1:k + 3] = 2.0 / 3.0
    t = np.concatenate([[0.0], t, [1000.0]])
    w = np.concatenate([[1.0], w, [1.0]])
    crossings = find_upward_crossings(t, w)
    assert np.allclose(crossings, starts + width, atol=1e-12)


# --------------------------------------------------------------------------- pulse trains, noise


def pulse_train(period, duty, t_end, dt, t0=7.3, lo=2 / 3, hi=1.0):
    t = np.arange(0.0, t_end, dt)
    ups = t0 + period * np.arange(int((t_end - t0) // period) + 1)
    ups = ups[ups < t_end]
    high = ((t[:, None] >= ups) & (t[:, None] < ups + duty * period)).any(axis=1)
    return t, np.where(high, hi, lo), ups


@pytest.mark.parametrize("seed", range(4))
def test_five_percent_pulse_train_with_five_percent_noise(seed):
    # the receiver gel's width at the paper's parameters: swollen ~5 % of each period.
    # Noise sigma = 0.05 S; a false crossing needs (h + D) S / sigma = 6 sigma above the
    # low level, about 1e-9 per frame: none in 4e4 frames (the old bands allowed ~2 sigma)
    period, dt = 42.0, 0.05
    t, clean, ups = pulse_train(period, 0.05, 2000.0, dt)
    rng = np.random.default_rng(seed)
    w = clean + rng.normal(0.0, 0.05 * (1 / 3), t.size)
    c = find_upward_crossings(t, w)
    assert c.size == ups.size
    # the crossing is the last noise crossing of the mean before the rise: a frame at the
    # low level lies above the mean (1 sigma up) with p ~ 0.16, so k frames early has
    # p ~ 0.16**k; 5 frames: ~1e-4 per crossing
    assert np.all(np.abs(c - ups) <= 5 * dt)
    res = measure_periods(t, w, [[0.0, 1000.0], [1000.0, 2000.0]])
    assert res.status == ["ok", "ok"]
    assert np.all(res.rejected > 0)  # the noise chatters around the mean: seen, rejected
    assert np.allclose(res.periods, period, atol=2 * dt)  # medians of ~23 periods


def test_clean_signal_rejects_nothing():
    t, w, ups = pulse_train(42.0, 0.05, 1000.0, 0.05)
    res = measure_periods(t, w, [[0.0, 500.0], [500.0, 1000.0]])
    assert res.rejected.tolist() == [0, 0] and res.quality.tolist() == [1.0, 1.0]


def test_period_jump_inside_a_window_is_inconsistent():
    # periods 40 then 60 in one window: median 50, both 20 % off > tolerance 0.15
    ups = np.concatenate([10.0 + 40.0 * np.arange(4), 130.0 + 60.0 * np.arange(1, 4)])
    t, w = square_wave(ups, 10.0, 400.0)
    res = measure_periods(t, w, [[0.0, 400.0]], settle_periods=0)
    assert res.status == ["inconsistent"]
    loose = measure_periods(t, w, [[0.0, 400.0]], settle_periods=0, tolerance=0.25)
    assert loose.status == ["ok"]


def test_prr_through_the_real_channel_with_five_percent_noise_decodes_on_eight_seeds():
    # issue 12: with the old bands 4-6 of 9 symbols were wrong on every seed, all "ok"
    from hgchan.link import send
    from hgchan.protocols import load_protocol
    from hgchan.scenes import load_scene

    scene = load_scene("paper-send-signal").replace(measurement_noise=0.05)
    protocol = load_protocol("paper-ternary")
    for seed in range(8):
        tx = send("PRR", scene.replace(seed=seed), protocol)
        assert tx.decoded_text == "PRR", seed
        assert tx.window_periods.status == ["ok"] * 9
