"""Network diagnostics (hgchan.network.diagnostics) on event logs whose answers are known:
gels switching on exact clocks, so that periods, phases, locking, lags, clusters and the
Kuramoto order parameter can be worked out by hand."""

from types import SimpleNamespace

import numpy as np
import pytest

from hgchan.channel.base import EventLog
from hgchan.network.diagnostics import (
    clusters,
    deswell_times,
    event_phase,
    locking_table,
    order_parameter,
    period_track,
    window,
)
from hgchan.network.scene import network_from_dict

T_END = 1000.0


def trace(*clocks, stops=None):
    """A trace whose gel i deswells at offset_i + k period_i (``clocks`` = (offset,
    period) pairs), with a reswell event between each that must be ignored; gel i's
    last deswell is before ``stops[i]`` (default: the end of the run)."""
    t, gel, kind = [], [], []
    for i, (offset, period) in enumerate(clocks):
        d = np.arange(offset, T_END if stops is None else stops[i], period)
        t += list(d) + list(d + 0.3 * period)
        gel += [i] * (2 * d.size)
        kind += ["deswell"] * d.size + ["reswell"] * d.size
    order = np.argsort(t)
    log = EventLog(np.array(t)[order], np.array(gel)[order], np.array(kind)[order],
                   np.zeros(len(t), bool))
    return SimpleNamespace(t=np.array([0.0, T_END]), events=log)


def net(n):
    gels = [{"name": f"g{k}", "role": "passive", "position": 26.0 * k} for k in range(n)]
    gels[0]["role"], gels[-1]["role"] = "sender", "receiver"
    return network_from_dict({"Q": 40.0, "gels": gels})


def test_deswell_times_and_periods():
    tr = trace((3.0, 50.0), (10.0, 37.0))
    assert deswell_times(tr, 1)[:3].tolist() == [10.0, 47.0, 84.0]
    t, T = period_track(tr, 0)
    assert t[0] == 53.0 and np.allclose(T, 50.0)


def test_event_phase_by_hand():
    """Deswells at 10, 60, 110, ...: at 35 the phase is 2 pi (0 + 25/50) = pi; at 135,
    2 pi (2 + 25/50) = 5 pi; before the first event it is nan."""
    tr = trace((10.0, 50.0))
    got = event_phase(tr, 0, np.array([5.0, 35.0, 135.0]))
    assert np.isnan(got[0]) and got[1:] == pytest.approx([np.pi, 5 * np.pi])
    # at the k-th event itself the phase is 2 pi k, the first event (k = 0) included
    assert event_phase(tr, 0, np.array([10.0, 60.0, 160.0])) == pytest.approx(
        [0.0, 2 * np.pi, 6 * np.pi])


def test_window_is_the_last_fraction_of_the_run():
    assert window(trace((0.0, 50.0)), 0.25) == (750.0, 1000.0)


def test_locking_table_by_hand():
    """Sender every 50 from 0; gel 1 every 50 from 10: its phase trails by
    2 pi 10/50 = 0.4 pi, locked; gel 2 every 37: ratio 37/50 = 0.74, not locked, no lag,
    a cluster of its own (-1). The lags 0 and -0.4 pi are 1.26 rad apart: two clusters."""
    rows = locking_table(net(3), trace((0.0, 50.0), (10.0, 50.0), (5.0, 37.0)))
    assert [r["locked"] for r in rows] == [True, True, False]
    assert rows[0]["ratio"] == pytest.approx(1.0) and rows[0]["phase_lag"] == \
        pytest.approx(0.0, abs=1e-12)
    assert rows[1]["phase_lag"] == pytest.approx(-0.4 * np.pi, abs=1e-9)
    assert rows[1]["period"] == pytest.approx(50.0)
    assert rows[2]["ratio"] == pytest.approx(0.74, abs=1e-9)
    assert rows[2]["phase_lag"] is None and rows[2]["phase_drift"] > np.pi
    assert [r["cluster"] for r in rows] == [0, 1, -1]
    assert [r["gel"] for r in rows] == ["g0", "g1", "g2"]


def test_a_gel_that_stops_oscillating_in_the_window_is_not_locked():
    """Gel 1 keeps the sender's clock (every 50 from 0) until it stops at 600: in the
    window [500, 1000] it deswells at 500, 550 and 600 (3 cycles against the sender's 10,
    500 to 950), with the sender's period and no phase drift where both have a phase. Its
    oscillation died (the supplement's oscillator death), so it is not locked."""
    rows = locking_table(net(2), trace((0.0, 50.0), (0.0, 50.0), stops=[T_END, 601.0]))
    assert (rows[0]["cycles"], rows[1]["cycles"]) == (10, 3)
    assert rows[1]["ratio"] == pytest.approx(1.0) and rows[1]["phase_drift"] < 1e-9
    assert rows[1]["locked"] is False and rows[1]["phase_lag"] is None


def test_clusters_wrap_around_pi():
    """-3.1 and 3.1 are 2 pi - 6.2 = 0.083 rad apart across the branch cut: one cluster."""
    assert clusters([0.0, 0.2, 3.1, -3.1, float("nan"), 0.5]) == [0, 0, 1, 1, -1, 2]


@pytest.mark.parametrize("offset,R", [(0.0, 1.0), (25.0, 0.0), (50.0 / 3, 0.5)])
def test_order_parameter_of_two_clocks(offset, R):
    """Two gels of period 50, the second ``offset`` behind: phase difference
    delta = 2 pi offset / 50, R = |1 + e^{i delta}| / 2 = |cos(delta / 2)|: 1 in phase,
    0 in antiphase, cos(pi / 3) = 0.5 a third of a period apart."""
    t, got = order_parameter(net(2), trace((0.0, 50.0), (offset, 50.0)))
    assert t[0] == 500.0 and t[-1] == 1000.0
    ok = np.isfinite(got)
    assert ok.sum() > 300 and got[ok] == pytest.approx(R, abs=1e-9)


def test_order_parameter_without_oscillation_is_nan():
    quiet = SimpleNamespace(t=np.array([0.0, T_END]), events=EventLog(
        np.empty(0), np.empty(0, int), np.empty(0, dtype="<U7"), np.empty(0, bool)))
    _, R = order_parameter(net(2), quiet)
    assert np.all(np.isnan(R))
