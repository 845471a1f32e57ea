r"""Error statistics of a symbol channel: counts, rates and their confidence intervals.

A sweep cell sends many random symbols and tallies what came back in a
:class:`SymbolTally`: the confusion matrix (sent value x decoded value, with one extra column
for erasures, the windows without a period), the bit errors under the protocol's bit labels
and the strain-estimate errors :math:`|\hat E - E|`. Rates come with a binomial confidence
interval for the error probability :math:`p` from :math:`k` errors in :math:`n` trials:

- **Wilson** (score interval): the roots in :math:`p` of
  :math:`(\hat p - p)^2 = z^2 p(1-p)/n`,

  .. math:: \frac{\hat p + z^2/2n \pm z\sqrt{\hat p(1-\hat p)/n + z^2/4n^2}}{1 + z^2/n};

- **Clopper-Pearson** (exact, conservative): :math:`[B^{-1}(\alpha/2; k, n-k+1),
  B^{-1}(1-\alpha/2; k+1, n-k)]` with :math:`B^{-1}` the beta quantile, and the ends at 0 and
  1 for :math:`k = 0` and :math:`k = n`. For :math:`k = 0` the upper end is
  :math:`1 - (\alpha/2)^{1/n}`.

Erasures count as symbol errors. For the bit error rate every symbol carries
:math:`\lceil \log_2 M \rceil` bits (:func:`bit_labels`); an erased symbol counts all of its
bits as wrong (conservative).

The stopping rule (:class:`StoppingRule`) is checked after each message: stop once
``target_errors`` symbol errors are seen or ``max_symbols`` symbols sent. Stopping on an error
count makes the point estimate slightly biased upward at small :math:`n` (negligible for a
target of ~100 errors); the interval is reported as if :math:`n` were fixed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from hgchan.errors import InputError, checked
from hgchan.numeric import bit_labels  # noqa: F401 - re-exported; its home is numeric
from hgchan.numeric import finite_or_none

__all__ = ["CI_METHODS", "MAX_CELL_SYMBOLS", "Interval", "StoppingRule", "SymbolTally", "binomial_interval",
           "bit_labels", "clopper_pearson_interval", "wilson_interval"]

CI_METHODS = ("wilson", "clopper-pearson")
CIMethod = Literal["wilson", "clopper-pearson"]


@dataclass(frozen=True)
class Interval:
    """A point estimate and its two-sided confidence interval."""

    estimate: float
    low: float
    high: float
    confidence: float
    method: str


def _check_counts(k: int, n: int, confidence: float) -> None:
    if isinstance(n, bool) or int(n) != n or n < 0:
        raise InputError("n", n, "must be a non-negative integer")
    if isinstance(k, bool) or int(k) != k or not 0 <= k <= n:
        raise InputError("k", k, f"must be an integer in [0, n = {n}]")
    if not 0 < confidence < 1:
        raise InputError("confidence", confidence, "must lie in (0, 1)")


def _z(confidence: float) -> float:
    from scipy.stats import norm

    return float(norm.ppf(0.5 + confidence / 2))


def wilson_interval(k: int, n: int, confidence: float = 0.95) -> Interval:
    """Wilson score interval of a binomial proportion ``k/n`` (module docstring).

    ``n = 0`` gives the uninformative ``[0, 1]`` with a ``nan`` estimate.
    """
    _check_counts(k, n, confidence)
    if n == 0:
        return Interval(math.nan, 0.0, 1.0, confidence, "wilson")
    z = _z(confidence)
    p = k / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    low = 0.0 if k == 0 else max(0.0, centre - half)
    high = 1.0 if k == n else min(1.0, centre + half)
    return Interval(p, low, high, confidence, "wilson")


def clopper_pearson_interval(k: int, n: int, confidence: float = 0.95) -> Interval:
    """Clopper-Pearson ("exact") interval of a binomial proportion ``k/n``."""
    from scipy.stats import beta

    _check_counts(k, n, confidence)
    if n == 0:
        return Interval(math.nan, 0.0, 1.0, confidence, "clopper-pearson")
    alpha = 1 - confidence
    low = 0.0 if k == 0 else float(beta.ppf(alpha / 2, k, n - k + 1))
    high = 1.0 if k == n else float(beta.ppf(1 - alpha / 2, k + 1, n - k))
    return Interval(k / n, low, high, confidence, "clopper-pearson")


def binomial_interval(k: int, n: int, method: str = "wilson",
                      confidence: float = 0.95) -> Interval:
    """The interval of ``method`` (``"wilson"`` or ``"clopper-pearson"``)."""
    if method == "wilson":
        return wilson_interval(k, n, confidence)
    if method == "clopper-pearson":
        return clopper_pearson_interval(k, n, confidence)
    raise InputError("ci", method, f"unknown interval; known: {', '.join(CI_METHODS)}")


#: the most symbols one sweep cell sends (``max_symbols``, ``hgchan sweep -n``): 10**8
#: symbols are 11 CPU hours on the batch path at its best measured 2 490 symbols per CPU
#: second (rtol 1e-5, quiet machine, docs/performance.md; 2.6 h at the margin tolerance's
#: 10 885/s), and more on the per-message path, so a cell that never sees an error still
#: ends within a night on two cores. The cap was 2**62 (the int64 counts' room), which let
#: an error-free cell run for millennia.
MAX_CELL_SYMBOLS = 10**8


@dataclass(frozen=True)
class StoppingRule:
    """Stop a cell at ``target_errors`` symbol errors or ``max_symbols`` symbols sent;
    each at most :data:`MAX_CELL_SYMBOLS` (errors are at most the symbols sent, so a larger
    target could never be reached before the symbol budget)."""

    target_errors: int = 100
    max_symbols: int = 200

    def __post_init__(self) -> None:
        for name in ("target_errors", "max_symbols"):
            checked(name, getattr(self, name), low=1, high=MAX_CELL_SYMBOLS, integer=True,
                    why=f"at most {MAX_CELL_SYMBOLS:.0e} symbols (about 11 CPU hours on "
                    "the batch path) per cell")

    def done(self, symbols: int, errors: int) -> bool:
        return errors >= self.target_errors or symbols >= self.max_symbols

    def next_batch(self, symbols: int, batch: int) -> int:
        """Symbols in the next message: ``batch``, or what is left of ``max_symbols``."""
        return max(0, min(batch, self.max_symbols - symbols))


@dataclass
class SymbolTally:
    """Running counts of one cell (or one protocol run).

    Attributes:
        confusion: ``(M, M + 1)`` counts, row = sent value, column = decoded value, the last
            column erasures.
        bit_errors: wrong bits under :attr:`labels` (an erasure: all its bits).
        strain_n, strain_sum, strain_sumsq: count, sum and sum of squares of
            :math:`|\\hat E - E|` over windows with a finite estimate.
        period_n, period_sum: count and sum of the finite measured window periods.
    """

    radix: int
    labels: np.ndarray | None = None
    confusion: np.ndarray = field(init=False)
    bit_errors: int = 0
    strain_n: int = 0
    strain_sum: float = 0.0
    strain_sumsq: float = 0.0
    period_n: int = 0
    period_sum: float = 0.0
    messages: int = 0

    def __post_init__(self) -> None:
        self.confusion = np.zeros((self.radix, self.radix + 1), dtype=np.int64)
        if self.labels is None:
            self.labels = bit_labels(self.radix)

    @property
    def bits_per_symbol(self) -> int:
        return int(self.labels.shape[1])

    def add(self, sent: Any, decoded: Any, strain_sent: Any = None,
            strain_estimate: Any = None, periods: Any = None) -> None:
        """Tally one message: sent and decoded symbols (``-1`` = erasure), optionally the
        strain levels sent, the strain estimates and the measured periods."""
        sent = np.asarray(sent, dtype=int).reshape(-1)
        decoded = np.asarray(decoded, dtype=int).reshape(-1)
        if sent.shape != decoded.shape:
            raise InputError("decoded", decoded.size,
                             f"must hold one symbol per sent symbol ({sent.size})")
        column = np.where(decoded < 0, self.radix, decoded)
        np.add.at(self.confusion, (sent, column), 1)
        erased = decoded < 0
        wrong = (self.labels[sent] != self.labels[np.where(erased, 0, decoded)]).sum(axis=1)
        wrong[erased] = self.bits_per_symbol
        self.bit_errors += int(wrong.sum())
        if strain_sent is not None and strain_estimate is not None:
            diff = np.abs(np.asarray(strain_estimate, float) - np.asarray(strain_sent, float))
            diff = diff[np.isfinite(diff)]
            self.strain_n += int(diff.size)
            self.strain_sum += float(diff.sum())
            self.strain_sumsq += float(np.square(diff).sum())
        if periods is not None:
            p = np.asarray(periods, float)
            p = p[np.isfinite(p)]
            self.period_n += int(p.size)
            self.period_sum += float(p.sum())
        self.messages += 1

    #: the additive fields of a tally besides the confusion matrix (:meth:`partial`)
    SUMS = ("bit_errors", "strain_n", "strain_sum", "strain_sumsq", "period_n",
            "period_sum", "messages")

    def partial(self) -> dict[str, Any]:
        """The raw sums of this tally as plain numbers: adding the partials of several
        tallies (:meth:`add_partial`, in a fixed order) gives the tally of all of them,
        where :meth:`to_record`'s means could not be combined exactly."""
        return {"confusion": self.confusion.tolist(),
                **{k: getattr(self, k) for k in self.SUMS}}

    def add_partial(self, partial: dict[str, Any]) -> None:
        """Add a :meth:`partial` of another tally with the same radix and labels.

        >>> a, b = SymbolTally(2), SymbolTally(2)
        >>> a.add([0, 1], [0, -1]); b.add([1], [0])
        >>> a.add_partial(b.partial()); (a.symbols, a.errors, a.bit_errors, a.messages)
        (3, 2, 2, 2)
        """
        confusion = np.asarray(partial["confusion"], dtype=np.int64)
        if confusion.shape != self.confusion.shape:
            raise InputError("confusion", list(confusion.shape),
                             f"must have the shape {list(self.confusion.shape)}")
        self.confusion += confusion
        for k in self.SUMS:
            setattr(self, k, getattr(self, k) + partial[k])

    # --- derived numbers ----------------------------------------------------------------

    @property
    def symbols(self) -> int:
        return int(self.confusion.sum())

    @property
    def erasures(self) -> int:
        return int(self.confusion[:, -1].sum())

    @property
    def errors(self) -> int:
        """Symbol errors, erasures included."""
        return self.symbols - int(np.trace(self.confusion[:, :self.radix]))

    @property
    def bits(self) -> int:
        return self.symbols * self.bits_per_symbol

    def ser(self, method: str = "wilson", confidence: float = 0.95) -> Interval:
        return binomial_interval(self.errors, self.symbols, method, confidence)

    def ber(self, method: str = "wilson", confidence: float = 0.95) -> Interval:
        """Bit error rate; the interval treats bits as independent (they are not quite:
        the bits of one symbol err together), so read it as indicative."""
        return binomial_interval(self.bit_errors, self.bits, method, confidence)

    @property
    def strain_error_mean(self) -> float:
        return self.strain_sum / self.strain_n if self.strain_n else math.nan

    @property
    def strain_error_std(self) -> float:
        if not self.strain_n:
            return math.nan
        mean = self.strain_error_mean
        return math.sqrt(max(0.0, self.strain_sumsq / self.strain_n - mean * mean))

    @property
    def mean_period(self) -> float:
        return self.period_sum / self.period_n if self.period_n else math.nan

    def to_record(self) -> dict[str, Any]:
        """Plain numbers for the results store (counts only; intervals are recomputed)."""
        return {
            "symbols": self.symbols, "errors": self.errors, "erasures": self.erasures,
            "bit_errors": self.bit_errors, "bits": self.bits, "messages": self.messages,
            "strain_n": self.strain_n,
            "strain_err_mean": finite_or_none(self.strain_error_mean),
            "strain_err_std": finite_or_none(self.strain_error_std),
            "mean_period": finite_or_none(self.mean_period),
            "confusion": self.confusion.tolist(),
        }
