"""Every built-in channel model through the same checks, and the integrator core's contract.

- A trace is well formed: times non-decreasing from 0 to the schedule's end, finite
  non-negative concentrations, positive widths, the strain of the schedule at every sample,
  events sorted in time and of known kinds.
- A run is deterministic, and the chunking of the core does not change it: the core keeps
  its whole state in arrays between calls, so integrating in chunks of 7 steps must give the
  same numbers, bit for bit, as chunks of 20 000.
- Ctrl-C (a KeyboardInterrupt from the progress callback) ends in ``Interrupted`` saying
  how far the run got.
- A model refuses a scene it cannot represent, naming the effect.
"""

from __future__ import annotations

import numpy as np
import pytest

from hgchan.channel import EventLog, channel_for, registered_channels
from hgchan.channel.base import EVENT_KINDS, strain_segments
from hgchan.channel.integrator import FAILURES, ChunkedRun
from hgchan.errors import InputError, Interrupted
from hgchan.scenes import load_scene
from hgchan.transmitter import transmit

# the two-gel models (the network model takes network scenes: tests/channel/test_network.py
# runs it through the same checks)
BUILTIN = sorted(name for name, cls in registered_channels().items()
                 if cls.__module__.startswith("hgchan.") and not cls.networks)
SCENES = {"reduced": ("paper-send-signal", {}), "full": ("short-gap-full", {"cells": 8})}
SCHEDULE = transmit([1, 0], [0.0, 0.3], 150.0)


def test_every_builtin_model_has_a_contract_scene():
    assert set(BUILTIN) == set(SCENES)


@pytest.fixture(scope="module", params=BUILTIN)
def model_run(request):
    name = request.param
    scene, options = SCENES[name]
    ch = channel_for(load_scene(scene), model=name, **options)
    return name, ch, ch.transmit(SCHEDULE)


def test_trace_is_well_formed(model_run):
    name, _, tr = model_run
    assert tr.model == name
    n = tr.t.size
    assert n > 10 and tr.t[0] == 0.0 and tr.t[-1] == pytest.approx(SCHEDULE.duration)
    assert np.all(np.diff(tr.t) >= 0)
    for a in (tr.X, tr.Y, tr.Phi, tr.width):
        assert a.shape == (n, 2) and np.all(np.isfinite(a))
    assert np.all(tr.X >= -1e-6) and np.all(tr.Y >= -1e-6)
    assert np.all(tr.width > 0) and np.all(tr.Phi > 0)
    # the strain of the schedule at every sample (a jump sample may carry either side)
    inside = np.abs(tr.t - 150.0) > 1e-9
    assert np.allclose(tr.strain[inside], SCHEDULE.strain_at(tr.t[inside]))
    ev: EventLog = tr.events
    assert np.all(np.diff(ev.t) >= 0)
    assert set(ev.kind) <= set(EVENT_KINDS.values())
    assert len(ev.select("strain")) == 1 and ev.select("strain")[0] == pytest.approx(150.0)
    assert len(ev.select("deswell", gel=0)) >= 1  # the receiver gel oscillates


def test_run_is_deterministic(model_run):
    _, ch, tr = model_run
    again = ch.transmit(SCHEDULE)
    assert np.array_equal(again.t, tr.t) and np.array_equal(again.Y, tr.Y)


@pytest.mark.parametrize("name", BUILTIN)
def test_ctrl_c_says_how_far_the_run_got(name):
    scene, options = SCENES[name]

    def stop(t, t_end):
        if t >= 50.0:
            raise KeyboardInterrupt

    ch = channel_for(load_scene(scene), model=name, progress=stop, **options)
    if name == "full":
        ch.chunk = 25.0
    with pytest.raises(Interrupted, match=r"interrupted \(SIGINT\) at tau = [0-9.]+ of 300"):
        ch.transmit(SCHEDULE)


@pytest.mark.parametrize("name", BUILTIN)
def test_ctrl_c_while_a_run_is_set_up_says_it_stopped_at_the_start(name, monkeypatch):
    """A Ctrl-C before the integration (importing py-pde, loading the compiled kernels) is
    reported in the same words, at tau = 0."""
    import sys

    scene, options = SCENES[name]
    ch = channel_for(load_scene(scene), model=name, **options)

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(sys.modules[type(ch).__module__], "strain_segments", interrupted)
    with pytest.raises(Interrupted, match=r"interrupted \(SIGINT\) at tau = 0 of 300 "
                                          r"\(scene .*, preparing, [0-9.]+ s\)"):
        ch.transmit(SCHEDULE)


@pytest.mark.parametrize("name", BUILTIN)
def test_a_model_refuses_what_it_cannot_represent(name):
    other = "full" if name == "reduced" else "reduced"
    scene = load_scene(SCENES[other][0])
    with pytest.raises(InputError, match=r"model: cannot represent .*gel_interior"):
        channel_for(scene, model=name)


