r"""Mutual information and capacity of a discrete memoryless channel.

The measured confusion matrix of a sweep cell (counts, sent value x decoded value, erasures
as one more output) estimates the channel's transition matrix
:math:`W(y|x)` by normalising each row (:func:`transition_matrix`). Then

- :func:`mutual_information` gives :math:`I(X;Y) = \sum_{x,y} p(x) W(y|x)
  \log_2 \frac{W(y|x)}{\sum_{x'} p(x') W(y|x')}` for an input distribution :math:`p` (the
  uniform one by default: what a sweep sends);
- :func:`blahut_arimoto` gives the capacity :math:`C = \max_p I(X;Y)` and the maximising
  :math:`p` by the Blahut-Arimoto iteration [1]_, stopped when the upper and lower bounds
  :math:`\max_x D_x` and :math:`\sum_x p(x) D_x` (with :math:`D_x = D(W(\cdot|x) \| q)`,
  :math:`q = pW`) agree to ``tol`` bits.

Both are plug-in estimates: with few symbols per cell they are biased (a noiseless-looking
channel from 50 symbols may still err), so read them with the SER interval beside them.

.. [1] R. Blahut, "Computation of channel capacity and rate-distortion functions",
   IEEE Trans. Inf. Theory 18 (1972) 460-473.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from hgchan.errors import InputError

__all__ = ["Capacity", "blahut_arimoto", "mutual_information", "transition_matrix"]


@dataclass(frozen=True)
class Capacity:
    """Capacity in bits per channel use, the maximising input distribution and the gap
    between the iteration's upper and lower bounds when it stopped."""

    capacity: float
    input_distribution: np.ndarray
    iterations: int
    gap: float


def transition_matrix(counts: Any) -> np.ndarray:
    """Row-normalised counts; rows without any count (values never sent) are dropped."""
    c = np.asarray(counts, dtype=float)
    if c.ndim != 2 or np.any(c < 0) or not np.all(np.isfinite(c)):
        raise InputError("counts", np.asarray(counts).tolist(),
                         "must be a 2-D array of non-negative counts")
    totals = c.sum(axis=1)
    keep = totals > 0
    if not np.any(keep):
        raise InputError("counts", c.tolist(), "has no counts")
    return c[keep] / totals[keep, None]


def _check_channel(W: Any) -> np.ndarray:
    W = np.asarray(W, dtype=float)
    if W.ndim != 2 or W.shape[0] == 0 or W.shape[1] == 0:
        raise InputError("W", W.tolist(), "must be a non-empty 2-D array")
    if np.any(W < 0) or not np.allclose(W.sum(axis=1), 1.0, atol=1e-9):
        raise InputError("W", W.tolist(), "rows must be probability distributions")
    return W


def _divergences(W: np.ndarray, q: np.ndarray) -> np.ndarray:
    """:math:`D(W(\\cdot|x) \\| q)` in bits for each input ``x`` (0 log 0 = 0)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        terms = np.where(W > 0, W * (np.log2(W) - np.log2(np.where(q > 0, q, 1.0))), 0.0)
    return terms.sum(axis=1)


def mutual_information(W: Any, p: Any = None) -> float:
    """:math:`I(X;Y)` in bits of channel ``W`` (rows: inputs) with input distribution ``p``
    (default uniform)."""
    W = _check_channel(W)
    n = W.shape[0]
    p = np.full(n, 1.0 / n) if p is None else np.asarray(p, dtype=float)
    if p.shape != (n,) or np.any(p < 0) or not np.isclose(p.sum(), 1.0):
        raise InputError("p", np.asarray(p).tolist(),
                         f"must be a probability distribution over the {n} inputs")
    return float(max(0.0, p @ _divergences(W, p @ W)))


def blahut_arimoto(W: Any, *, tol: float = 1e-9, max_iter: int = 10_000) -> Capacity:
    """Capacity of the discrete memoryless channel ``W`` (rows: inputs, sum to 1)."""
    W = _check_channel(W)
    n = W.shape[0]
    p = np.full(n, 1.0 / n)
    gap = np.inf
    it = 0
    for it in range(1, max_iter + 1):
        D = _divergences(W, p @ W)
        lower = float(p @ D)
        upper = float(D.max())
        gap = upper - lower
        if gap < tol:
            break
        p = p * np.exp2(D)
        p /= p.sum()
    D = _divergences(W, p @ W)
    return Capacity(float(max(0.0, p @ D)), p, it, float(gap))
