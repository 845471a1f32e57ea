"""The ``hilbert`` receiver (hgchan.receiver.hilbert): the analytic signal's unwrapped
phase, its whole-cycle passages (exactly one period apart for any periodic waveform), and
the envelope gate (no cycle where the gel stops oscillating)."""

import numpy as np
import pytest

from _signals import square_width
from hgchan.receiver import make_receiver
from hgchan.receiver.hilbert import ENVELOPE_GATE, analytic_phase, gated_cycles

T = 47.3


def sine(t_end=30 * T, n_per=200):
    t = np.linspace(0.0, t_end, int(t_end / T * n_per) + 1)
    return t, 1.0 + 0.1 * np.sin(2 * np.pi * t / T)


def test_a_sinusoids_phase_advances_at_its_frequency():
    """w = 1 + 0.1 sin(2 pi t / T): phi' / 2 pi = 1/T (inside the record, away from the
    filter's ends), and the whole-cycle passages are T apart."""
    grid, phase, env = analytic_phase(*sine())
    f = np.gradient(phase, grid) / (2 * np.pi)
    inner = slice(f.size // 4, 3 * f.size // 4)
    assert f[inner] * T == pytest.approx(1.0, abs=5e-3)
    trusted, every = gated_cycles(grid, phase, env)
    assert trusted.size == every.size >= 28                  # 30 periods, nothing gated
    assert np.diff(trusted)[2:-2] == pytest.approx(T, rel=1e-3)


def test_no_cycle_is_counted_where_the_oscillation_stops():
    """Flat between 10 T and 20 T: the envelope falls below ENVELOPE_GATE of its median
    there, and no trusted passage lies inside (a passage the phase noise makes there is
    still a candidate, counted as rejected)."""
    t, w = sine()
    w = np.where((t > 10 * T) & (t < 20 * T), 1.0, w)
    grid, phase, env = analytic_phase(t, w)
    assert np.median(env[(grid > 12 * T) & (grid < 18 * T)]) < ENVELOPE_GATE * np.median(env)
    trusted, every = gated_cycles(grid, phase, env)
    assert not np.any((trusted > 11 * T) & (trusted < 19 * T))
    assert every.size >= trusted.size


def test_a_trace_that_does_not_oscillate_gives_nothing():
    t = np.linspace(0.0, 500.0, 2001)
    grid, phase, env = analytic_phase(t, np.full_like(t, 0.8))
    assert grid.size == phase.size == env.size == 0
    assert all(a.size == 0 for a in gated_cycles(grid, phase, env))


def test_a_pulse_train_is_measured_at_its_period():
    """A relaxation-like record (swollen 5 % of each period, harmonics as strong as the
    fundamental): the passages of whole cycles are still exactly one period apart."""
    t, w = square_width(T, 0.05, 30 * T)
    got = make_receiver("hilbert").receive(t, w, np.array([[5 * T, 15 * T]]))[0]
    assert got.status == "ok"
    assert got.period == pytest.approx(T, rel=1e-4)
