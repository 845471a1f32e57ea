r"""The ``viterbi`` decoder: maximum-likelihood sequence estimation against the
inter-symbol interference of the previous symbol.

Same templates as the ``template`` decoder (:mod:`hgchan.decoder.template`: the window's
features given the pair (previous, current) symbol, learned from the de Bruijn preamble),
but the decision is over the whole message: with the state at window :math:`k` the symbol
:math:`b_k` and :math:`b_{-1}` the last preamble symbol,

.. math::

    \hat b = \operatorname*{arg\,min}_{b_0 \dots b_{n-1}} \sum_k \ell_k(b_{k-1}, b_k),

solved exactly by the Viterbi recursion :math:`D_k(b) = \min_a [D_{k-1}(a) + \ell_k(a,
b)]` with back-pointers (:math:`O(n\,r^2)` for radix :math:`r`). A wrong decision no longer
propagates as it can with decision feedback. A window without any feature adds nothing to
path; its symbol is decided from the next window's interval (which began in it), and is
an erasure only if that one says nothing either.

Confidence: the symbol posteriors :math:`P(b_k \mid x_0 \dots x_{n-1})` of the same model
(costs as negative log-likelihoods, uniform prior over sequences), by the forward-backward
recursion in the log domain (:func:`symbol_posteriors`); the decision's confidence is its
posterior margin.

Termination (no tail loss). With :math:`\Delta\tau` below two periods of the slowest
level, a window can hold no crossing, and the last message window then has no next
window to be decided from. The decoder then asks for one *tail slot* after the message,
held at the highest level (the shortest period, so that an interval surely ends in it):
:meth:`ViterbiDecoder.tail_symbols`; the trellis ends in that known state. It costs one
slot per message, a rate factor :math:`n/(n+1)` for :math:`n` message symbols (0.2 % at
the sweeps' 500-symbol messages, 10 % for the 9 symbols of "PRR"); at longer
:math:`\Delta\tau` no tail is sent.
"""

from __future__ import annotations

import numpy as np

from hgchan.decoder.template import TemplateDecoder
from hgchan.errors import InputError


def viterbi_path(cost: np.ndarray, start: int) -> np.ndarray:
    """Minimum-cost state sequence for ``cost[k, a, b]`` (from state a to b at step k),
    starting after state ``start``.

    >>> c = np.zeros((2, 2, 2)); c[0, 0, 1] = c[1, 1, 0] = -1.0
    >>> viterbi_path(c, 0).tolist()
    [1, 0]
    """
    n, r, _ = cost.shape
    if n == 0:
        return np.empty(0, dtype=int)
    total = cost[0, start].copy()
    back = np.zeros((n, r), dtype=int)
    for k in range(1, n):
        cand = total[:, None] + cost[k]  # (a, b)
        back[k] = np.argmin(cand, axis=0)
        total = cand[back[k], np.arange(r)]
    path = np.empty(n, dtype=int)
    path[-1] = int(np.argmin(total))
    for k in range(n - 1, 0, -1):
        path[k - 1] = back[k, path[k]]
    return path


def logsumexp(x: np.ndarray, axis: int) -> np.ndarray:
    """:math:`\\log \\sum_i e^{x_i}` along ``axis``, without overflow (the largest term
    factored out); ``-inf`` where every term is.

    >>> bool(np.isclose(logsumexp(np.array([0.0, np.log(3.0)]), axis=0), np.log(4.0)))
    True
    >>> logsumexp(np.array([[1000.0, 1000.0], [-np.inf, -np.inf]]), axis=1).tolist()
    [1000.6931471805599, -inf]
    """
    m = np.max(x, axis=axis, keepdims=True)
    m = np.where(np.isfinite(m), m, 0.0)
    with np.errstate(divide="ignore"):
        return np.squeeze(m, axis=axis) + np.log(np.sum(np.exp(x - m), axis=axis))


def symbol_posteriors(cost: np.ndarray, start: int) -> np.ndarray:
    """``log_p[k, b]``: log of :math:`P(b_k = b)` (up to a constant per ``k``) for path
    costs ``cost[k, a, b]`` read as negative log-likelihoods, starting after state
    ``start`` (forward-backward).

    >>> c = np.zeros((2, 2, 2)); c[1, :, 1] = np.log(3.0)   # window 1 prefers b = 0, 3:1
    >>> p = np.exp(symbol_posteriors(c, 0)); (p / p.sum(1, keepdims=True)).round(3).tolist()
    [[0.5, 0.5], [0.75, 0.25]]
    """
    n, r, _ = cost.shape
    if n == 0:
        return np.empty((0, r))
    alpha = np.empty((n, r))
    beta = np.zeros((n, r))
    alpha[0] = -cost[0, start]
    for k in range(1, n):
        alpha[k] = logsumexp(alpha[k - 1][:, None] - cost[k], axis=0)
    for k in range(n - 2, -1, -1):
        beta[k] = logsumexp(beta[k + 1][None, :] - cost[k + 1], axis=1)
    return alpha + beta


class ViterbiDecoder(TemplateDecoder):
    """MLSE over the previous symbol's state (module docstring)."""

    name = "viterbi"

    def decide(self, cost: np.ndarray, last: int) -> np.ndarray:
        return viterbi_path(cost, last)

    def decide_soft(self, cost: np.ndarray, last: int) -> tuple[np.ndarray, np.ndarray]:
        """The Viterbi path and the forward-backward symbol log-posteriors."""
        return viterbi_path(cost, last), symbol_posteriors(cost, last)

    def soft(self, cost: np.ndarray, last: int, symbols: np.ndarray) -> np.ndarray:
        """The forward-backward symbol log-posteriors: every window's evidence already."""
        return symbol_posteriors(cost, last)

    def tail_symbols(self) -> list[int]:
        r"""One slot at the highest level after the message when :math:`\Delta\tau` is
        below two strong-coupling periods of the lowest level (module docstring: where a
        window can hold no crossing), else none."""
        from hgchan.decoder.formula import FormulaDecoder

        try:
            slowest = FormulaDecoder(self.scene, self.protocol).period_of_strain(
                float(self.levels[0]))
        except InputError:
            return [len(self.levels) - 1]
        if np.isfinite(slowest) and self.protocol.dtau >= 2.0 * slowest:
            return []
        return [len(self.levels) - 1]

    @staticmethod
    def informative(cost: np.ndarray) -> np.ndarray:
        """A window is decided if its own cost depends on its symbol, or the next window's
        on its symbol as the previous one (the interval that ends there began in it)."""
        if cost.size == 0:
            return np.zeros(0, bool)
        own = np.ptp(cost, axis=2).max(axis=1) > 0      # depends on b
        nxt = np.ptp(cost, axis=1).max(axis=1) > 0      # next window depends on a
        return own | np.r_[nxt[1:], False]
