"""The rungs of the accuracy ladder (hgchan.analysis.accuracy.rungs): which scene, model
and options each runs, or why none can; and the neighbours of the finest rung."""

import math

import pytest

from hgchan.analysis import accuracy as acc
from hgchan.analysis.accuracy.rungs import (
    FULL_RUNGS,
    REDUCED_RTOLS,
    RungSpec,
    availability,
    effect_changes,
    neighbours,
)
from hgchan.scenes import load_scene


def test_neighbours_of_the_finest_rung():
    specs = [acc.RungSpec(f"{c} {r}", "full", "grid", None, "full", acc.solver_options(r, cells=c))
             for c, r in ((8, 1e-5), (16, 1e-5), (32, 1e-5), (32, 1e-6), (16, 1e-6))]
    finest, grid, tol = acc.neighbours(specs)
    assert (finest.cells, finest.rtol) == (32, 1e-6)
    assert (grid.cells, grid.rtol) == (16, 1e-6)
    assert (tol.cells, tol.rtol) == (32, 1e-5)


def test_ladder_lists_every_effect_and_says_why_one_is_not_available():
    specs = acc.ladder_specs(load_scene("paper-send-signal"), quick=True)
    effects = {s.effect: s for s in specs if s.kind == "effect" and not s.hidden}
    for name in ("water=quasi-static-storage", "gap=exact", "m=100 (finite stiffness)",
                 "catalyst_in_water", "advection", "water=diffusive"):
        assert name in effects
    assert "needs a resolved water gap" in effects["catalyst_in_water"].reason
    assert "poroelastic" in effects["advection"].reason
    assert effects["water=quasi-static-storage"].reason is None
    full = [s for s in specs if s.model == "full"]
    assert [s.cells for s in full] == [8, 16, 32]
    assert full[0].scene.gel_interior == "resolved" and full[0].scene.Q is None
    assert full[0].scene.ell == 25.0 and full[0].scene.Da == 1.0
    assert [s.steady for s in full] == [False, True, True]


def test_the_full_ladder_has_every_tolerance_and_grid():
    specs = acc.ladder_specs(load_scene("paper-send-signal"))
    tol = [s for s in specs if s.kind == "tolerance"]
    assert [s.rtol for s in tol] == list(REDUCED_RTOLS) and all(s.steady for s in tol)
    grid = [s for s in specs if s.model == "full" and s.kind == "grid"]
    assert [(s.cells, s.rtol) for s in grid] == list(FULL_RUNGS)
    # every effect rung that runs has a hidden finer reference of the same physics,
    # except the stochastic one (its step is bound by the noise, not the tolerance)
    shown = [s for s in specs if s.kind == "effect" and s.reason is None and not s.hidden
             and s.model != "full" and not s.physics.startswith("full")]
    for s in shown:
        refs = [r for r in specs if r.hidden and r.physics == s.physics]
        assert (refs == []) == (s.scene.chemical_noise > 0), s.physics


def test_effect_changes_switch_one_thing_at_a_time():
    reduced = load_scene("paper-send-signal")
    changes = {what: c for _, what, c in effect_changes(reduced)}
    assert changes["gap=exact"] == {"gap": "exact"}
    assert changes["m=100 (finite stiffness)"] == {"m": 100.0}       # the scene's m is inf
    assert all(len(c) == 1 for c in changes.values())
    stiff = effect_changes(reduced.replace(m=100.0))
    assert ("effect", "m=inf (stiff gels)", {"m": math.inf}) in stiff


def test_availability_gives_the_model_or_the_reason():
    base = load_scene("paper-send-signal")
    scene, model, why = availability({"gap": "exact"}, base)
    assert (model, why) == ("reduced", None) and scene.gap == "exact"
    scene, model, why = availability({"advection": True}, base)
    assert model is None and "poroelastic" in why
    scene, model, why = availability({"Q": -1.0}, base)
    assert scene is None and why.startswith("invalid alone")


def test_neighbours_of_nothing_and_of_a_lone_rung():
    assert neighbours([]) == (None, None, None)
    only = RungSpec("x", "p", "grid", None, "full", {"rtol": 1e-5, "cells": 8})
    assert neighbours([only]) == (only, None, None)
    assert (only.cells, only.rtol, only.fineness) == (8, 1e-5, (8, -1e-5))
    assert RungSpec("y", "p", "tolerance", None).rtol == pytest.approx(1e-5)  # the default
