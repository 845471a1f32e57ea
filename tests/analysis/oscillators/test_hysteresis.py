"""Simulated amplitude over Q (hgchan.analysis.oscillators.hysteresis), on the supplement's
system (A = 1, B = 50, k = 10), whose oscillation dies near Q = 0.12 into an asymmetric
fixed point ("beyond Q ~ 0.12 the numerical solutions become stable"), and which has a
stable fixed point beside the oscillation below that (hysteresis)."""

import numpy as np
import pytest

from hgchan.analysis.oscillators import coupled_system_scene, fixed_points
from hgchan.analysis.oscillators.hysteresis import amplitude_sweep, simulate_state
from hgchan.errors import InputError

SCENE = coupled_system_scene(A=1.0, B=50.0, k=10.0)


def test_a_run_from_a_stable_fixed_point_stays_there():
    """At Q = 0.05 the stable fixed point coexists with the oscillation: from it the state
    does not move (its Y1 swings by < 1e-6 over the second half), from rest it oscillates."""
    scene = SCENE.replace(Q=0.05)
    fp = [f for f in fixed_points(scene) if f.stable][0]
    rest = simulate_state(scene, 3000.0, fp.state)
    assert np.ptp(rest.Y[rest.t > 1500, 0]) < 1e-6
    assert rest.X[-1, 0] == pytest.approx(fp.state[0], rel=1e-6)


@pytest.mark.parametrize("sweep", ["rest", "down"])
def test_the_oscillation_is_seen_below_the_death_and_not_above(sweep):
    """Q = 0.08 oscillates and Q = 0.16 rests, from rest or sweeping down; the points come
    back in increasing Q whatever the sweep's direction, each with the state it started
    from (down: the end state of the run at the larger Q)."""
    points, starts = amplitude_sweep(SCENE, [0.16, 0.08], sweep=sweep, duration=3000.0,
                                     settle=1500.0)
    assert [p.Q for p in points] == [0.08, 0.16]
    assert [p.oscillating for p in points] == [True, False]
    assert points[0].amplitude > 100 * max(points[1].amplitude, 1e-12)
    assert all(p.sweep == sweep for p in points)
    if sweep == "rest":
        assert np.allclose(starts[0], starts[1])
    else:
        assert not np.allclose(starts[0], starts[1])


def test_a_bad_sweep_names_the_field():
    with pytest.raises(InputError) as info:
        amplitude_sweep(SCENE, [0.1], sweep="sideways", duration=10.0, settle=5.0)
    assert info.value.field == "sweep" and info.value.value == "sideways"