def _reduced_run(chunk_steps: int, rec_cap: int, noisy: bool = False,
                 quiet_kernel: bool = False) -> ChunkedRun:
    from hgchan.channel import _reduced_kernel as k
    from hgchan.channel.reduced import ReducedChannel

    scene = load_scene("paper-send-signal")
    ch = ReducedChannel(scene)
    p = ch.parameters(0.0)
    y0 = ch.initial_state.copy()
    run = ChunkedRun(k.advance, y0, p, np.zeros(2, dtype=np.int64), k.workspace(4),
                     strain_segments(scene, SCHEDULE), rec_width=8, h0=1e-3, rtol=1e-6,
                     atol=1e-9, chunk_steps=chunk_steps, rec_cap=rec_cap, noisy=noisy)
    if quiet_kernel:  # forced, past ChunkedRun's own choice of variant
        run.advance = k.advance
    assert run.run() or quiet_kernel
    return run


KERNELS = {"reduced": "hgchan.channel._reduced_kernel", "full": "hgchan.channel._full_kernel"}


@pytest.mark.parametrize("name", BUILTIN)
def test_the_kernel_without_noise_code_computes_what_the_noisy_one_does(name, monkeypatch):
    """``advance`` is ``advance_noisy`` with the noise branches removed at compile time:
    without noise, the same steps to the last bit."""
    import importlib

    kernel = importlib.import_module(KERNELS[name])
    scene, options = SCENES[name]
    quiet = channel_for(load_scene(scene), model=name, **options).transmit(SCHEDULE)
    monkeypatch.setattr(kernel, "advance", kernel.advance_noisy)
    noisy = channel_for(load_scene(scene), model=name, **options).transmit(SCHEDULE)
    assert np.array_equal(quiet.t, noisy.t) and np.array_equal(quiet.Y, noisy.Y)
    assert quiet.stats["steps"] == noisy.stats["steps"]


@pytest.mark.parametrize("name", [pytest.param(n, marks=[pytest.mark.slow] if n == "full"
                                                else []) for n in BUILTIN])
def test_the_variant_with_the_step_inlined_computes_what_the_called_one_does(name,
                                                                             monkeypatch):
    """``advance_noisy.inlined`` (the batch kernel's) is ``advance_noisy`` with the step
    inlined: the same steps to the last bit. (The full model's variant is compiled only
    for this test: slow.)"""
    import importlib

    kernel = importlib.import_module(KERNELS[name])
    scene, options = SCENES[name]
    monkeypatch.setattr(kernel, "advance", kernel.advance_noisy)
    called = channel_for(load_scene(scene), model=name, **options).transmit(SCHEDULE)
    monkeypatch.setattr(kernel, "advance", kernel.advance_noisy.inlined)
    inlined = channel_for(load_scene(scene), model=name, **options).transmit(SCHEDULE)
    assert np.array_equal(called.t, inlined.t) and np.array_equal(called.Y, inlined.Y)
    assert called.stats["steps"] == inlined.stats["steps"]


def test_the_fixed_size_variant_refuses_another_state_size(monkeypatch):
    """The batch kernel's variant is compiled for the 4 states of the fast path; the
    6-state lumped-swelling model must not run through it silently."""
    from hgchan.channel import _reduced_kernel as k

    monkeypatch.setattr(k, "advance", k.advance_noisy.inlined)
    scene = load_scene("paper-send-signal").replace(swelling="lumped")
    with pytest.raises(ValueError, match="another state size"):
        channel_for(scene, model="reduced").transmit(SCHEDULE)


def test_the_kernel_without_noise_code_refuses_noise_instead_of_dropping_it():
    run = _reduced_run(20_000, 4096, noisy=True, quiet_kernel=True)
    assert run.status == 7 and "without it" in FAILURES[run.status]


def test_a_noisy_run_takes_the_variant_with_the_noise_code():
    from hgchan.channel import _reduced_kernel as k

    run = _reduced_run(20_000, 4096, noisy=True)
    assert run.advance is k.advance_noisy and run.status == 0


def test_chunking_does_not_change_the_integration():
    # chunks end on the step budget (7 steps) or a full record buffer (64 rows)
    small, big = _reduced_run(7, 64), _reduced_run(20_000, 4096)
    assert len(big.rows) == 1 and len(small.rows) > 100  # returned to Python many times
    assert np.array_equal(small.trace_rows(), big.trace_rows())
    assert np.array_equal(small.events()[0], big.events()[0])
    assert small.counters == big.counters


def test_max_steps_set_by_the_caller_is_a_numerical_failure_not_a_hang():
    from hgchan.channel.reduced import ReducedChannel
    from hgchan.errors import NumericalError

    with pytest.raises(NumericalError, match="step limit"):
        ReducedChannel(load_scene(), max_steps=100).transmit(SCHEDULE)
