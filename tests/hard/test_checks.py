"""The hard-case suite's own checks (hgchan.analysis.accuracy.hard_cases) shown bad traces.

Each check is run on a real trace it must pass and on copies of it spoilt in one way
(a NaN, a negative concentration, polymer not conserved, a gel in the wrong swelling state,
a switch moved, a width outside the compression law's bounds, too many steps, grids that
do not converge): each spoilt copy must fail. A check made vacuous (``return True``) or
one that drops a condition fails here.

The real traces: the reduced ``Phi_inf=3`` case and the full ``full coarse grid`` case,
both shortened (300 and 200 tau); every check passes on them (asserted first).
"""

from __future__ import annotations

import dataclasses
import math
from types import SimpleNamespace

import numpy as np
import pytest

from hgchan.analysis.accuracy import hard_cases as hc
from hgchan.analysis.accuracy.hard_cases import (CaseRun, case_named, check_convergence,
                                                 check_reference, check_widths,
                                                 polymer_fraction)


def _short(name, duration):
    return dataclasses.replace(case_named(name), duration=duration)


@pytest.fixture(scope="module")
def reduced():
    case = _short("Phi_inf=3", 300.0)
    return case, hc._run(case, hc._build_scene(case), dict(case.options))


@pytest.fixture(scope="module")
def full():
    case = _short("full coarse grid", 200.0)
    return case, hc._run(case, hc._build_scene(case), dict(case.options))


def spoil(run, **arrays):
    """A copy of ``run`` whose trace has the given fields replaced (the rest shared)."""
    return dataclasses.replace(run, trace=dataclasses.replace(run.trace, **arrays))


def spoil_snapshots(run, edit):
    snaps = run.trace.extra["snapshots"].copy()
    edit(snaps, int(run.trace.extra["cells"]))
    return spoil(run, extra={**run.trace.extra, "snapshots": snaps})


# --------------------------------------------------------------------------- finite

def test_finite_passes_the_real_traces(reduced, full):
    assert hc._check_finite(reduced[1]).ok
    assert hc._check_finite(full[1]).ok


@pytest.mark.parametrize("field,value", [("Y", np.nan), ("X", np.inf), ("X", -1e-3),
                                         ("Y", -0.5)])
