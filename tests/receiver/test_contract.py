"""Contract every registered receiver meets, with its default options.

- a square-wave width of known period T (jump pairs, as the reduced model writes them)
  gives T in every window, status ``"ok"``, to the receiver's stated accuracy (its ``contract_rtol``);
- a pure sinusoid, and a chirp of known instantaneous frequency, give the period
  :math:`1/f` at the window's centre;
- a 5 %-duty pulse train with measurement noise of 5 % of the swing gives its period;
- a window whose periods jump by 50 % is never ``"ok"``, and no ``"ok"`` window holds
  periods that disagree beyond the receiver's tolerance;
- a constant width, and a window too short to hold a period, give ``"no-oscillation"``
  and ``nan``, not an exception;
- the output has one entry per window, in order, with the window's bounds.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from hgchan.errors import InputError
from hgchan.receiver import (
    STATUSES,
    WindowPeriods,
    make_receiver,
    receiver_names,
)

T = 50.0          # period of the test signal [tau]
DTAU = 250.0      # window length: five periods
N_WINDOWS = 4


def square_width(period, duty, t_end, lo=0.8, hi=1.0, samples_per_period=40):
    """Width that jumps up at k*period and down duty*period later; jump pairs (t, w-),
    (t, w+) at each jump and plain samples in between."""
    t, w = [0.0], [lo]
    for k in range(int(t_end // period)):
        up, down = k * period, (k + duty) * period
        for a, b, level in ((up, down, hi), (down, (k + 1) * period, lo)):
            inner = np.linspace(a, b, max(2, int(samples_per_period * (b - a) / period)))
            t += [a, a] + list(inner[1:-1])
            w += [w[-1], level] + [level] * (inner.size - 2)
    t.append(t_end)
    w.append(w[-1])
    return np.array(t), np.array(w)


def stated(name):
    """The accuracy receiver ``name`` states for itself (``contract_rtol``, in its file)."""
    from hgchan.receiver import registered_receivers

    return registered_receivers()[name].contract_rtol


def windows():
    return np.array([[k * DTAU, (k + 1) * DTAU] for k in range(N_WINDOWS)])


def test_builtin_receivers_are_registered():
    assert {"zero-crossing", "crossing-times", "hilbert", "pll", "autocorrelation"} <= set(
        receiver_names())
    from hgchan.receiver import registered_receivers

    # every receiver states its accuracy (a float in (0, 0.05]: no receiver may opt out
    # of the contract by stating a useless one)
    for name, cls in registered_receivers().items():
        assert isinstance(cls.contract_rtol, float) and 0 < cls.contract_rtol <= 0.05, name


@pytest.mark.parametrize("name", receiver_names())
def test_pure_sinusoid(name):
    t = np.linspace(0.0, N_WINDOWS * DTAU, 20001)
    out = make_receiver(name).receive(t, 0.9 + 0.05 * np.sin(2 * np.pi * t / T), windows())
    assert out.status == ["ok"] * N_WINDOWS
    # zero-crossing, crossing-times: linear interpolation of a sine root on a grid of
    # T/250 errs by ~(h omega)^2/8 ~ 1e-4 relative; the others as each states
    assert np.allclose(out.periods, T, rtol=max(stated(name), 1e-4))


def chirp(t, T0=60.0, T1=40.0, t_end=N_WINDOWS * DTAU):
    """sin(2 pi phi) with f = dphi/dt running linearly from 1/T0 to 1/T1 over t_end."""
    alpha = (1 / T1 - 1 / T0) / t_end
    return np.sin(2 * np.pi * (t / T0 + 0.5 * alpha * t ** 2)), 1 / T0 + alpha * t


@pytest.mark.parametrize("name", receiver_names())
def test_chirp_gives_the_instantaneous_period(name):
    t = np.linspace(0.0, N_WINDOWS * DTAU, 40001)
    w, _ = chirp(t)
    out = make_receiver(name).receive(t, w, windows())
    # the periods used lie in the window's later part (the first is skipped), so compare
    # with 1/f at the centre of the window's crossings; over a window the period changes
    # by ~5 tau (10 %), so 1/f at a point 1/4 window off is ~2.5 % off: rtol 3 %
    for k, wp in enumerate(out):
        assert wp.status == "ok", (k, wp.status)
        centre = 0.5 * (wp.start + wp.end) + 0.5 * T
        _, f = chirp(np.array([centre]))
        assert wp.period == pytest.approx(1 / f[0], rel=0.03), k
    if out.track is not None:  # the instantaneous frequency, away from the record's ends
        tt, ff = out.track
        mid = (tt > 2 * T) & (tt < N_WINDOWS * DTAU - 2 * T)
        _, f_true = chirp(tt[mid])
        assert np.allclose(ff[mid], f_true, rtol=0.05)


@pytest.mark.parametrize("name", receiver_names())
def test_noisy_pulse_train(name):
    # the receiver gel at the paper's parameters: swollen 5 % of the period; noise 5 % of
    # the swing on frames every 0.05 tau
    rng = np.random.default_rng(11)
    t = np.arange(0.0, N_WINDOWS * DTAU + T / 3, 0.05)
    phase = (t - 3.3) % T
    w = np.where(phase < 0.05 * T, 1.0, 2 / 3) + rng.normal(0.0, 0.05 / 3, t.size)
    out = make_receiver(name).receive(t, w, windows())
    assert out.status == ["ok"] * N_WINDOWS
    assert np.allclose(out.periods, T, rtol=max(stated(name), 0.01))


@pytest.mark.parametrize("name", receiver_names())
def test_periods_that_disagree_are_never_ok(name):
    # period 40 for 220 tau, then 60: the middle window holds both (50 % apart)
    ups = list(np.arange(10.0, 230.0, 40.0)) + list(np.arange(270.0, 1000.0, 60.0))
    t, w = [0.0], [0.8]
    for u in ups:
        t += [u, u, u + 5.0, u + 5.0]
        w += [0.8, 1.0, 1.0, 0.8]
    t, w = np.array(t + [1000.0]), np.array(w + [0.8])
    wins = np.array([[100.0, 450.0]])
    rx = make_receiver(name)
    out = rx.receive(t, w, wins)
    assert out.status[0] != "ok"
    for wp in make_receiver(name).receive(t, w, windows()):
        if wp.status == "ok":
            assert np.all(np.abs(wp.used - wp.period) <= rx.tolerance * wp.period)


@pytest.mark.parametrize("name", receiver_names())
@pytest.mark.parametrize("duty", [0.5, 0.05])
def test_square_wave_gives_its_period_in_every_window(name, duty):
    t, w = square_width(T, duty, N_WINDOWS * DTAU + T / 3)
    out = make_receiver(name).receive(t, w, windows())
    assert isinstance(out, WindowPeriods) and len(out) == N_WINDOWS
    assert out.status == ["ok"] * N_WINDOWS
    assert np.allclose(out.periods, T, rtol=stated(name))
    for k, wp in enumerate(out):
        assert (wp.index, wp.start, wp.end) == (k, k * DTAU, (k + 1) * DTAU)


@pytest.mark.parametrize("name", receiver_names())
def test_constant_width_gives_erasures_not_crashes(name):
    t = np.linspace(0.0, N_WINDOWS * DTAU, 2001)
    out = make_receiver(name).receive(t, np.full(t.size, 0.9), windows())
    assert out.status == ["no-oscillation"] * N_WINDOWS
    assert np.all(np.isnan(out.periods))


@pytest.mark.parametrize("name", receiver_names())
def test_window_shorter_than_a_period_is_an_erasure(name):
    t, w = square_width(T, 0.5, 4 * T)
    out = make_receiver(name).receive(t, w, np.array([[0.0, 4 * T], [T + 1, T + 2]]))
    assert out.status[1] == "no-oscillation" and math.isnan(out.periods[1])
    assert set(out.status) <= set(STATUSES)


@pytest.mark.parametrize("name", receiver_names())
def test_bad_trace_is_a_one_line_input_error(name):
    with pytest.raises(InputError) as info:
        make_receiver(name).receive([0.0, 2.0, 1.0], [1.0, 0.0, 1.0], windows())
    assert info.value.field == "t[2]"


def test_unknown_receiver_lists_the_registry():
    with pytest.raises(InputError) as info:
        make_receiver("psychic")
    assert str(info.value) == (f"receiver: unknown receiver; known: "
                               f"{', '.join(receiver_names())} (got 'psychic')")
