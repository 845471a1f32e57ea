"""The supplement's eq. coupled_system_phi at strong coupling: the synchronised pair's period
against one Brusselator run at the volume-weighted rate, written out with scipy
(conftest.py, not hgchan's code), and a verdict that follows the measured periods."""

import pytest

from hgchan.analysis.paper import Settings
from hgchan.analysis.paper import coupled_phi

A, B, Y_STAR, PHI_INF = 1.0, 15.0, 5.0, 1.5  # scenes/paper-send-signal.toml, m = inf


def _rates(E, pair_rate):
    """(r-, r+) of the synchronised pair at strain E, stiff gels: Phi2 = (1+E)^3 on both
    sides of Y* (docs/design.md §5.8); gel 1 at 1 below Y*, Phi_inf above."""
    phi2 = (1 + E) ** 3
    volume = (pair_rate(1.0, phi2, E), pair_rate(PHI_INF, phi2, E))
    paper = ((1 + phi2) / 2, (PHI_INF + phi2) / 2)
    return volume, paper


@pytest.mark.slow  # the runner ~5 s, each scipy reference 3-10 s on 2 loaded cores
def test_strong_coupling_runs_at_the_volume_weighted_rate(pair_period, pair_rate):
    fig = coupled_phi.coupled_system_phi(Settings(quick=True))
    row = fig.claims[0]
    got = dict(zip(row.values["E"], (p[-1] for p in row.values["periods"])))
    assert set(got) == {0.0, 0.2, 0.4}  # the paper-ternary levels
    for E in (0.0, 0.4):  # the scipy reference takes seconds a call
        volume, paper = _rates(E, pair_rate)
        # the Q -> inf limit is exact: at Q = 4000 the O(1/Q) correction is ~1e-6
        assert got[E] == pytest.approx(pair_period(A, B, Y_STAR, *volume), rel=1e-4)
    # at E = 0 above Y*: (1.5 + 1)/2 = 1.25 against (a1 1.5 + a2 1)/(a1 + a2) = 1.2 with
    # a1 = 1/1.5, a2 = 1: the paper's rate runs the long branch 4 % fast
    volume, paper = _rates(0.0, pair_rate)
    assert got[0.0] / pair_period(A, B, Y_STAR, *paper) - 1 > 0.03
    assert row.verdict == "cannot follow" and "volume-weighted" in row.detail
    # eq. coupled_period at E = 0 by hand: 16^2/(2 x 2.5) + (2 x 5)(0.5)/(2 x 2.5) = 52.2
    formula = fig.claims[1]
    assert formula.values["formula"][0] == pytest.approx(52.2)
    assert formula.verdict == "reproduced" and "-7.7 %" in formula.detail


@pytest.mark.parametrize("rate, verdict", [("paper", "reproduced"),
                                           ("volume", "cannot follow"),
                                           ("neither", "differs")])
def test_rate_verdict_follows_the_measured_periods(monkeypatch, rate, verdict):
    # the runs replaced: every simulation returns the period one Brusselator has at the
    # chosen rate (unit-rate times 2.8 below Y*, 64.5 above, rounded from a run), so the
    # row must say which rate the "measured" periods follow
    from types import SimpleNamespace

    from hgchan.physics.periods import strong_coupling_rates

    S = (2.8, 64.5)
    monkeypatch.setattr(coupled_phi, "unit_rate_times", lambda *a: S)
    state = {}

    def simulate(scene, duration, initial=None, *, strain=None, **kw):
        state["E"] = strain
        return SimpleNamespace(t=None, Y=None)

    def measure(t, Y, settle):
        E = state["E"]
        w = "paper" if rate == "paper" else "volume"
        r = strong_coupling_rates(E, Phi_inf=PHI_INF, m=float("inf"), weighting=w)
        T = S[0] / r[0] + S[1] / r[1]
        T *= 1.05 if rate == "neither" else 1.0
        return T, T, 0, 0

    monkeypatch.setattr("hgchan.analysis.oscillators.simulate_state", simulate)
    monkeypatch.setattr("hgchan.analysis.oscillators.measure_periods", measure)
    row = coupled_phi.coupled_system_phi(Settings(quick=True)).claims[0]
    assert row.verdict == verdict
    # the tolerance is the measured convergence over Q (none here: the 1e-4 floor)
    assert row.tolerance.startswith("0.0001")
