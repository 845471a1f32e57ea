"""Tests of hgchan.analysis.steady: steady periods of both gels at a constant strain."""

from __future__ import annotations

import json

import pytest

from hgchan.analysis.steady import steady_state
from hgchan.errors import InputError
from hgchan.scenes import load_scene

OPTIONS = {"rtol": 1e-6, "atol": 1e-9}


@pytest.fixture(scope="module")
def uncoupled():
    return steady_state(load_scene("uncoupled"), 0.0, 600.0, **OPTIONS)


def test_uncoupled_period_matches_single_oscillator_formula(uncoupled):
    # (1+B)^2/(4A^2) = 64 at B = 15 is the leading term of the relaxation-oscillation
    # asymptotics in 1/B: it leaves out the time spent near the folds of the slow manifold,
    # a correction of relative order B^(-2/3) (~0.16 at B = 15, times an O(1) coefficient).
    # Measured: 67.34, the formula 5.0 % low (docs/design.md §5.1 "about 5 % low at B = 15").
    # So: the formula must be low, and by less than 10 %.
    T0 = uncoupled.single_oscillator
    assert T0 == 64.0
    for gel in uncoupled.gels:
        assert gel.count >= 4
        assert 1.0 < gel.mean / T0 < 1.10
        assert gel.spread < 1e-3 * gel.mean  # a limit cycle: every period the same
    # identical gels from identical initial states: the same period
    assert uncoupled.gel1.mean == pytest.approx(uncoupled.gel2.mean, rel=1e-9)
    # Phi_inf = 1: the receiver's width never changes, there is no width period
    assert uncoupled.width1.count == 0


def test_uncoupled_strained_sender_runs_faster_and_free():
    # Q = 0, m = inf: gel 2's rate is Phi2 = (1+E)^3 throughout, an exact time rescaling
    state = steady_state(load_scene("uncoupled"), 0.2, 600.0, **OPTIONS)
    assert state.ratio == pytest.approx(1.2 ** 3, rel=1e-4)
    assert not state.locked
    assert state.gel2.count > state.gel1.count + 1


def test_coupled_gels_lock_at_q40(reference_period):
    state = steady_state(load_scene("paper-send-signal"), 0.2, 600.0, **OPTIONS)
    assert state.locked
    assert state.ratio == pytest.approx(1.0, abs=1e-6)
    assert abs(state.gel1.settled.size - state.gel2.settled.size) <= 1
    # the independent reference integration's steady period at E = 0.2 (42.015)
    assert state.gel1.mean == pytest.approx(reference_period(0.2), abs=0.05)
    # the receiver sees the same period in its width as in its Y
    assert state.width1.mean == pytest.approx(state.gel1.mean, rel=1e-6)
    # strong-coupling formula 4-8 % below the simulation at Q = 40 (docs/design.md §5.5)
    for formula in (state.formula_paper, state.formula_volume):
        assert 0.92 < formula / state.gel1.mean < 0.96
    data = state.to_dict()
    json.dumps(data, allow_nan=False)
    assert data["locked"] is True and data["gel1"]["count"] == state.gel1.count


def test_defaults_and_formula_not_applicable():
    # default strain is the scene's E, default settle a third of the duration;
    # B = 2.5 gives (1+B)^2/(4A) = 3.06 < Y* = 5: the strong-coupling formula does not apply
    scene = load_scene("paper-send-signal", {"B": 2.5, "E": 0.1})
    state = steady_state(scene, duration=300.0, **OPTIONS)
    assert state.strain == 0.1 and state.settle == 100.0
    assert state.formula_paper != state.formula_paper  # nan
    assert state.to_dict()["formula_paper"] is None


@pytest.mark.parametrize("kwargs, field", [
    ({"strain": 1.0}, "strain"), ({"strain": -0.1}, "strain"),
    ({"duration": 0.0}, "duration"), ({"settle": 600.0}, "settle"),
])
def test_bad_arguments(kwargs, field):
    args = {"strain": 0.0, "duration": 600.0, **kwargs}
    with pytest.raises(InputError) as err:
        steady_state(load_scene("uncoupled"), **args)
    assert err.value.field == field
