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
"""

from __future__ import annotations

import numpy as np

from hgchan.decoder.template import TemplateDecoder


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


class ViterbiDecoder(TemplateDecoder):
    """MLSE over the previous symbol's state (module docstring)."""

    name = "viterbi"

    def decide(self, cost: np.ndarray, last: int) -> np.ndarray:
        return viterbi_path(cost, last)

    @staticmethod
    def informative(cost: np.ndarray) -> np.ndarray:
        """A window is decided if its own cost depends on its symbol, or the next window's
        on its symbol as the previous one (the interval that ends there began in it)."""
        if cost.size == 0:
            return np.zeros(0, bool)
        own = np.ptp(cost, axis=2).max(axis=1) > 0      # depends on b
        nxt = np.ptp(cost, axis=1).max(axis=1) > 0      # next window depends on a
        return own | np.r_[nxt[1:], False]
