"""Contract every registered receiver meets, with its default options.

- a square-wave width of known period T (jump pairs, as the reduced model writes them)
  gives T in every window, status ``"ok"``;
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


def windows():
    return np.array([[k * DTAU, (k + 1) * DTAU] for k in range(N_WINDOWS)])


def test_builtin_receivers_are_registered():
    assert "zero-crossing" in receiver_names()


@pytest.mark.parametrize("name", receiver_names())
@pytest.mark.parametrize("duty", [0.5, 0.05])
def test_square_wave_gives_its_period_in_every_window(name, duty):
    t, w = square_width(T, duty, N_WINDOWS * DTAU + T / 3)
    out = make_receiver(name).receive(t, w, windows())
    assert isinstance(out, WindowPeriods) and len(out) == N_WINDOWS
    assert out.status == ["ok"] * N_WINDOWS
    assert np.allclose(out.periods, T, rtol=1e-9)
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
