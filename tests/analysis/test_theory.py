"""The Gaussian decision model of :mod:`hgchan.analysis.theory` and its SER prediction.

Q-function values are computed here independently (math.erfc, and the tabulated
Q(1) = 0.158655, Q(2) = 0.0227501, Q(3) = 0.0013499 of the standard normal)."""

from __future__ import annotations

import math

import pytest

from hgchan.analysis.theory import decision_error, gaussian_q, thresholds, verdict


@pytest.mark.parametrize("x,table", [(1.0, 0.158655), (2.0, 0.0227501), (3.0, 0.0013499)])
def test_q_function_matches_the_normal_table(x, table):
    assert gaussian_q(x) == pytest.approx(table, abs=5e-7)


def test_decision_error_of_a_known_sigma_and_threshold_distance():
    # mean 50, sigma 2: thresholds 46 (2 sigma below) and 56 (3 sigma above)
    expected = 0.5 * math.erfc(2 / math.sqrt(2)) + 0.5 * math.erfc(3 / math.sqrt(2))
    assert decision_error(50.0, 2.0, 46.0, 56.0) == pytest.approx(expected, rel=1e-12)
    # an outer level: one side open
    assert decision_error(50.0, 2.0, 46.0, None) == pytest.approx(
        0.5 * math.erfc(math.sqrt(2)), rel=1e-12)
    # no noise: 0 inside, 1 outside; no period: an erasure, always an error
    assert decision_error(50.0, 0.0, 46.0, 56.0) == 0.0
    assert decision_error(60.0, 0.0, 46.0, 56.0) == 1.0
    assert decision_error(float("nan"), 1.0, 46.0, 56.0) == 1.0


def test_thresholds_are_the_formula_periods_of_the_strain_midpoints():
    """paper-ternary's levels 0, 0.2, 0.4 on the paper's send-signal scene: the period
    bounds are the paper's formula at the midpoints E = 0.1, 0.3, written out in the test
    (tests/helpers/_paper.py) and worked out by hand there (45.97139, 35.04570), not the
    formula decoder's. More strain, shorter period: level 0 takes the periods above
    T(0.1), level 2 those below T(0.3) (docs/design.md §4.2)."""
    from _paper import BY_HAND, paper_period

    from hgchan.protocols import load_protocol
    from hgchan.scenes import load_scene

    scene, protocol = load_scene("paper-send-signal"), load_protocol("paper-ternary")
    assert list(protocol.levels) == [0.0, 0.2, 0.4]
    # the paper's parameters, which paper_period's stiff-sender form assumes (m = inf)
    assert (scene.A, scene.B, scene.Y_star, scene.Phi_inf, scene.m) == (
        1.0, 15.0, 5.0, 1.5, float("inf"))
    assert (scene.kappa1, scene.kappa2, scene.rate_law) == (1.0, 1.0, "linear")
    t01, t12 = (paper_period(E, A=1.0, B=15.0, Y_star=5.0, Phi_inf=1.5) for E in (0.1, 0.3))
    assert (t01, t12) == (pytest.approx(BY_HAND[0.1], rel=2e-7),
                          pytest.approx(BY_HAND[0.3], rel=2e-7))
    got = thresholds(scene, protocol)
    assert [(lo is None, hi is None) for lo, hi in got] == [
        (False, True), (False, False), (True, False)]
    assert got[0][0] == pytest.approx(t01, rel=1e-12)
    assert got[1] == (pytest.approx(t12, rel=1e-12), pytest.approx(t01, rel=1e-12))
    assert got[2][1] == pytest.approx(t12, rel=1e-12)


def test_verdict():
    assert verdict(0.05, 0.02, 0.08) == "inside"
    assert verdict(0.2, 0.02, 0.08).startswith("above")
    assert verdict(0.001, 0.02, 0.08).startswith("below")


