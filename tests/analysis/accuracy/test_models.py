"""What the accuracy analyses share (hgchan.analysis.accuracy.models): the reduced and full
counterparts of a scene, the solver options, and the rough period that sizes the runs."""

import math

import pytest

from hgchan.analysis.accuracy.models import (
    ATOL_FACTOR,
    FULL_EFFECTS,
    effects_text,
    estimated_period,
    finite_list,
    full_counterpart,
    options_label,
    reduced_counterpart,
    solver_options,
)
from hgchan.physics.periods import single_oscillator_period, strong_coupling_period
from hgchan.scenes import load_scene


@pytest.fixture(scope="module")
def reduced():
    return load_scene("paper-send-signal")


def test_counterparts_go_both_ways(reduced):
    full = full_counterpart(reduced)
    assert all(getattr(full, k) == v for k, v in FULL_EFFECTS.items())
    assert full.Q is None and full.A == reduced.A and full.ell == reduced.ell
    assert full_counterpart(full) is full              # already full: unchanged
    back = reduced_counterpart(full)
    assert back.is_reduced and back.Q is None          # the physical groups give Q
    assert reduced_counterpart(reduced) is reduced
    assert effects_text(reduced) == "none (paper's reduced model)"
    # the full effects switched on, each named once (FULL_EFFECTS)
    assert effects_text(full) == ("gel_interior=resolved, swelling=poroelastic, "
                                  "water=diffusive, advection")


def test_solver_options_and_their_label():
    opts = solver_options(1e-4, cells=16)
    assert opts == {"rtol": 1e-4, "atol": 1e-4 * ATOL_FACTOR, "cells": 16}
    assert options_label(opts) == "cells 16 rtol 1e-04"
    assert options_label({}) == "rtol 1e-05"           # the CLI's default tolerance


def test_finite_list_flattens_and_drops_non_finite():
    assert finite_list([[1, math.nan], [math.inf, -2]]) == [1.0, None, None, -2.0]


def test_the_estimated_period_is_the_volume_weighted_formula(reduced):
    """A reduced scene without storage: the strong-coupling period, volume weighting."""
    s = reduced
    expected = strong_coupling_period(0.2, A=s.A, B=s.B, Y_star=s.Y_star, Phi_inf=s.Phi_inf,
                                      m=s.m, weighting="volume")
    assert estimated_period(reduced, 0.2) == pytest.approx(expected, rel=1e-12)


def test_without_a_strong_coupling_formula_the_single_oscillator_sizes_the_run(reduced):
    """Y* above Y_max = (1 + B)^2 / (4A) = 64: the formula does not apply, and the slower
    gel's single-oscillator period (the smaller kappa) stands in."""
    scene = reduced.replace(Y_star=70.0, kappa2=0.5)
    assert estimated_period(scene, 0.2) == pytest.approx(
        single_oscillator_period(scene.A, scene.B, 0.5))
