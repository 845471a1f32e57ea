r"""The ``template`` decoder: maximum likelihood against templates for the (previous,
current) symbol pair, learned from a known preamble.

A relaxation oscillator carries its phase across a symbol switch, so what a window shows
depends on the symbol sent in it *and* on the one before (inter-symbol interference: the
first interval straddles the switch, the first crossing comes early or late). The decoder
describes window :math:`k` by a feature vector :math:`x_k` (entries ``nan`` where the
receiver measured nothing):

- :math:`\log \hat T_k`, the receiver's period estimate;
- :math:`\log T_{k,\mathrm{first}}`, :math:`\log T_{k,\mathrm{last}}`, the first and the
  last period the receiver measured in the window (the transient and the settled one);
- :math:`(c_{k,0} - t_s)/(t_e - t_s)`, where in the window its first crossing lies;

and learns, for every pair :math:`(a, b)` of previous and current symbol, the template
:math:`\mu_{ab}` (mean feature vector over the preamble windows with that pair) and one
pooled standard deviation :math:`\sigma_j` per feature (floored at 0.01). The preamble is
a de Bruijn sequence of order 2 over the radix (every pair once), sent ``repeats`` times
(:meth:`preamble_symbols`). A pair not in the preamble, or a feature missing in its
template, falls back to the current symbol's mean over all pairs.

*Phase model* (``model="phase"``, the default). A relaxation oscillator's phase advances
at the rate :math:`r_d = 1/T_d` of the level acting on it, and passes one cycle between
consecutive crossings :math:`c_{i-1} < c_i`; with :math:`o_i` the part of the interval in
the slot where it ends (symbol :math:`b`) and :math:`L_i - o_i` the part before it
(attributed to the previous symbol :math:`a`; exact when :math:`\Delta\tau` exceeds every
period, so that no interval spans three slots),

.. math::

    \varepsilon_i(a, b) = o_i\, r_b + (L_i - o_i)\, r_a - 1,\qquad
    \ell_k(a, b) = \sum_{i\ \mathrm{ends\ in}\ k} \frac{\varepsilon_i^2}{2\sigma_\varphi^2}.

The rates :math:`r_d` are learned from the preamble by least squares on the same
equations with the known symbols (:math:`\sum_j o_{ij} r_{s_j} = 1`), and
:math:`\sigma_\varphi` is their rms residual (floored at 0.01). The receiver must report
its crossings (``zero-crossing``, ``crossing-times``; the phase receivers report their cycle
passages); without them, and with ``model="features"``, the feature templates below decide
instead (``model="both"`` adds the two costs).

*Feature templates*: the decision minimises the Gaussian negative log-likelihood over the
features present,

.. math::

    \ell_k(a, b) = \sum_{j:\ x_{kj}\ \mathrm{finite}}
        \frac{(x_{kj} - \mu_{ab,j})^2}{2\sigma_j^2},
    \qquad \hat b_k = \operatorname*{arg\,min}_b \ell_k(\hat b_{k-1}, b),

symbol by symbol, with :math:`\hat b_{-1}` the last preamble symbol (decision feedback).
The ``viterbi`` decoder (:mod:`hgchan.decoder.viterbi`) minimises :math:`\sum_k \ell_k`
over whole sequences instead. A window without any feature is an erasure.

The confidence of a decision is its posterior margin
(:func:`~hgchan.decoder.base.posterior_margin`) under the same likelihood (here
:math:`P(b) \propto e^{-\ell_k(\hat b_{k-1}, b)} \sum_c e^{-\ell_{k+1}(b, c)}`, given
the previous decision and looking one window ahead, :meth:`TemplateDecoder.soft`; for
``viterbi`` the exact symbol posteriors of the whole sequence, by forward-backward) times
the probability that the decided pair fits the window as badly by chance
(:meth:`TemplateDecoder.confidence`), and 0 where the window's period or the next one's
is faster than every level (:meth:`TemplateDecoder.too_fast`). In a window of many
intervals it is at most the margin under the same model with outlying intervals (split
or merged cycles) clipped (:meth:`TemplateDecoder.robust_margin`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from hgchan.decoder.base import ERASURE, DecodedSymbols, Decoder, posterior_margin
from hgchan.errors import InputError

if TYPE_CHECKING:
    from hgchan.protocols import Protocol
    from hgchan.receiver import WindowPeriods
    from hgchan.scenes import Scene

_SIGMA_FLOOR = 0.01
MODELS = ("phase", "features", "both")


def de_bruijn(k: int, n: int = 2) -> list[int]:
    """Shortest sequence over ``0..k-1`` holding every length-``n`` word once (linear:
    the cyclic de Bruijn sequence plus its first ``n - 1`` symbols).

    >>> de_bruijn(2)
    [0, 0, 1, 1, 0]
    >>> len(de_bruijn(3))
    10
    """
    a = [0] * k * n
    seq: list[int] = []

    def db(t: int, p: int) -> None:
        if t > n:
            if n % p == 0:
                seq.extend(a[1:p + 1])
        else:
            a[t] = a[t - p]
            db(t + 1, p)
            for j in range(a[t - p] + 1, k):
                a[t] = j
                db(t + 1, t)

    db(1, 1)
    return seq + seq[:n - 1]


def interval_overlaps(periods: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(end_slot, overlap_end, length)`` of every interval between consecutive events of
    the receiver (``periods.crossings``): the slot it ends in (slot ``j`` runs from window
    ``j``'s start to window ``j + 1``'s), its overlap with that slot, and its length.
    Intervals longer than 2.5 typical ones (gaps in the oscillation) and those ending
    outside every slot are left out. Empty without crossings or windows."""
    windows = getattr(periods, "windows", None)
    c = np.asarray(getattr(periods, "crossings", np.empty(0)), dtype=float)
    if windows is None or len(windows) == 0 or c.size < 2:
        return np.empty(0, dtype=int), np.empty(0), np.empty(0)
    starts = np.array([wp.start for wp in windows], dtype=float)
    last_end = float(windows[-1].end)
    a, b = c[:-1], c[1:]
    length = b - a
    keep = (length <= 2.5 * np.median(length)) & (b >= starts[0]) & (b < last_end)
    a, b, length = a[keep], b[keep], length[keep]
    slot = np.searchsorted(starts, b, side="right") - 1
    overlap = b - np.maximum(a, starts[slot])
    return slot, overlap, length


