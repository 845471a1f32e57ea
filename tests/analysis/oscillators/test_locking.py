"""hgchan.analysis.oscillators.locking: simulated periods lock to the supplement's integer
plateaus; the asymptotic prediction beside them."""

import json

import pytest

from hgchan.analysis.oscillators import coupled_system_scene, simulate_state
from hgchan.analysis.oscillators.locking import find_plateaus, locking_analysis, measure_periods

PAPER = dict(A=1.0, B=50.0, k=10.0)  # the supplement's t1_t2_plot


@pytest.mark.parametrize("Q,n", [(0.00075, 9), (0.0055, 2), (0.006, 2), (0.02, 1)])
def test_simulated_periods_lock_to_integers_on_plateaus(Q, n):
    # plateaus identified with `hgchan analyze locking`: 9 on 7.3e-4..8.9e-4,
    # 2 on 5.4e-3..6.5e-3, 1 from 7.8e-3 to the death of the oscillation
    scene = coupled_system_scene(**PAPER, Q=Q)
    duration = 12000.0 if n > 2 else 4000.0
    trace = simulate_state(scene, duration, rtol=1e-7)
    T1, T2, _, _, ratio, rotation, n1 = measure_periods(trace.t, trace.Y, duration / 3)
    assert n1 >= 4
    assert abs(ratio - n) < 1e-2
    assert rotation == pytest.approx(n, abs=1e-12)


def test_locking_analysis_finds_a_plateau_and_predictions():
    res = locking_analysis([0.0055, 0.006, 0.02, 0.03], duration=4000.0)
    assert [pl.n for pl in res.plateaus] == [2, 1]
    assert res.plateaus[0].max_deviation < 1e-2
    for p in res.points:
        assert p.oscillating and p.prediction.T2 == pytest.approx(p.T2, rel=0.06)
    assert res.points[-1].prediction.n == 1
    json.dumps(res.to_dict(), allow_nan=False)


def test_find_plateaus_splits_runs():
    from hgchan.analysis.oscillators.locking import LockingPoint

    def pt(q, r):
        return LockingPoint(q, r, 1.0, 0, 0, r, r, 5, True, None)

    pl = find_plateaus([pt(1, 3.001), pt(2, 2.999), pt(3, 2.5), pt(4, 2.0), pt(5, 2.02)])
    assert [(p.n, p.points) for p in pl] == [(3, 2), (2, 1)]


# --- spectra --------------------------------------------------------------------------------

