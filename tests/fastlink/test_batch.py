"""The batch path of the reduced channel against the per-message path.

The reference for every number here is :func:`hgchan.link.send_symbols` (integrator with the
full trace, zero-crossing receiver on the recorded width, formula decoder with Brent's
method) on the same symbols: the batch path must reproduce its window periods bit for bit
(the crossings are the same event times) and therefore its decisions.
"""

from __future__ import annotations

import numpy as np
import pytest

from hgchan.analysis.sweep import SweepSettings, cell_tasks, parse_grid, run_cell
from hgchan.fastlink.batch import batch_plan, batch_unsupported, send_batch
from hgchan.link import send_symbols
from hgchan.protocols import load_protocol
from hgchan.scenes import load_scene

SCENE = load_scene("paper-send-signal")
TERNARY = load_protocol("paper-ternary")


def _both(scene, protocol, messages, rtol=1e-5, seeds=()):
    plan = batch_plan(scene, protocol, rtol=rtol, atol=rtol * 1e-3)
    assert not isinstance(plan, str), plan
    res = send_batch(plan, messages, seeds, keep=True)
    decided, periods = [], []
    for k, m in enumerate(messages):
        kw = {"noise_seed": int(seeds[k])} if len(seeds) else {}
        tx = send_symbols(m, scene, protocol, rtol=rtol, atol=rtol * 1e-3, **kw)
        decided.append(tx.decoded.symbols)
        periods.append(tx.decoded.periods)
    return res, np.concatenate(decided), np.concatenate(periods)


@pytest.mark.parametrize("Q, dtau, rtol", [
    (40.0, 250.0, 1e-5),   # the paper's point: no errors
    (40.0, 75.0, 1e-4),    # short windows: erasures and wrong symbols
    (0.01, 250.0, 1e-3),   # weak coupling: the gels do not lock, wrong symbols
])
def test_same_periods_and_decisions_as_the_per_message_path(Q, dtau, rtol):
    rng = np.random.default_rng(11)
    messages = [rng.integers(0, 3, n) for n in (12, 7, 12)]
    res, decided, periods = _both(SCENE.replace(Q=Q), TERNARY.model_copy(update={"dtau": dtau}),
                                  messages, rtol)
    assert np.array_equal(res.periods, periods, equal_nan=True)
    assert np.array_equal(res.decided, decided)
    sent = np.concatenate(messages)
    assert res.symbols == sent.size and res.messages == 3
    assert res.errors == int(np.sum(decided != sent))
    assert res.confusion[:, -1].sum() == int(np.sum(decided < 0))


def test_guard_time_and_four_levels():
    protocol = load_protocol("quaternary").model_copy(update={"guard": 40.0})
    rng = np.random.default_rng(5)
    res, decided, periods = _both(SCENE, protocol, [rng.integers(0, 4, 10)])
    assert np.array_equal(res.periods, periods, equal_nan=True)
    assert np.array_equal(res.decided, decided)


def test_chemical_noise_follows_each_message_seed():
    scene = SCENE.replace(chemical_noise=0.01)
    rng = np.random.default_rng(2)
    messages = [rng.integers(0, 3, 6) for _ in range(2)]
    res, decided, periods = _both(scene, TERNARY, messages, 1e-4, seeds=[17, 23])
    assert np.array_equal(res.periods, periods, equal_nan=True)
    assert np.array_equal(res.decided, decided)


def test_stops_after_the_message_that_reaches_the_error_target():
    # dtau = 50 is under one period per window: every symbol is an erasure (test_sweep)
    plan = batch_plan(SCENE, TERNARY.model_copy(update={"dtau": 50.0}), rtol=1e-3,
                      atol=1e-6)
    res = send_batch(plan, [np.zeros(5, dtype=int)] * 4, stop_errors=7)
    assert (res.messages, res.next_message, res.errors) == (2, 2, 10)