def window_features(periods: Any) -> np.ndarray:
    """``(n_windows, 4)`` features (module docstring) of a receiver's output; a bare
    object with only ``.periods`` gives the first feature and copies it to the next two."""
    est = np.asarray(periods.periods, dtype=float)
    feats = np.full((est.size, 4), np.nan)
    with np.errstate(divide="ignore", invalid="ignore"):
        feats[:, 0] = np.log(est)
    windows = getattr(periods, "windows", None)
    if windows is None:
        feats[:, 1] = feats[:, 2] = feats[:, 0]
        return feats
    for k, wp in enumerate(windows):
        p = np.asarray(wp.periods, dtype=float)
        p = p[np.isfinite(p) & (p > 0)]
        if p.size:
            feats[k, 1], feats[k, 2] = np.log(p[0]), np.log(p[-1])
        if len(wp.crossings) and wp.end > wp.start:
            feats[k, 3] = (float(wp.crossings[0]) - wp.start) / (wp.end - wp.start)
    return feats


class TemplateDecoder(Decoder):
    """Templates for (previous, current) symbol pairs, decision feedback (module doc).

    Args:
        scene, protocol: see :class:`~hgchan.decoder.base.Decoder`.
        repeats: how many times the de Bruijn preamble is sent (positive integer).
    """

    name = "template"
    needs_preamble = True
    decides_from_events = True

    def __init__(self, scene: Scene, protocol: Protocol, repeats: int = 2,
                 model: str = "phase"):
        super().__init__(scene, protocol)
        if model not in MODELS:
            raise InputError("model", model, f"must be one of {', '.join(MODELS)}")
        self.model = model
        if isinstance(repeats, bool) or not isinstance(repeats, (int, np.integer)) \
                or repeats < 1:
            raise InputError("repeats", repeats, "must be a positive integer")
        self.repeats = int(repeats)

    def preamble_symbols(self) -> list[int]:
        return de_bruijn(len(self.levels)) * self.repeats

    # ------------------------------------------------------------------ learning

    def learn(self, feats: np.ndarray, known: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(mu, sigma)``: templates ``mu[a, b, j]`` and pooled ``sigma[j]`` from the
        preamble's features and symbols."""
        radix, nf = len(self.levels), feats.shape[1]
        mu = np.full((radix, radix, nf), np.nan)
        sums = np.zeros((radix, radix, nf))
        counts = np.zeros((radix, radix, nf))
        for k in range(1, len(known)):
            a, b = known[k - 1], known[k]
            ok = np.isfinite(feats[k])
            sums[a, b, ok] += feats[k, ok]
            counts[a, b, ok] += 1
        with np.errstate(invalid="ignore", divide="ignore"):
            mu = np.where(counts > 0, sums / counts, np.nan)
            current = sums.sum(axis=0) / counts.sum(axis=0)  # (b, j)
        mu = np.where(np.isfinite(mu), mu, current[None, :, :])
        resid = []
        for k in range(1, len(known)):
            resid.append(feats[k] - mu[known[k - 1], known[k]])
        resid = np.array(resid) if resid else np.full((0, nf), np.nan)
        sigma = np.full(nf, _SIGMA_FLOOR)
        for j in range(nf):
            r = resid[:, j][np.isfinite(resid[:, j])] if resid.size else np.empty(0)
            if r.size > 1:
                sigma[j] = max(_SIGMA_FLOOR, float(np.sqrt(np.mean(r ** 2))))
        return mu, sigma

    @staticmethod
    def costs(feats: np.ndarray, mu: np.ndarray, sigma: np.ndarray) -> np.ndarray:
        """``cost[k, a, b]``: negative log-likelihood of window ``k`` for the pair (a, b);
        features missing in the window (or in every template) add nothing."""
        diff = (feats[:, None, None, :] - mu[None, :, :, :]) / sigma
        return np.nansum(0.5 * diff ** 2, axis=-1)

    def learn_rates(self, slot: np.ndarray, overlap: np.ndarray, length: np.ndarray,
                    known: np.ndarray, starts: np.ndarray) -> tuple[np.ndarray, float]:
        """``(rates, sigma_phi)`` by least squares on the preamble's intervals; nan rates
        where the preamble does not determine them."""
        radix = len(self.levels)
        pre = np.flatnonzero((slot >= 1) & (slot < known.size))
        rows = []
        for i in pre:
            row = np.zeros(radix)
            row[known[slot[i]]] += overlap[i]
            row[known[slot[i] - 1]] += length[i] - overlap[i]
            rows.append(row)
        if len(rows) < radix:
            return np.full(radix, np.nan), float("nan")
        A = np.array(rows)
        rates, *_ = np.linalg.lstsq(A, np.ones(len(rows)), rcond=None)
        if np.linalg.matrix_rank(A) < radix or not np.all(rates > 0):
            return np.full(radix, np.nan), float("nan")
        resid = A @ rates - 1.0
        return rates, max(_SIGMA_FLOOR, float(np.sqrt(np.mean(resid ** 2))))

    def phase_costs(self, periods: Any, known: np.ndarray, n_message: int
                    ) -> tuple[np.ndarray, np.ndarray] | None:
        """``(cost[k, a, b], rates)`` of the phase model for the message slots, or ``None``
        where the receiver reports no crossings or the preamble teaches no rates."""
        slot, overlap, length = interval_overlaps(periods)
        if slot.size == 0:
            return None
        starts = np.array([wp.start for wp in periods.windows], dtype=float)
        rates, sigma = self.learn_rates(slot, overlap, length, known, starts)
        if not np.all(np.isfinite(rates)):
            return None
        radix = len(self.levels)
        cost = np.zeros((n_message, radix, radix))
        msg = np.flatnonzero(slot >= known.size)
        k = slot[msg] - known.size
        o, ell = overlap[msg, None, None], length[msg, None, None]
        eps = o * rates[None, None, :] + (ell - o) * rates[None, :, None] - 1.0
        np.add.at(cost, k, 0.5 * (eps / sigma) ** 2)
        self._eps = (k, overlap[msg], length[msg])
        return cost, rates

    #: an interval more than this many robust standard deviations off a pair's phase
    #: model is an outlier for that pair (:meth:`robust_margin`)
    OUTLIER_CLIP = 3.0

    def robust_costs(self, symbols: np.ndarray, last: int, n: int) -> np.ndarray:
        r"""``cost[k, a, b]`` of the phase model with outliers (:meth:`robust_margin`)
        for the ``n`` message windows decided ``symbols``: each interval's
        :math:`\tilde\varepsilon_i(a, b)^2 / 2\sigma_r^2`, clipped at :math:`c^2/2`.

        The rates :math:`\tilde r` are fitted again, by least squares on the message's
        own intervals under their decided pairs, twice: on all, then on those within
        3 robust standard deviations of the first fit (split cycles left out); and
        :math:`\sigma_r = 1.4826\,\mathrm{median}_i |\tilde\varepsilon_i(\hat b_{k_i-1},
        \hat b_{k_i})|` (floored at 0.01). The preamble's rates are biased by its split
        cycles: at dtau 250 and 10 % camera noise (seeds 10-17) the median residual of a
        level's message intervals under them was up to 0.065, against a jitter of
        0.002-0.003, and with the preamble's rates a clip of 3 robust sigma took the
        evidence of clean intervals too (seed 17: 18.7 % of the right windows flagged)."""
        k, o, ell = self._eps
        radix = len(self.levels)
        prev = np.r_[last, symbols[:-1]] if symbols.size else symbols
        ok = np.flatnonzero((symbols[k] >= 0) & (prev[k] >= 0))
        rows = np.zeros((ok.size, radix))
        np.add.at(rows, (np.arange(ok.size), symbols[k[ok]]), o[ok])
        np.add.at(rows, (np.arange(ok.size), prev[k[ok]]), ell[ok] - o[ok])
        rates = self._rates
        keep = np.ones(ok.size, bool)
        for _ in range(2):
            if keep.sum() < radix or np.linalg.matrix_rank(rows[keep]) < radix:
                break
            fit = np.linalg.lstsq(rows[keep], np.ones(int(keep.sum())), rcond=None)[0]
            if not np.all(fit > 0):
                break
            rates = fit
            resid = rows @ rates - 1.0
            scale = max(_SIGMA_FLOOR, 1.4826 * float(np.median(np.abs(resid[keep]))))
            keep = np.abs(resid) <= 3.0 * scale
        own = rows @ rates - 1.0
        sigma_r = max(_SIGMA_FLOOR, 1.4826 * float(np.median(np.abs(own)))) if own.size \
            else _SIGMA_FLOOR
        eps = (o[:, None, None] * rates[None, None, :]
               + (ell - o)[:, None, None] * rates[None, :, None] - 1.0)
        robust = np.zeros((n, radix, radix))
        np.add.at(robust, k, np.minimum(0.5 * (eps / sigma_r) ** 2,
                                        0.5 * self.OUTLIER_CLIP ** 2))
        return robust

    # ------------------------------------------------------------------ decoding

    def _split(self, periods: WindowPeriods, n_preamble: int
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        known = np.asarray(self.preamble_symbols(), dtype=int)
        if n_preamble != known.size:
            raise InputError("decoder", self.name,
                             f"needs its preamble of {known.size} symbols in front of the "
                             f"message (got {n_preamble} preamble windows)")
        feats = window_features(periods)
        mu, sigma = self.learn(feats[:n_preamble], known)
        return feats[n_preamble:], known, mu, sigma

    def total_costs(self, periods: Any, n_preamble: int
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(cost[k, a, b], features, reference periods, known preamble)`` for the
        message windows, by :attr:`model`."""
        feats, known, mu, sigma = self._split(periods, n_preamble)
        counts = np.isfinite(mu[:, :, 0]).sum(axis=0)
        with np.errstate(invalid="ignore", divide="ignore"):
            ref = np.exp(np.nansum(mu[:, :, 0], axis=0) / counts)
        self._eps = None
        phase = None if self.model == "features" else self.phase_costs(
            periods, known, feats.shape[0])
        self._rates = np.full(len(self.levels), np.nan) if phase is None else phase[1]
        if phase is None:
            return self.costs(feats, mu, sigma), feats, ref, known
        cost, rates = phase
        if self.model == "both":
            cost = cost + self.costs(feats, mu, sigma)
        return cost, feats, 1.0 / rates, known

    def cost_terms(self, periods: Any, feats: np.ndarray, n_preamble: int) -> np.ndarray:
        """Squared residuals each message window's cost sums: the intervals ending in it
        (phase model) and its finite features (feature templates), as :attr:`model` and
        the fallback of :meth:`total_costs` use them."""
        n = feats.shape[0]
        n_feats = np.isfinite(feats).sum(axis=1)
        if self.model == "features":
            return n_feats
        slot = interval_overlaps(periods)[0]
        slot = slot[slot >= n_preamble] - n_preamble
        intervals = np.bincount(slot, minlength=n)[:n]
        if slot.size == 0 or not np.all(np.isfinite(self._rates)):
            return n_feats
        return intervals + (n_feats if self.model == "both" else 0)

    @staticmethod
    def informative(cost: np.ndarray) -> np.ndarray:
        """Windows whose own cost depends on their symbol (the others are erasures)."""
        return np.ptp(cost, axis=2).max(axis=1) > 0 if cost.size else np.zeros(0, bool)

    def decide(self, cost: np.ndarray, last: int) -> np.ndarray:
        """Decision feedback: each window against the pairs from the previous decision."""
        return self.decide_soft(cost, last)[0]

    def decide_soft(self, cost: np.ndarray, last: int) -> tuple[np.ndarray, np.ndarray]:
        r"""``(symbols, log_p)``: decision feedback, and each window's log-posterior
        :math:`-\ell_k(\hat b_{k-1}, b)` (up to a constant) given the previous decision."""
        out = np.empty(cost.shape[0], dtype=int)
        log_p = np.empty(cost.shape[:1] + cost.shape[2:])
        prev = last
        for k in range(cost.shape[0]):
            row = cost[k, prev] if prev >= 0 else cost[k].min(axis=0)
            log_p[k] = -row
            out[k] = prev = int(np.argmin(row))
        return out, log_p

    def soft(self, cost: np.ndarray, last: int, symbols: np.ndarray) -> np.ndarray:
        r"""``log_p[k, b]``: the log-posteriors (up to a constant per window) the
        confidence of the decided ``symbols`` is measured on: the previous decision and
        this window, *and the next window*,

        .. math::

            \log p_k(b) = -\ell_k(\hat b_{k-1}, b)
                + \log \sum_c e^{-\ell_{k+1}(b, c)}

        (the last window: the first term alone). The decision feedback does not use the
        next window, but the interval that ends there began in this one and depends on
        its symbol: at :math:`\Delta\tau` = 60 a slow-level window after a fast one often
        holds one crossing, and its one interval cannot tell the two slower levels
        apart. Without the look-ahead, 9 of 29 wrong pll/template decisions (10 % noise,
        2000 symbols, seed 0) had margins 0.2-0.65 and were left "ok"."""
        from hgchan.decoder.viterbi import logsumexp

        n = cost.shape[0]
        prev = np.r_[last, symbols[:-1]] if n else np.empty(0, dtype=int)
        log_p = np.empty(cost.shape[:1] + cost.shape[2:])
        for k in range(n):
            log_p[k] = -(cost[k, prev[k]] if prev[k] >= 0 else cost[k].min(axis=0))
        if n > 1:
            log_p[:-1] += logsumexp(-cost[1:], axis=2)  # window k + 1, b as its previous
        return log_p

    def _check_tail(self, n_tail: int) -> list[int]:
        """The tail symbols behind the ``n_tail`` tail windows: none (an unterminated
        decision, as without a tail) or all of :meth:`tail_symbols`."""
        if n_tail == 0:
            return []
        tail = self.tail_symbols()
        if n_tail != len(tail):
            raise InputError("decoder", self.name,
                             f"needs its tail of {len(tail)} symbols after the message "
                             f"(got {n_tail} tail windows)")
        return tail

    @staticmethod
    def terminated(cost: np.ndarray, tail: list[int]) -> tuple[np.ndarray, np.ndarray]:
        """``(cost for the decision, cost for informative)``: the last ``len(tail)``
        windows held at the known tail symbols (infinite cost elsewhere; for
        :meth:`informative` only the known symbol's column, over every previous one)."""
        if not tail:
            return cost, cost
        fixed, info = cost.copy(), cost.copy()
        n = cost.shape[0] - len(tail)
        for j, b in enumerate(tail):
            keep = fixed[n + j, :, b].copy()
            fixed[n + j] = np.inf
            fixed[n + j, :, b] = keep
            info[n + j] = keep[:, None]
        return fixed, info

    def decode(self, periods: WindowPeriods, n_preamble: int = 0,
               n_tail: int = 0) -> DecodedSymbols:
        """Decide the message windows (after the ``n_preamble`` preamble windows and
        before the ``n_tail`` tail windows, whose known symbols :meth:`tail_symbols`
        terminate the decision); the confidence is :meth:`confidence`."""
        tail = self._check_tail(n_tail)
        cost, feats, ref, known = self.total_costs(periods, n_preamble)
        fixed, info = self.terminated(cost, tail)
        symbols = self.decide_soft(fixed, int(known[-1]))[0]
        symbols[~(self.informative(info) | np.isfinite(feats).any(axis=1))] = ERASURE
        log_p = self.soft(fixed, int(known[-1]), symbols)
        terms = self.cost_terms(periods, feats, n_preamble)
        confidence = self.confidence(cost, fixed, log_p, symbols, int(known[-1]), terms)
        confidence = np.where(self.too_fast(feats[:, 0], ref), 0.0, confidence)
        if self._eps is not None and self.model == "phase":
            robust = self.terminated(self.robust_costs(symbols, int(known[-1]),
                                                       cost.shape[0]), tail)[0]
            confidence = np.where(terms > self.FEW_TERMS, np.minimum(
                confidence, self.robust_margin(robust, int(known[-1]), symbols)),
                confidence)
        n = cost.shape[0] - len(tail)
        symbols, confidence, feats = symbols[:n], confidence[:n], feats[:n]
        strain = np.where(symbols >= 0, self.levels[np.maximum(symbols, 0)], np.nan)
        return DecodedSymbols(symbols, strain, np.exp(feats[:, 0]), ref, confidence)

    def robust_margin(self, robust: np.ndarray, last: int, symbols: np.ndarray
                      ) -> np.ndarray:
        r"""The posterior margin of each decision under the phase model with outliers:
        an interval is a model interval, or with a small probability a split or merged
        cycle (a noise crossing, a missed one) whose density is flat, so that its cost
        for the pair :math:`(a, b)` is

        .. math::

            \tilde\ell_i(a, b) = \min\Big(\frac{\varepsilon_i(a, b)^2}{2\sigma_r^2},
                \frac{c^2}{2}\Big),

        with the rates fitted again on the message and :math:`\sigma_r` its robust
        residual (:meth:`robust_costs`) and :math:`c` =
        :attr:`OUTLIER_CLIP`; the margin is taken on the same posteriors as the decision's
        (:meth:`soft`: given the previous decision and the next window; viterbi: forward-
        backward). A decision that this model does not also make gets 0. In a window of
        more than :attr:`FEW_TERMS` terms :meth:`decode` keeps the smaller of this and
        :meth:`confidence`; in the others (dtau 60) the fit test already judges each
        interval, and there this margin flagged 22.6 % of the right windows instead of
        13.8 % (crossing-times/template, 10 % noise, seeds 2 and 3) for 3 of 114 errors.

        Why: at dtau 250 and 10 % camera noise a window of the slowest level
        (:math:`T` = 56.6) read ``[56.6, 56.6, 26.1, 30.5, 56.6, 28.6, 28.0]``: two cycles
        split in halves that fit the fastest level, and the model's :math:`\sigma_\varphi`
        = 0.23, inflated by such cycles in the preamble, left the middle level a margin
        of 0.46 (above twice ``uncertain_below``, "ok"). With outliers clipped the slowest
        level wins, and the middle level's margin is 0. Chosen on seeds 0-3 and the
        seed-0-noise runs of docs/receivers.md ("Flags at dtau 250, remeasured"), where
        :math:`c` from 2 to 6 flagged the same windows; on seeds 10-17 it flagged every
        wrong decision (the status rule had left 4 of 187 and 9 of 157 "ok") and no
        more right windows than before.
        """
        return posterior_margin(self.soft(robust, last, symbols), symbols)

    #: relative shortfall below the fastest level's period that :meth:`too_fast` calls
    #: a spurious event (the receivers' default tolerance)
    TOO_FAST = 0.15

    def too_fast(self, log_period: np.ndarray, ref: np.ndarray) -> np.ndarray:
        r"""Windows whose decision rests on a spurious event: the window's period, or the
        next window's, is shorter than :math:`(1 - \epsilon)` times the fastest level's
        reference period (:attr:`TOO_FAST` :math:`= \epsilon`). No level explains such a
        period; at 10 % camera noise it is a noise crossing that splits a cycle, and the
        interval it leaves fits a faster level well. Their confidence is 0.

        Measured at :math:`\Delta\tau` = 60, 10 % noise, 2000 symbols, seeds 0 and 1
        (calibration; crossing-times, ``uncertain_below`` 0.2): viterbi left 27 of 204
        wrong decisions "ok", with this 13, flagging 14.2 % of the right windows instead
        of 8.7 % (raising the threshold to 0.3 instead left 18 and flagged 24 %);
        template, with the look-ahead, 24 of 251, with this 13 (20.5 % of the right
        windows flagged, from 15.3 %)."""
        with np.errstate(invalid="ignore"):
            fast = float(np.nanmin(ref)) if np.isfinite(ref).any() else np.nan
            short = np.exp(np.asarray(log_period, dtype=float)) < (1 - self.TOO_FAST) * fast
        return short | np.r_[short[1:], False]

    #: windows with at most this many cost terms get the fit test; more: the tempered margin
    FEW_TERMS = 3

    def confidence(self, cost: np.ndarray, fixed: np.ndarray, log_p: np.ndarray,
                   symbols: np.ndarray, last: int, terms: np.ndarray) -> np.ndarray:
        r"""Confidence of each decision: its posterior margin, tested against the fit of
        the decided pair.

        With :math:`\ell_k = \ell_k(\hat b_{k-1}, \hat b_k)` the decided pair's cost (half
        the sum of :math:`m_k` squared residuals) and :math:`Q` the regularised upper
        incomplete gamma function (:math:`Q(m/2, \ell)` = ``chi2.sf(2 l, m)``, the chance
        of a fit this bad under the model):

        - a window of at most :attr:`FEW_TERMS` terms:
          :math:`c_k = \mathrm{margin}_k \cdot Q(m_k/2, \ell_k)`. One missed or spurious
          crossing then makes every hypothesis fit badly, yet one still wins; the fit says
          the model does not explain the window;
        - a window of more terms: the margin of the posteriors recomputed with the
          window's costs divided by :math:`s_k = \max(1, \ell_k / \tilde\ell_{m_k})`
          (:math:`\tilde\ell_m` the median cost of :math:`m` terms under the model): a
          window that fits worse than the model says has its variance inflated, so one
          outlier among many intervals lowers the margin only as far as it blurs the
          levels.

        Measured over 1000 symbols (crossing-times/viterbi, threshold 0.2): at
        :math:`\Delta\tau` = 60 with 10 % noise the margin alone flagged 15 of 58 wrong
        decisions, this 53; at :math:`\Delta\tau` = 250 with 10 % noise the fit test on
        every window flagged all 6 wrong ones and 203 right ones, this all 6 and 3 right
        ones (pll: 162 right ones flagged, now none).
        """
        from scipy.special import gammaincc, gammainccinv

        margin = posterior_margin(log_p, symbols)
        prev = np.r_[last, symbols[:-1]] if symbols.size else symbols
        own = np.zeros(symbols.shape)
        ok = (symbols >= 0) & (prev >= 0)
        k = np.flatnonzero(ok)
        own[k] = cost[k, prev[ok], symbols[ok]]
        m = np.maximum(np.asarray(terms, dtype=float), 1.0)
        few = np.asarray(terms) <= self.FEW_TERMS
        fit = np.where(np.asarray(terms) > 0, gammaincc(m / 2.0, own), 1.0)
        scale = np.maximum(1.0, own / gammainccinv(m / 2.0, 0.5))
        tempered = posterior_margin(self.soft(fixed / scale[:, None, None], last, symbols),
                                    symbols) if (~few).any() else margin
        return np.where(few, margin * fit, tempered)
