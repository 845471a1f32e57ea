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

__all__ = ["Capacity", "SoftCapacity", "SoftHistogram", "blahut_arimoto",
           "mutual_information", "soft_capacity", "transition_matrix"]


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


def _default_bins(n: int) -> int:
    return int(np.clip(int(np.sqrt(n)), 8, 64))


def _capacity_of_cells(cells: np.ndarray, sent: np.ndarray, radix: int, n_cells: int,
                       bootstrap: int, seed: int) -> tuple[float, float, float, int]:
    """Capacity, uniform-input MI, bootstrap std and occupied cells of the quantised
    channel ``sent[k] -> cells[k]`` (one window each)."""
    n = cells.size

    def estimate(idx: np.ndarray) -> tuple[float, float]:
        W = transition_matrix(_soft_counts(cells[idx], sent[idx], radix, n_cells))
        mi = mutual_information(W) if W.shape[0] == radix else float("nan")
        return blahut_arimoto(W, tol=1e-7).capacity, mi

    cap, mi = estimate(np.arange(n))
    rng = np.random.default_rng(seed)
    boot = [estimate(rng.integers(0, n, n))[0] for _ in range(int(bootstrap))]
    std = float(np.std(boot, ddof=1)) if len(boot) > 1 else float("nan")
    return cap, mi, std, int(np.unique(cells).size)


def _soft_result(cap: float, mi: float, std: float, occupied: int, radix: int, bins: int,
                 n: int) -> SoftCapacity:
    bias = (radix - 1) * max(occupied - 1, 0) / (2.0 * n * np.log(2.0))
    return SoftCapacity(float(cap), float(mi), std, float(bias), bins, n)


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
    B = _default_bins(n) if bins is None else int(bins)
    if B < 1:
        raise InputError("bins", bins, "must be a positive integer")
    ok = np.isfinite(x) & ((x > 0) if log else True)
    v = np.log(x[ok]) if log else x[ok]
    cells = np.full(n, B, dtype=int)  # the last cell: no output
    if v.size:
        lo, hi = np.percentile(v, [0.5, 99.5])
        inner = np.linspace(lo, hi, B + 1)[1:-1] if hi > lo else np.empty(0)
        cells[ok] = np.searchsorted(inner, v, side="right")
    return _soft_result(*_capacity_of_cells(cells, sent, radix, B + 1, bootstrap, seed),
                        radix, B, n)


@dataclass
class SoftHistogram:
    r"""Counts of the window period per sent level on fixed cells, so that the counts of
    several messages, chunks or processes add up exactly (what a sweep cell stores).

    ``counts[x]`` has ``cells + 3`` entries: below ``lo``, the ``cells`` equal-width
    cells of :math:`\log T` in ``[lo, hi)``, from ``hi`` up, and the windows without a
    period. :meth:`capacity` coarsens the occupied part to the cells
    :func:`soft_capacity` would use (:math:`\sqrt N`, 8 to 64, between the pooled
    0.5th and 99.5th percentiles, to the resolution of the fine cells), so the two
    estimates agree up to that resolution.
    """

    lo: float
    hi: float
    counts: np.ndarray

    #: fine cells of a new histogram
    CELLS = 400

    @classmethod
    def around(cls, periods: Any, radix: int, cells: int = CELLS) -> SoftHistogram:
        """An empty histogram over log T within a factor e**0.5 of the expected
        ``periods`` of the levels (finite, positive ones; 1 to 1000 tau without any)."""
        T = np.asarray(periods, dtype=float)
        T = T[np.isfinite(T) & (T > 0)]
        lo, hi = ((float(np.log(T.min())) - 0.5, float(np.log(T.max())) + 0.5) if T.size
                  else (0.0, float(np.log(1000.0))))
        return cls(lo, hi, np.zeros((int(radix), int(cells) + 3), dtype=np.int64))

    @property
    def cells(self) -> int:
        return int(self.counts.shape[1]) - 3

    @property
    def symbols(self) -> int:
        return int(self.counts.sum())

    def add(self, sent: Any, periods: Any) -> None:
        """Count windows: sent level and measured period (``nan``: none)."""
        sent = np.asarray(sent, dtype=int).reshape(-1)
        T = np.asarray(periods, dtype=float).reshape(-1)
        if sent.shape != T.shape:
            raise InputError("periods", T.size, f"must be one per sent symbol ({sent.size})")
        B = self.cells
        col = np.full(T.size, B + 2, dtype=int)
        ok = np.isfinite(T) & (T > 0)
        v = np.log(T[ok])
        col[ok] = np.clip(np.floor((v - self.lo) / (self.hi - self.lo) * B).astype(int) + 1,
                          0, B + 1)
        np.add.at(self.counts, (sent, col), 1)

    def merge(self, other: SoftHistogram) -> None:
        if (other.counts.shape != self.counts.shape or other.lo != self.lo
                or other.hi != self.hi):
            raise InputError("soft", [other.lo, other.hi, list(other.counts.shape)],
                             "must have the same cells as the histogram it is added to")
        self.counts += other.counts

    def to_record(self) -> dict[str, Any]:
        return {"lo": self.lo, "hi": self.hi, "counts": self.counts.tolist()}

    @classmethod
    def from_record(cls, record: dict[str, Any]) -> SoftHistogram:
        return cls(float(record["lo"]), float(record["hi"]),
                   np.asarray(record["counts"], dtype=np.int64))

    def capacity(self, *, bootstrap: int = 50, seed: int = 0) -> SoftCapacity:
        """The soft capacity of the counted windows (class docstring); bootstrap by
        resampling the windows."""
        radix = self.counts.shape[0]
        n = self.symbols
        if n == 0:
            raise InputError("soft", 0, "has no counted windows")
        B = _default_bins(n)
        fine = self.counts[:, :-1].sum(axis=0)  # finite-period cells, pooled
        finite = int(fine.sum())
        group = np.zeros(self.cells + 3, dtype=int)
        group[-1] = B  # no period
        if finite:
            cum = np.cumsum(fine)
            first = int(np.searchsorted(cum, 0.005 * finite, side="right"))
            last = int(np.searchsorted(cum, 0.995 * finite, side="left"))
            idx = np.arange(self.cells + 2)
            span = max(last - first + 1, 1)
            group[:-1] = np.clip((idx - first) * B // span, 0, B - 1)
        sent, cell = np.nonzero(self.counts)
        reps = self.counts[sent, cell]
        cells = np.repeat(group[cell], reps)
        sent = np.repeat(sent, reps)
        return _soft_result(*_capacity_of_cells(cells, sent, radix, B + 1, bootstrap, seed),
                            radix, B, n)