def test_finite_fails_a_nan_or_negative_sample(reduced, field, value):
    run = reduced[1]
    a = getattr(run.trace, field).copy()
    a[len(a) // 2, 1] = value  # one sample of gel 2
    assert not hc._check_finite(spoil(run, **{field: a})).ok


def test_finite_allows_round_off_below_zero_only(reduced):
    # the documented tolerance: -1e-9 of the largest concentration (round-off of a
    # species at 0); -1e-3 absolute fails above
    run = reduced[1]
    X = run.trace.X.copy()
    X[5, 0] = -1e-12
    assert hc._check_finite(spoil(run, X=X)).ok


@pytest.mark.parametrize("col,value", [(0, np.nan), (1, -1e-3), (0, -2.0)])
def test_finite_fails_a_bad_cell_inside_a_full_snapshot(full, col, value):
    # the summary (interface values) stays good: only one interior cell of one snapshot
    # (water cell n + 2: X at 3k, Y at 3k + 1) is bad, which only the snapshot scan sees
    run = full[1]

    def edit(s, n):
        s[len(s) // 2, 3 * (n + 2) + col] = value
    assert not hc._check_finite(spoil_snapshots(run, edit)).ok


# --------------------------------------------------------------------------- polymer

def test_polymer_passes_the_real_traces(reduced, full):
    assert hc._check_polymer(reduced[1]).ok
    assert hc._check_polymer(full[1]).ok


def test_reduced_polymer_fails_when_a_gels_content_drifts(reduced):
    # a_2 Phi_2 (1 - E) = 1 (gel 2's polymer) broken by 1e-6 at every sample
    run = reduced[1]
    w = run.trace.width.copy()
    w[:, 1] *= 1 + 1e-6
    assert not hc._check_polymer(spoil(run, width=w)).ok


def test_reduced_polymer_fails_a_gel_in_the_wrong_state(reduced):
    # gel 1 deswollen (Phi_inf, width 1/Phi_inf) at samples where Y1 < Y*: its content
    # a_1 Phi_1 is still 1, only the compression law's value of its state is wrong
    run = reduced[1]
    s = run.scene
    below = np.flatnonzero(run.trace.Y[:, 0] < 0.5 * s.Y_star)[:10]
    assert below.size == 10 and np.all(run.trace.Phi[below, 0] == 1.0)
    Phi, w = run.trace.Phi.copy(), run.trace.width.copy()
    Phi[below, 0], w[below, 0] = s.Phi_inf, 1.0 / s.Phi_inf
    bad = spoil(run, Phi=Phi, width=w)
    assert np.allclose(bad.trace.width[:, 0] * bad.trace.Phi[:, 0], 1.0)
    assert not hc._check_polymer(bad).ok


def test_reduced_polymer_fails_gel_two_at_the_uncompressed_fraction(reduced):
    # gel 2 at Phi_2 = 1 (E = 0's swollen value) where the law gives (1+E)^3 (m = inf):
    # its content kept at 1/(1-E) through the width, so only the law's value is wrong
    run = reduced[1]
    E = run.trace.strain
    assert polymer_fraction(0.2, 1.0, math.inf) == pytest.approx(1.2 ** 3)
    swollen = run.trace.Y[:, 1] < 0.5 * run.scene.Y_star
    Phi, w = run.trace.Phi.copy(), run.trace.width.copy()
    Phi[swollen, 1] = 1.0
    w[swollen, 1] = 1.0 / (1.0 - E[swollen])
    assert not hc._check_polymer(spoil(run, Phi=Phi, width=w)).ok


def test_full_polymer_fails_a_cell_gaining_polymer(full):
    run = full[1]

    def edit(s, n):  # U of gel 1's first cell (column 2), one snapshot
        s[3, 2] *= 1 + 1e-6
    assert not hc._check_polymer(spoil_snapshots(run, edit)).ok

    def edit2(s, n):  # gel 2's last cell, every snapshot
        s[:, 3 * (3 * n - 1) + 2] += 1e-7
    assert not hc._check_polymer(spoil_snapshots(run, edit2)).ok


def test_full_polymer_fails_without_snapshots(full):
    run = full[1]
    extra = {**run.trace.extra, "snapshots": run.trace.extra["snapshots"][:0],
             "snapshot_t": run.trace.extra["snapshot_t"][:0]}
    assert not hc._check_polymer(spoil(run, extra=extra)).ok


# --------------------------------------------------------------------------- steps

def test_steps_fails_too_many_or_too_many_rejected(reduced):
    case, run = reduced
    st = run.trace.stats
    assert hc._check_steps(case, run).ok
    assert int(st["steps"]) <= case.max_steps
    many = spoil(run, stats={**st, "steps": case.max_steps + 1})
    assert not hc._check_steps(case, many).ok
    rejected = spoil(run, stats={**st, "rejected": int(st["steps"]) // 2 + 1})
    assert not hc._check_steps(case, rejected).ok
    tight = dataclasses.replace(case, max_steps=int(st["steps"]) - 1)
    assert not hc._check_steps(tight, run).ok


# --------------------------------------------------------------------------- reference

def _events(run, **changes):
    return dataclasses.replace(run.trace.events, **changes)


def test_reference_passes_the_real_trace(reduced):
    case, run = reduced
    check, T_ref = check_reference(case, run)
    assert check.ok, check.detail
    assert 20 < T_ref < 60


def test_reference_fails_a_switch_moved_by_a_hundredth_of_a_tau(reduced):
    # one switch of gel 1 moved by 0.01 tau: 3e-4 of the period (allowed 1e-4); the
    # median period and every count are unchanged, so only the switch-by-switch
    # comparison sees it
    case, run = reduced
    ev = run.trace.events
    t = ev.t.copy()
    k = np.flatnonzero((ev.gel == 0) & (ev.kind == "deswell"))[3]
    t[k] += 0.01
    assert not check_reference(case, spoil(run, events=_events(run, t=t)))[0].ok


def test_reference_fails_a_missing_switch(reduced):
    case, run = reduced
    ev = run.trace.events
    k = np.flatnonzero((ev.gel == 1) & (ev.kind == "reswell"))[-1]
    keep = np.arange(ev.t.size) != k
    missing = _events(run, t=ev.t[keep], gel=ev.gel[keep], kind=ev.kind[keep],
                      merged=ev.merged[keep])
    assert not check_reference(case, spoil(run, events=missing))[0].ok


def test_reference_fails_an_extra_switch(reduced):
    case, run = reduced
    ev = run.trace.events
    extra = _events(run, t=np.append(ev.t, ev.t[-1] + 1.0), gel=np.append(ev.gel, 0),
                    kind=np.append(ev.kind, "deswell").astype(object),
                    merged=np.append(ev.merged, False))
    assert not check_reference(case, spoil(run, events=extra))[0].ok


def test_reference_period_tolerance_is_applied(reduced):
    # two integrations (hgchan's at rtol 1e-5, scipy's at 1e-10) never agree to the
    # last bit, so a case demanding the period exactly (period_rtol = 0) must fail
    case, run = reduced
    assert not check_reference(dataclasses.replace(case, period_rtol=0.0), run)[0].ok


def test_reference_fails_time_stretched_by_1e4(reduced):
    case, run = reduced
    t = run.trace.events.t * (1 + 1e-4)
    assert not check_reference(case, spoil(run, events=_events(run, t=t)))[0].ok


# --------------------------------------------------------------------------- widths

def test_widths_pass_the_real_trace(full):
    assert check_widths(full[1]).ok


def test_widths_fail_gel_one_beyond_its_swollen_width(full):
    run = full[1]
    w = run.trace.width.copy()
    w[len(w) // 2, 0] = 1.0 + 1e-6  # the swollen width of polymer 1 is 1/Phi = 1
    assert not check_widths(spoil(run, width=w)).ok


def test_widths_fail_gel_two_outside_the_compression_law(full):
    # gel 2 (m = inf, E = 0.2): its only equilibrium width is 1/((1-E)(1+E)^3)
    run = full[1]
    lo = 1.0 / (0.8 * 1.2 ** 3)
    assert np.allclose(run.trace.width[:, 1], lo, rtol=1e-9)
    for factor in (1 - 1e-6, 1 + 1e-6):
        w = run.trace.width.copy()
        w[-1, 1] = lo * factor
        assert not check_widths(spoil(run, width=w)).ok


def test_widths_fail_gel_one_that_never_deswells_fully(full):
    # clipped at 1.01 / Phi_inf: within its bounds, but never reaching the deswollen width
    run = full[1]
    w = run.trace.width.copy()
    w[:, 0] = np.maximum(w[:, 0], 1.01 / run.scene.Phi_inf)
    assert not check_widths(spoil(run, width=w)).ok
    w = run.trace.width.copy()
    w[:, 0] = np.minimum(w[:, 0], 0.99)  # nor swelling fully
    assert not check_widths(spoil(run, width=w)).ok


# --------------------------------------------------------------------------- convergence

def fake(T):
    """A CaseRun whose observable is the one period ``T`` (the convergence check reads
    nothing else)."""
    tx = SimpleNamespace(window_periods=SimpleNamespace(periods=[T]))
    return CaseRun(None, None, tx, 0.0, math.nan, {})


CASE = case_named("full coarse grid")  # grids 8/16/32, case grid 8, period_rtol 1e-4


def grids(T_of_h, tight_factor=1.0):
    g = CASE.convergence_grids
    runs = {n: fake(T_of_h(1.0 / n)) for n in g}
    return runs, fake(T_of_h(1.0 / CASE.cells) * tight_factor)


def test_convergence_passes_second_order_convergence():
    # T(h) = 50 + 0.2 h^2: order 2, Aitken's limit exactly 50, the 8-cell grid 6e-5 off
    runs, tight = grids(lambda h: 50.0 + 0.2 * h * h, 1 + 1e-6)
    check = check_convergence(CASE, runs, tight)
    assert check.ok, check.detail
    assert "order 2," in check.detail and "limit 50:" in check.detail


def test_convergence_fails_grids_that_do_not_converge():
    # each halving shrinks the change by 0.8 only (observed order 0.32 < 1)
    T = {8: 50.003, 16: 50.002, 32: 50.0012}
    runs = {n: fake(v) for n, v in T.items()}
    assert not check_convergence(CASE, runs, fake(T[8])).ok


def test_convergence_fails_below_first_order():
    # T(h) = 50 + 0.01 h^0.8: converging, but slower than first order
    runs, tight = grids(lambda h: 50.0 + 0.01 * h ** 0.8)
    assert not check_convergence(CASE, runs, tight).ok


def test_convergence_fails_a_case_grid_far_from_the_limit():
    # second order, but the 8-cell grid 2/64/50 = 6e-4 off the limit (allowed 1e-4)
    runs, tight = grids(lambda h: 50.0 + 2.0 * h * h)
    assert not check_convergence(CASE, runs, tight).ok


def test_convergence_fails_when_the_time_step_matters():
    # grids converge, but rtol 1e-8 moves the period by 1e-3 (allowed 1e-4)
    runs, tight = grids(lambda h: 50.0 + 0.2 * h * h, 1 + 1e-3)
    assert not check_convergence(CASE, runs, tight).ok


# np.nanmedian of the NaN-only grid warns inside the check (reported: it leaks a
# RuntimeWarning); the verdict is what is tested here
@pytest.mark.filterwarnings("ignore:All-NaN slice encountered:RuntimeWarning")
def test_convergence_fails_a_missing_period():
    runs, tight = grids(lambda h: 50.0 + 0.2 * h * h)
    runs[16] = fake(math.nan)
    assert not check_convergence(CASE, runs, tight).ok