def test_cells_give_the_same_counts_on_both_paths():
    base = SweepSettings(max_symbols=60, batch=20, target_errors=10, rtol=1e-4)
    # unlocked gels (Q = 0.01: wrong symbols), short windows (erasures), the paper's point
    axes = parse_grid(["Q=0.01,40", "dtau=60,75,250"])
    for batched, per_message in zip(
            cell_tasks(SCENE, TERNARY, axes, base),
            cell_tasks(SCENE, TERNARY, axes, SweepSettings(**{**base.__dict__,
                                                             "batched": False}))):
        a, b = run_cell(batched), run_cell(per_message)
        for k in ("symbols", "errors", "erasures", "bit_errors", "messages", "confusion",
                  "strain_n"):
            assert a[k] == b[k], k
        assert a["mean_period"] == pytest.approx(b["mean_period"], rel=1e-12)
        # strain statistics: table interpolation instead of Brent's method
        if b["strain_err_mean"] is not None:
            assert a["strain_err_mean"] == pytest.approx(b["strain_err_mean"], abs=1e-5)


@pytest.mark.parametrize("change, decoder, needle", [
    ({"measurement_noise": 0.02}, "formula", "measurement noise"),
    ({"swelling": "lumped"}, "formula", "swelling"),
    ({}, "calibrated", "decoder 'calibrated'"),
])
def test_cells_the_batch_path_refuses_say_why(change, decoder, needle):
    reason = batch_unsupported(SCENE.replace(**change), TERNARY, decoder)
    assert reason is not None and needle in reason
    assert batch_unsupported(SCENE, TERNARY, "formula") is None


def test_margin_tolerance_gives_the_tight_tolerance_ser_over_a_grid():
    from hgchan.fastlink.batch import margin_tolerance

    chosen = margin_tolerance(SCENE, TERNARY)
    assert not isinstance(chosen, str)
    # far below the margin, as claimed, and looser than the default 1e-5
    assert chosen.period_error * chosen.safety <= chosen.margin and chosen.rtol > 1e-5
    assert "rtol" in chosen.text()
    # around the point the margin is measured at: erasures at dtau 100, none at 250.
    # (Not at weak coupling near the erasure edge: at Q = 0.03, dtau = 100 one window in
    # 40 changes between an erasure and a decision from rtol 1e-2 to 1e-7, because a
    # crossing near a window edge moves; the period-to-boundary margin does not bound that.)
    axes = parse_grid(["Q=40,1000", "dtau=100,250"])
    tables = []
    for rtol in (chosen.rtol, 1e-7):
        settings = SweepSettings(max_symbols=40, batch=20, target_errors=1000, rtol=rtol)
        tables.append([(run_cell(t)["confusion"]) for t in cell_tasks(SCENE, TERNARY, axes,
                                                                      settings)])
    assert tables[0] == tables[1]
    assert sum(np.trace(np.array(c)[:, :3]) < 40 for c in tables[1]) >= 1  # some errors


def test_partial_adds_to_a_tally_as_the_per_message_windows_do():
    # the reference tally is built by SymbolTally.add from the per-message path's decisions
    # and periods (send_symbols); the batch path's partial must give the same counts
    from hgchan.analysis.statistics import SymbolTally

    rng = np.random.default_rng(3)
    messages = [rng.integers(0, 3, n) for n in (9, 6)]
    protocol = TERNARY.model_copy(update={"dtau": 75.0})    # erasures and wrong symbols
    res, decided, periods = _both(SCENE, protocol, messages, 1e-4)
    assert set(SymbolTally.SUMS) <= set(res.partial())
    batch, reference = SymbolTally(3), SymbolTally(3)
    batch.add_partial(res.partial())
    bounds = np.cumsum([0] + [len(m) for m in messages])
    for k, m in enumerate(messages):
        a, b = bounds[k], bounds[k + 1]
        reference.add(m, decided[a:b], periods=periods[a:b])
    assert np.array_equal(batch.confusion, reference.confusion)
    assert reference.errors > 0
    for name in ("bit_errors", "period_n", "messages"):
        assert getattr(batch, name) == getattr(reference, name), name
    assert batch.period_sum == pytest.approx(reference.period_sum, rel=1e-12)