@pytest.mark.slow
def test_prediction_lands_in_the_monte_carlo_interval_at_a_noisy_cell():
    """paper-ternary at dtau = 100 with measurement noise 6 % of the swing: measured SER
    0.073 [0.049, 0.11] over 300 symbols (seed 0); the steady-state prediction (60 windows
    a level, an independent run) must fall inside the interval widened by a factor 1.5."""
    from hgchan.analysis.theory import predict_ser
    from hgchan.analysis.receivers import compare_receivers
    from hgchan.protocols import load_protocol
    from hgchan.scenes import load_scene

    scene = load_scene("paper-send-signal").replace(measurement_noise=0.06)
    protocol = load_protocol("paper-ternary", {"dtau": 100.0})
    row = compare_receivers(scene, protocol, ["zero-crossing"], ["formula"], 300)[0]
    assert row["errors"] > 0
    predicted = predict_ser(scene, protocol)["ser"]
    assert row["ser_low"] / 1.5 <= predicted <= 1.5 * row["ser_high"]


def test_window_model_erasures_from_the_window_geometry():
    """Noise-free steady oscillation of period T at E = 0 and windows of length D with
    T < D < 2 T at uniform random phase: a window holds two crossings (one period) with
    probability D/T - 1, else one (an erasure for the zero-crossing receiver), so the
    erasure share is 2 - D/T; 600 windows give a binomial sd of 0.02."""
    from hgchan.analysis.theory import thresholds, window_model
    from hgchan.analysis.steady import steady_state
    from hgchan.protocols import load_protocol
    from hgchan.scenes import load_scene

    scene = load_scene("paper-send-signal")
    protocol = load_protocol("paper-ternary", {"dtau": 80.0})
    T = steady_state(scene, strain=0.0, duration=1500.0).width1.mean
    assert 40.0 < T < 80.0
    wm = window_model(scene, protocol, 0.0, thresholds(scene, protocol)[0], symbols=150)
    assert wm.windows == 600
    assert wm.erasures == pytest.approx(2.0 - 80.0 / T, abs=0.06)
    # the measured periods are the steady one, inside the level's interval: no other error
    assert wm.outside == 0.0 and wm.p_error == wm.erasures


@pytest.mark.slow
def test_window_model_within_2x_where_the_gaussian_model_says_0():
    """Issue 20, item 6: at dtau = 120 and 10 % measurement noise the Gaussian core says 0
    against 0.064 measured (1000 symbols; 0.0705 in the issue). The steady-state window
    model (an independent run, other seeds) is within a factor 2 of the measured SER
    (0.094 when measured); no window failing would have given no number."""
    import numpy as np

    from hgchan.analysis.theory import predict_ser
    from hgchan.link import send_symbols
    from hgchan.protocols import load_protocol
    from hgchan.scenes import load_scene

    scene = load_scene("paper-send-signal", {"measurement_noise": 0.1})
    protocol = load_protocol("paper-ternary", {"dtau": 120.0})
    symbols = np.random.default_rng(0).integers(0, 3, 1000)
    tx = send_symbols(symbols, scene, protocol, decoder="formula", receiver="zero-crossing")
    measured = float(np.mean(tx.decoded.symbols != symbols))
    prediction = predict_ser(scene, protocol, seed=1)
    assert measured >= 1e-3 and prediction["ser_window"] >= 1e-3
    assert 0.5 <= prediction["ser_window"] / measured <= 2.0


def test_window_model_gives_no_number_below_its_resolution():
    """Noise-free at dtau = 250 no window fails: no SER, the rule-of-three bound instead."""
    from hgchan.analysis.theory import predict_ser
    from hgchan.protocols import load_protocol
    from hgchan.scenes import load_scene

    p = predict_ser(load_scene("paper-send-signal"), load_protocol("paper-ternary"),
                    windows=10, window_symbols=20)
    assert p["ser_window"] is None
    assert p["window_bound"] == pytest.approx(3.0 / (80 * 3))
    assert "rule of three" in p["window_reason"]
