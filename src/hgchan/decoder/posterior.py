r"""A posterior confidence from the per-level distributions of the window period.

The decoders' own confidences are margins: the geometric margin of the strain estimate
(``formula``, ``calibrated``) or the posterior margin of a sequence model (``template``,
``viterbi``). This module gives every decoder the same calibrated-by-construction
alternative: the posterior probability of the decided level given the window's period,

.. math::

    P(d \mid T_k) = \frac{w_d\, N(\log T_k;\ \mu_d, \sigma_d^2)}
                         {\sum_{d'} w_{d'}\, N(\log T_k;\ \mu_{d'}, \sigma_{d'}^2)},

with the per-level means, spreads and weights learned without the sent message:

- from the **preamble** (known symbols) when it has at least ``MIN_PER_LEVEL`` windows
  with a period at every level: median and 1.4826 MAD of :math:`\log T` per level
  (robust: a straddling window does not inflate them), equal weights;
- else from the **message windows themselves** by EM on a Gaussian mixture in
  :math:`\log T` with one component per level, started at the decoder's reference
  periods (:attr:`DecodedSymbols.reference_periods`) shifted together by the windows'
  median offset from their nearest one (:func:`shifted_start`: the strong-coupling
  formula is biased by a common factor), until the log-likelihood settles (``EM_TOL``, at most ``EM_ITERATIONS``).
  A fit whose components leave their levels or lose their weight (a level whose windows carry no
  period) falls back to the shifted reference means with one pooled robust spread.

Spreads are floored at ``SIGMA_FLOOR`` (0.2 % in T: below the resolution of a window
period measured from camera frames). A window without a period has posterior 0.

**What a posterior can and cannot do.** For any flag rule that looks only at the
observations, and a decision that takes the most probable level, the share of flagged
windows that are right is the mean posterior of the decided level over them, at least
:math:`1/M` if the posterior is calibrated. Only erasures (which are always wrong) bring
the share below that. So "no more than 10 % of flagged windows right" cannot be met by a
calibrated flag on a channel whose errors are substitutions (M = 3: at least a third), and
a decoder that meets it does so by being over-confident somewhere else.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["POSTERIOR_BELOW", "fit_mixture", "learn_levels", "period_posteriors",
           "posterior_confidence", "posterior_flags"]

#: windows with a period per level the preamble must have to learn from it
MIN_PER_LEVEL = 3
EM_ITERATIONS = 1000
#: EM stops when the mean log-likelihood per window changes less than this
EM_TOL = 1e-10
SIGMA_FLOOR = 2e-3


def learn_levels(log_t: Any, labels: Any, radix: int) -> tuple[np.ndarray, np.ndarray] | None:
    """Per-level median and robust spread of ``log_t`` over windows of known ``labels``
    (the preamble); ``None`` where a level has fewer than :data:`MIN_PER_LEVEL`."""
    x = np.asarray(log_t, dtype=float)
    lab = np.asarray(labels, dtype=int)
    mu, sigma = np.empty(radix), np.empty(radix)
    for d in range(radix):
        v = x[(lab == d) & np.isfinite(x)]
        if v.size < MIN_PER_LEVEL:
            return None
        mu[d] = np.median(v)
        sigma[d] = max(1.4826 * np.median(np.abs(v - mu[d])), SIGMA_FLOOR)
    return mu, sigma


def _log_density(x: np.ndarray, mu: np.ndarray, sigma: np.ndarray, w: np.ndarray
                 ) -> np.ndarray:
    z = (x[:, None] - mu[None, :]) / sigma[None, :]
    return np.log(w)[None, :] - np.log(sigma)[None, :] - 0.5 * z * z


def _normalise(logp: np.ndarray) -> np.ndarray:
    logp = logp - logp.max(axis=1, keepdims=True)
    p = np.exp(logp)
    return p / p.sum(axis=1, keepdims=True)


def fit_mixture(log_t: Any, start: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """EM for a Gaussian mixture in ``log_t`` (finite values) with one component per
    entry of ``start`` (the starting means); means, spreads and weights."""
    x = np.asarray(log_t, dtype=float)
    x = x[np.isfinite(x)]
    mu = np.asarray(start, dtype=float).copy()
    M = mu.size
    gaps = np.diff(np.sort(mu))
    sigma = np.full(M, max(float(np.min(gaps)) / 4 if gaps.size else 0.05, SIGMA_FLOOR))
    w = np.full(M, 1.0 / M)
    if x.size < 2 * M:
        return mu, sigma, w
    last = -np.inf
    for _ in range(EM_ITERATIONS):
        logp = _log_density(x, mu, sigma, w)
        top = logp.max(axis=1, keepdims=True)
        ll = float(np.mean(top[:, 0] + np.log(np.exp(logp - top).sum(axis=1))))
        if ll - last < EM_TOL:
            break
        last = ll
        r = _normalise(logp)
        nk = r.sum(axis=0) + 1e-12
        mu = (r * x[:, None]).sum(axis=0) / nk
        sigma = np.sqrt((r * (x[:, None] - mu[None, :]) ** 2).sum(axis=0) / nk)
        sigma = np.maximum(sigma, SIGMA_FLOOR)
        w = np.maximum(nk / x.size, 1e-6)
        w /= w.sum()
    return mu, sigma, w


#: the smallest weight a fitted component may keep (below: the fit lost a level)
MIN_WEIGHT = 0.02


def shifted_start(x: Any, start: Any, rounds: int = 5) -> np.ndarray:
    """The start means moved together by the windows' median offset from their nearest
    one, ``rounds`` times (a common bias of the reference periods, e.g. the
    strong-coupling formula's 4-8 %, smaller than half a gap, is taken out; a level
    without windows does not move the others)."""
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    mu = np.asarray(start, dtype=float).copy()
    for _ in range(rounds if x.size else 0):
        near = np.argmin(np.abs(x[:, None] - mu[None, :]), axis=1)
        mu = mu + float(np.median(x - mu[near]))
    return mu


def _kept_identity(mu: np.ndarray, w: np.ndarray, start: Any) -> bool:
    """Whether the EM components still stand for the levels they started at: each mean
    within half the smallest gap of its start, and every one with a weight of at least
    :data:`MIN_WEIGHT` (a level whose windows carry no period lets its component wander
    off to another's)."""
    start = np.asarray(start, dtype=float)
    half = 0.5 * float(np.min(np.diff(np.sort(start)))) if start.size > 1 else np.inf
    return bool(np.all(np.abs(mu - start) < half) and np.all(w >= MIN_WEIGHT))


def _nearest_level_fit(x: np.ndarray, start: Any) -> tuple[np.ndarray, np.ndarray,
                                                           np.ndarray]:
    """The fallback of a fit that lost its levels: the start means, one pooled robust
    spread of the windows about their nearest mean, the windows' shares."""
    x = x[np.isfinite(x)]
    mu = np.asarray(start, dtype=float)
    M = mu.size
    if x.size == 0:
        return mu, np.full(M, 0.05), np.full(M, 1.0 / M)
    near = np.argmin(np.abs(x[:, None] - mu[None, :]), axis=1)
    resid = x - mu[near]
    sigma = max(1.4826 * float(np.median(np.abs(resid - np.median(resid)))), SIGMA_FLOOR)
    w = np.maximum(np.bincount(near, minlength=M) / x.size, MIN_WEIGHT)
    return mu, np.full(M, sigma), w / w.sum()


def period_posteriors(periods: Any, reference: Any, radix: int, *,
                      preamble_periods: Any = (), preamble_symbols: Any = ()
                      ) -> np.ndarray:
    """``(n, radix)`` posteriors of the levels per message window (module docstring);
    rows of a window without a period are 0."""
    T = np.asarray(periods, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        x = np.where(T > 0, np.log(T), np.nan)
        pre = np.log(np.asarray(preamble_periods, dtype=float))
    learned = (learn_levels(pre, preamble_symbols, radix) if len(preamble_symbols)
               else None)
    if learned is not None:
        mu, sigma = learned
        w = np.full(radix, 1.0 / radix)
    else:
        ref = np.asarray(reference, dtype=float)
        with np.errstate(divide="ignore", invalid="ignore"):
            start = np.log(ref) if ref.size == radix and np.all(ref > 0) else None
        if start is None or not np.all(np.isfinite(start)):
            finite = x[np.isfinite(x)]
            start = (np.quantile(finite, (np.arange(radix) + 0.5) / radix) if finite.size
                     else np.zeros(radix))
        start = shifted_start(x, start)
        mu, sigma, w = fit_mixture(x, start)
        if not _kept_identity(mu, w, start):
            mu, sigma, w = _nearest_level_fit(x, start)
    out = np.zeros((T.size, radix))
    ok = np.isfinite(x)
    if ok.any():
        out[ok] = _normalise(_log_density(x[ok], mu, sigma, w))
    return out


def posterior_confidence(posteriors: Any, decided: Any) -> np.ndarray:
    """The posterior of the decided level per window (0 for an erasure)."""
    p = np.asarray(posteriors, dtype=float)
    d = np.asarray(decided, dtype=int)
    out = np.zeros(d.size)
    ok = d >= 0
    out[ok] = p[np.flatnonzero(ok), d[ok]]
    return out


#: a window is flagged when the posterior of its decided level is below this: the
#: decision is then more likely wrong than right (if the posterior is calibrated)
POSTERIOR_BELOW = 0.5


def posterior_flags(decoded: Any, confidence: Any, uncertain_below: float, radix: int, *,
                    from_events: bool, preamble_periods: Any = (),
                    preamble_symbols: Any = ()) -> np.ndarray:
    """Flags of the message windows under the posterior rule (module docstring): an
    erasure, a decoder confidence below ``uncertain_below``, or, for a decoder that
    decides from the window period (not ``from_events``), a posterior of the decided
    level below :data:`POSTERIOR_BELOW`. The receiver's window status is not used: the
    posterior judges the period itself."""
    symbols = np.asarray(decoded.symbols, dtype=int)
    flagged = (symbols < 0) | ~(np.asarray(confidence, dtype=float) >= uncertain_below)
    if not from_events:
        post = period_posteriors(decoded.periods, decoded.reference_periods, radix,
                                 preamble_periods=preamble_periods,
                                 preamble_symbols=preamble_symbols)
        flagged |= posterior_confidence(post, symbols) < POSTERIOR_BELOW
    return flagged
