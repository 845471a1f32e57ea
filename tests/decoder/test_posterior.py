"""The posterior confidence (hgchan.decoder.posterior) on synthetic windows drawn from a
known per-level distribution, so the true posterior is known in closed form:
log T_k ~ N(mu_d, s_d^2) for level d, equiprobable levels,
P(d | T) = N(log T; mu_d, s_d) / sum_d' N(log T; mu_d', s_d').
"""

from __future__ import annotations

import numpy as np
import pytest
from typer.testing import CliRunner

from hgchan.decoder.base import DecodedSymbols
from hgchan.decoder.posterior import (learn_levels, period_posteriors, posterior_confidence,
                                      posterior_flags)

MU = np.log([50.0, 42.0, 35.0])
SIGMA = np.array([0.06, 0.05, 0.07])


def windows(n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    sent = rng.integers(0, 3, n)
    return sent, np.exp(MU[sent] + SIGMA[sent] * rng.standard_normal(n))


def true_posterior(T: np.ndarray) -> np.ndarray:
    z = (np.log(T)[:, None] - MU[None, :]) / SIGMA[None, :]
    f = np.exp(-0.5 * z * z) / SIGMA[None, :]
    return f / f.sum(axis=1, keepdims=True)


def test_em_on_the_message_recovers_the_true_posterior():
    """EM from a start 8 % off (as the strong-coupling formula is) on 20 000 windows: the
    posterior close to the closed form. What is left is the mixture MLE's own sampling
    error (the levels overlap: gaps of 0.17 in log T against spreads of 0.05-0.07):
    measured on three seeds, the 99th percentile of the worst level's error is 0.01-0.05
    at 20 000 windows (0.09-0.21 at 3000); the test allows 0.1, and 0.02 on the mean.
    EM left at its start gives errors above 0.2."""
    sent, T = windows(20_000)
    post = period_posteriors(T, np.exp(MU) * 1.08, 3)
    err = np.abs(post - true_posterior(T)).max(axis=1)
    assert np.quantile(err, 0.99) < 0.1 and err.mean() < 0.02


def test_the_preamble_gives_median_and_mad():
    sent, T = windows(60, seed=1)
    mu, sigma = learn_levels(np.log(T), sent, 3)
    for d in range(3):
        v = np.log(T[sent == d])
        assert mu[d] == pytest.approx(np.median(v))
        assert sigma[d] == pytest.approx(1.4826 * np.median(np.abs(v - np.median(v))))
    assert learn_levels(np.log(T[:4]), sent[:4], 3) is None  # too few windows per level


def test_flagged_windows_are_right_at_least_one_time_in_m():
    """The bound of the module docstring: MAP decisions, any flag rule on the
    observations, calibrated posterior: P(right | flagged) >= 1/M. Here 1/3 less three
    binomial deviations, with the posterior < 0.7 rule; and the flagged windows' accuracy
    equals their mean posterior (calibration) within three deviations."""
    sent, T = windows(20_000, seed=2)
    post = period_posteriors(T, np.exp(MU), 3)
    decided = post.argmax(axis=1)
    conf = posterior_confidence(post, decided)
    flagged = conf < 0.7
    n = int(flagged.sum())
    right = float(np.mean(decided[flagged] == sent[flagged]))
    dev = 3 * np.sqrt(0.25 / n)
    assert n > 300 and right >= 1 / 3 - dev
    assert right == pytest.approx(float(conf[flagged].mean()), abs=dev)


def test_posterior_flags_leave_event_decoders_to_their_own_confidence():
    sent, T = windows(30, seed=3)
    decided = sent.copy()
    decided[0] = -1
    dec = DecodedSymbols(decided, np.full(30, np.nan), T, np.exp(MU), np.ones(30))
    events = posterior_flags(dec, np.r_[0.0, np.ones(29)], 0.2, 3, from_events=True)
    assert events.tolist() == [True] + [False] * 29
    # a window decoded as the wrong level, far from it, is flagged for a period decoder
    wrong = decided.copy()
    wrong[1] = (sent[1] + 1) % 3
    dec = DecodedSymbols(wrong, np.full(30, np.nan), T, np.exp(MU), np.ones(30))
    flags = posterior_flags(dec, np.ones(30), 0.2, 3, from_events=False)
    assert flags[0] and flags[1]


def test_cli_refuses_an_unknown_flag_rule():
    from hgchan.cli import app

    res = CliRunner().invoke(app, ["compare-receivers", "--flags", "x", "-n", "5"])
    assert res.exit_code == 2 and len(res.output.strip().splitlines()) == 1


def test_a_level_without_periods_keeps_the_others_in_place():
    """Only levels 1 and 2 carry a period (level 0's windows are all erased, as at short
    dtau): a free mixture pulls level 0's component onto level 1's windows (EM did, here:
    the identity check catches it and falls back to the shifted reference with one pooled
    spread). The posterior then names the sent level about as often as the closed-form
    MAP between the two levels present (within 0.02: the pooled spread moves their
    boundary a little), and puts almost no window on level 0."""
    rng = np.random.default_rng(4)
    sent = rng.integers(1, 3, 2000)
    T = np.exp(MU[sent] + SIGMA[sent] * rng.standard_normal(sent.size))
    post = period_posteriors(T, np.exp(MU) * 1.05, 3)
    two = true_posterior(T)[:, 1:].argmax(axis=1) + 1
    assert np.mean(post.argmax(axis=1) == sent) >= np.mean(two == sent) - 0.02
    assert np.mean(post.argmax(axis=1) == 0) < 0.01
