r"""Interface polymer fraction of a gel under vertical compressive strain.

A strain :math:`E` (:math:`0 \le E < 1`) changes the stress balance at the gel-water interface;
the interface polymer fraction :math:`\Phi` (relative to the swollen state) solves

.. math::

    \frac{\Phi - \Phi_0}{\Phi_0} = m \left(1 + E - \Phi^{1/3}\right),

with :math:`\Phi_0 = 1` below the threshold :math:`Y^*` and :math:`\Phi_\infty` above it, and
:math:`m = \mu_s/\Pi_0`. The left side minus the right side increases strictly with
:math:`\Phi`, so there is exactly one positive root; for :math:`m \to \infty` it tends to
:math:`(1+E)^3`.

**Free gel, m = 0.** For :math:`m \to 0` the right side vanishes and :math:`\Phi \to \Phi_0`
(no constraint: the gel swells and deswells freely between 1 and :math:`\Phi_\infty`, as
the paper's unconstrained gel 1). Writing :math:`s_0 = \Phi_0^{1/3}`, the first order is

.. math::

    \Phi = \Phi_0 \left[1 + m \left(1 + E - s_0\right)\right] + O(m^2),

so ``m = 0`` is returned exactly as :math:`\Phi_0`, whatever the strain (a gel with no
stiffness transmits no compression to its interface).
"""

from __future__ import annotations

import math

from hgchan.errors import InputError


def compressed_polymer_fraction(E: float, Phi0: float, m: float) -> float:
    """The positive root :math:`\\Phi` of the compression law.

    Args:
        E: compressive strain, 0 <= E < 1.
        Phi0: unconstrained equilibrium polymer fraction (1 or Phi_inf), > 0.
        m: stiffness mu_s/Pi_0, >= 0; ``math.inf`` gives the stiff limit (1+E)^3,
            ``0`` the free gel (Phi = Phi0 exactly).

    >>> compressed_polymer_fraction(0.3, 2.0, 0.0), compressed_polymer_fraction(0.0, 1.0, 0.0)
    (2.0, 1.0)
    """
    if not 0.0 <= E < 1.0:
        raise InputError("E", E, "strain must lie in [0, 1)")
    if not Phi0 > 0:
        raise InputError("Phi0", Phi0, "must be positive")
    if not m >= 0:
        raise InputError("m", m, "must be >= 0 (0 = free gel, inf = stiff)")
    if m == 0.0:
        return float(Phi0)
    stiff = (1.0 + E) ** 3
    if math.isinf(m):
        return stiff
    if E == 0.0 and Phi0 == 1.0:
        return 1.0

    # Solve in s = Phi^(1/3): f(s) = (s^3 - Phi0)/Phi0 - m (1 + E - s), increasing in s > 0.
    def f(s: float) -> float:
        return (s * s * s - Phi0) / Phi0 - m * (1.0 + E - s)

    lo = 0.0
    hi = max(1.0 + E, Phi0 ** (1.0 / 3.0))  # f(hi) >= 0 at both limits
    while f(hi) < 0:
        hi *= 2.0
    # Newton with bisection safeguard: f is convex and increasing for s > 0.
    s = min(hi, max(lo, 1.0 + E))
    for _ in range(100):
        fs = f(s)
        if fs > 0:
            hi = s
        else:
            lo = s
        d = 3.0 * s * s / Phi0 + m
        s_new = s - fs / d
        if not lo < s_new < hi:
            s_new = 0.5 * (lo + hi)
        if abs(s_new - s) <= 1e-15 * max(1.0, s):
            s = s_new
            break
        s = s_new
    return s * s * s
