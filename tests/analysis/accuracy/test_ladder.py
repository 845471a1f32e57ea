"""Accuracy ladder (hgchan.analysis.accuracy.ladder); the rungs, the metrics and the
command have their own tests (test_rungs.py, test_metrics.py, tests/cli/test_accuracy.py).

The ladders here are cut down (few rungs) to stay fast; the full ladder is
``benchmarks/accuracy_ladder.py``.
"""

import json
import math

import numpy as np
import pytest

from hgchan.analysis import accuracy as acc
from hgchan.analysis.accuracy import rungs
from hgchan.protocols import load_protocol
from hgchan.scenes import load_scene

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


# --- the ladder --------------------------------------------------------------------------

@pytest.fixture(scope="module")
def reduced_ladder():
    return acc.accuracy_ladder(load_scene("paper-send-signal"), load_protocol("paper-ternary"),
                               "PRR", quick=True, full=False)


def test_reduced_ladder_converges_in_tolerance(reduced_ladder):
    lad = reduced_ladder
    ref = lad.rungs[lad.reference]
    assert ref.spec.kind == "tolerance" and ref.spec.rtol == 1e-7 and ref.reference
    tol = [r for r in lad.rungs if r.spec.kind == "tolerance"]
    assert [r.spec.rtol for r in tol] == [1e-3, 1e-5, 1e-7]
    assert tol[0].disc > tol[1].disc  # error falls with the tolerance
    assert 1e-5 < tol[0].disc < 1e-3 and tol[1].disc < 2e-5  # measured 2e-4, 4e-6
    assert tol[0].disc_metric == "w"
    assert all(r.symbol_errors == 0 for r in tol)
    assert tol[0].steps < tol[1].steps < ref.steps
    assert all(r.peak_mib > 0 and r.wall > 0 and r.rhs_evals > r.steps for r in tol)
    assert lad.convergence["tolerance"]["rung"] == "rtol 1e-05"
    assert lad.target["met"] is None  # no full model: the target cannot be checked
    assert any(r.pareto for r in lad.rungs)


def test_reduced_ladder_effect_rungs(reduced_ladder):
    by = {r.spec.effect: r for r in reduced_ladder.rungs if r.spec.kind == "effect"}
    store = by["water=quasi-static-storage"]
    # the gap's storage lengthens the period ~15x: no full period in 250-tau windows
    assert store.steady is not None and np.all(store.steady > 600)
    assert store.disc_metric == "c" and store.disc < 1e-4
    assert store.erasures == 9
    assert math.isfinite(by["gap=exact"].disc) and by["gap=exact"].symbol_errors == 0
    na = [r for r in reduced_ladder.rungs if not r.available]
    assert na and all(r.spec.reason for r in na)
    text = "\n".join(__import__("hgchan.cli.accuracy", fromlist=["x"]).ladder_lines(
        reduced_ladder))
    assert "not available: catalyst_in_water" in text


@pytest.mark.slow  # ~8 s
def test_full_ladder_reports_the_model_difference(monkeypatch):
    # two cheap full rungs: the reference (16 cells) and its grid neighbour (8 cells)
    monkeypatch.setattr(rungs, "FULL_RUNGS_QUICK", ((8, 1e-5), (16, 1e-5)))
    monkeypatch.setattr(rungs, "REDUCED_RTOLS_QUICK", (1e-4, 1e-6))
    lad = acc.accuracy_ladder(load_scene("paper-send-signal"), load_protocol("paper-ternary"),
                              "PRR", quick=True)
    ref = lad.rungs[lad.reference]
    assert ref.spec.model == "full" and ref.spec.cells == 16
    assert ref.steady is not None and 700 < ref.steady[0] < 900  # the gap stores species
    assert lad.convergence["grid"]["rung"] == "cells 8 rtol 1e-05"
    assert lad.convergence["error"] < 1e-2
    base = next(r for r in lad.rungs if r.spec.kind == "tolerance" and r.spec.rtol == 1e-4)
    assert base.vs_ref_metric == "s" and base.vs_ref > 0.9  # 57 against ~830
    assert base.disc < 1e-4  # its own discretisation error is tiny: different physics
    store = next(r for r in lad.rungs if r.spec.effect == "water=quasi-static-storage")
    assert 0.01 < store.vs_ref < 0.03  # lumped storage: within ~2 %, not 1 %
    assert lad.target["met"] is False
    text = " ".join(lad.notes)
    assert "different physics" in text and "NO reduced rung" in text
    assert "lumping the gap's storage brings it to" in text
    d = lad.to_dict()
    json.dumps(__import__("hgchan.cli.common", fromlist=["x"]).json_ready(d), allow_nan=False)


