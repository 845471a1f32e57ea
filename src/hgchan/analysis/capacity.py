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

Soft-output capacity
--------------------
The confusion matrix of an error-free cell is the identity, so its capacity is
:math:`\log_2 M` by construction. :func:`soft_capacity` uses the channel's continuous
output instead: the measured window period :math:`T_k` given the sent level (the strain
estimate :math:`\hat E_k` of the ``formula`` decoders is a monotone function of it, so it
carries the same information). :math:`\log T_k` is quantised into ``bins`` cells of equal
width between its pooled 0.5th and 99.5th percentiles (the outermost cells take what lies
beyond; one more cell holds the windows without a period), and Blahut-Arimoto runs on that
transition matrix: a lower bound on the memoryless channel's capacity that grows to it as
the cells get finer (data processing; equal widths, unlike equal counts, never put a cell
across the gap between two well-separated levels), biased upwards by finite samples by
about :math:`(M-1)(B_{\mathrm{occ}}-1)/(2N\ln 2)` bits for :math:`B_{\mathrm{occ}}`
occupied cells (reported as ``bias``). The uncertainty is the standard
deviation over bootstrap resamples of the windows. It is the capacity of the channel from
one level to one window's period: a sequence decoder that models the previous symbol
(``viterbi``) can exceed what it implies for a memoryless decoder, never the reverse.

.. [1] R. Blahut, "Computation of channel capacity and rate-distortion functions",
   IEEE Trans. Inf. Theory 18 (1972) 460-473.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from hgchan.errors import InputError

__all__ = ["Capacity", "SoftCapacity", "blahut_arimoto", "mutual_information",
           "soft_capacity", "transition_matrix"]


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


@dataclass(frozen=True)
class SoftCapacity:
    """Capacity from the soft output (module docstring), in bits per symbol.

    Attributes:
        capacity: Blahut-Arimoto capacity of the quantised channel.
        mutual_information: the same with uniform inputs (what the link sends).
        std: standard deviation of ``capacity`` over bootstrap resamples.
        bias: the plug-in estimate's expected upward bias, (M-1)(B_occ-1)/(2 N ln 2)
            with B_occ the occupied cells.
        bins: quantisation cells of the finite outputs (one more holds the erasures).
        symbols: windows used.
    """

    capacity: float
    mutual_information: float
    std: float
    bias: float
    bins: int
    symbols: int

    def to_record(self) -> dict[str, Any]:
        return {"capacity": self.capacity, "mutual_information": self.mutual_information,
                "std": self.std, "bias": self.bias, "bins": self.bins,
                "symbols": self.symbols}


def _soft_counts(cells: np.ndarray, sent: np.ndarray, radix: int, n_cells: int
                 ) -> np.ndarray:
    counts = np.zeros((radix, n_cells))
    np.add.at(counts, (sent, cells), 1.0)
    return counts


def soft_capacity(output: Any, sent: Any, radix: int, *, bins: int | None = None,
                  log: bool = True, bootstrap: int = 50, seed: int = 0) -> SoftCapacity:
    r"""Capacity of the channel from sent level ``sent[k]`` to continuous ``output[k]``
    (a window period; ``nan``: nothing measured), module docstring. ``bins`` defaults to
    :math:`\sqrt N` cells, between 8 and 64; ``log`` quantises :math:`\log` output."""
    x = np.asarray(output, dtype=float)
    sent = np.asarray(sent, dtype=int)
    if x.ndim != 1 or sent.shape != x.shape or x.size == 0:
        raise InputError("output", x.shape, "must be one value per sent symbol")
    if np.any((sent < 0) | (sent >= radix)):
        raise InputError("sent", sent.tolist()[:10], f"must lie in [0, {radix})")
    n = x.size
    B = int(np.clip(int(np.sqrt(n)), 8, 64)) if bins is None else int(bins)
    if B < 1:
        raise InputError("bins", bins, "must be a positive integer")
    ok = np.isfinite(x) & ((x > 0) if log else True)
    v = np.log(x[ok]) if log else x[ok]
    cells = np.full(n, B, dtype=int)  # the last cell: no output
    if v.size:
        lo, hi = np.percentile(v, [0.5, 99.5])
        inner = np.linspace(lo, hi, B + 1)[1:-1] if hi > lo else np.empty(0)
        cells[ok] = np.searchsorted(inner, v, side="right")

    def estimate(idx: np.ndarray) -> tuple[float, float]:
        W = transition_matrix(_soft_counts(cells[idx], sent[idx], radix, B + 1))
        mi = mutual_information(W) if W.shape[0] == radix else float("nan")
        return blahut_arimoto(W, tol=1e-7).capacity, mi

    cap, mi = estimate(np.arange(n))
    rng = np.random.default_rng(seed)
    boot = [estimate(rng.integers(0, n, n))[0] for _ in range(int(bootstrap))]
    std = float(np.std(boot, ddof=1)) if len(boot) > 1 else float("nan")
    occupied = int(np.unique(cells).size)
    bias = (radix - 1) * max(occupied - 1, 0) / (2.0 * n * np.log(2.0))
    return SoftCapacity(float(cap), float(mi), std, float(bias), B, n)
