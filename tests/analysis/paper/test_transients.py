"""compare_full_model's "the transient behaviour differs significantly": the settling of each
model onto its cycle, measured on located crossings, and a verdict that follows the runs
(the runs are replaced by signals whose transients are known by construction)."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from hgchan.analysis.paper import Settings, runners


def _phase(t, period, excess, decay):
    """Cycles completed by tau t when the period is period (1 + excess e^(-t/decay)):
    the integral of 1/P, by the trapezoid rule on the fine grid."""
    rate = 1.0 / (period * (1.0 + excess * np.exp(-t / decay)))
    return np.concatenate([[0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * np.diff(t))])


def _width(t, period, excess=0.0, decay=1.0):
    """Two free-gel widths switching between a0 = 1 and a0/Phi_inf = 0.5 once a cycle."""
    ph = _phase(t, period, excess, decay)
    w = 0.75 + 0.25 * np.tanh(8 * np.sin(2 * np.pi * ph))
    return np.column_stack([w, w]), ph


def test_settling_counts_the_periods_a_transient_lasts():
    # a period 20 % long at tau = 0, relaxing as e^(-t/100) toward 50: the k-th interval
    # is 1 % off the settled one while 0.2 e^(-t/100) > 0.01, i.e. up to t = 100 ln 20 =
    # 300 tau (six periods); the settled crossings must come after that, and a signal
    # with no transient is settled from its first crossing
    t = np.linspace(0.0, 2000.0, 200001)
    w, _ = _width(t, 50.0, 0.2, 100.0)
    s = runners.settling(t, w[:, 0], 0.75, 0.01)
    assert s["period"] == pytest.approx(50.0, rel=1e-6)
    assert 100 * math.log(20) - 60 < s["settle_time"] < 100 * math.log(20) + 60
    # the first whole interval ends before tau 120: at least 0.2 e^(-1.2) = 0.06 too long
    assert s["unsettled"] >= 4 and s["first_excess"] > 0.2 * math.exp(-1.2)
    w, _ = _width(t, 50.0)
    s = runners.settling(t, w[:, 0], 0.75, 0.01)
    assert s["unsettled"] == 0 and s["first_excess"] == pytest.approx(0.0, abs=1e-6)
    assert s["settle_cycles"] < 1
    # a signal that never crosses: no settling, no traceback
    assert math.isnan(runners.settling(t, np.ones_like(t), 0.75)["settle_time"])


def _runs(reduced_excess):
    """fig2_runs with synthetic traces: the full model (period 74) has a transient that
    lasts several cycles; the paper's reduced model (period 4) has the same transient in
    its own periods when reduced_excess = 0.3, none when 0."""
    from hgchan.scenes import load_scene

    sc = load_scene("paper-fig2")
    n = Settings(quick=True).cells
    t = np.linspace(0.0, 1500.0, 75001)
    wf, phf = _width(t, 74.0, 0.3, 3 * 74.0)
    wr, phr = _width(t, 4.0, reduced_excess, 3 * 4.0)
    Y = np.column_stack([5 + 4 * np.sin(2 * np.pi * phf)] * 2)
    snaps = t[::375]
    x = np.linspace(0.0, sc.ell, 3 * n)
    profiles = [{"x": x, "X": np.full(3 * n, 1.0 + 0.1 * k % 1), "Y": np.full(3 * n, 5.0),
                 "Phi": np.where(x < 1, 1.0, np.nan)} for k in range(snaps.size)]
    full = SimpleNamespace(t=t, width=wf, Y=Y, extra={"snapshot_t": snaps, "Y_walls": Y})
    red = SimpleNamespace(t=t, width=wr, Y=np.column_stack([np.sin(2 * np.pi * phr)] * 2))
    cmp = SimpleNamespace(full=full, reduced=red, full_period=74.0, reduced_period=4.0)
    fit = SimpleNamespace(Q=None, Q_message="not identifiable", rate_scale=0.054,
                          phase_lag=0.1)
    return {"scene": sc, "duration": 1500.0, "compare": cmp, "profiles": profiles,
            "storage": full, "fit": fit}


@pytest.mark.parametrize("reduced_excess, verdict", [(0.0, "reproduced"),
                                                      (0.3, "differs")])
def test_transient_verdict_follows_the_runs(monkeypatch, reduced_excess, verdict):
    # the full model's period starts 30 % long and relaxes over three periods: 1 % is
    # reached near 3 ln 30 = 10 periods. A reduced model settled from its first crossing
    # is > 1 cycle apart ("reproduced"); one with the same transient in its own periods
    # settles at the same cycle ("differs": the transients are equal)
    monkeypatch.setattr(runners, "fig2_runs", lambda settings: _runs(reduced_excess))
    figs = runners.full_plots(Settings(quick=True))
    row = next(c for c in figs[1].claims if "transient" in c.claim)
    assert row.verdict == verdict
    full = row.values["full"]
    assert 3 * math.log(30) - 2 < full["settle_cycles"] < 3 * math.log(30) + 2
    paper = row.values["reduced (Q = 40)"]
    assert row.value == pytest.approx(full["settle_cycles"] - paper["settle_cycles"])
    assert f"{full['settle_cycles']:.3g} of its periods" in row.measured
    assert (abs(row.value) >= 1) == (verdict == "reproduced")
    # the figure's data carries what panel (c) draws: every model's reswelling of gel 2
    assert set(figs[1].data["reswell"]) == set(row.values)
