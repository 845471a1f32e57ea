r"""The strong-coupling period of N gels (docs/networks.md §2).

When the coupling is strong every gel carries the same :math:`X, Y`. Summing gel i's
equation times its width :math:`a_i` over the network cancels the exchange terms (each edge
moves what one gel loses to the other), so the shared concentration obeys one Brusselator
with the volume-weighted rate

.. math::

    r_\pm = \frac{\sum_i a_i^\pm\,\kappa_i\,\rho(\Phi_i^\pm)}{\sum_i a_i^\pm + V_w},
    \qquad a_i^\pm = \frac{a_0}{(1 - E_i)\,\Phi_i^\pm},

below (:math:`-`, every gel swollen) and above (:math:`+`, every gel deswollen) the
threshold, with :math:`V_w` the volume of a pool that stores species (0 otherwise). The
period is the two-gel result with these rates (:mod:`hgchan.physics.periods`):

.. math::

    T = \frac{Y_{max}}{A r_+} + \frac{Y^*}{A}\left(\frac{1}{r_-} - \frac{1}{r_+}\right),
    \qquad Y_{max} = \frac{(1+B)^2}{4A}.

For two gels, one free and one held at strain E, this is ``weighting="volume"`` of the
two-gel formula exactly.

>>> from hgchan.network import network_from_dict
>>> from hgchan.physics.periods import strong_coupling_period
>>> net = network_from_dict({"Q": 1e4, "gels": [
...     {"name": "rx", "role": "receiver", "position": 0.0},
...     {"name": "tx", "role": "sender", "position": 26.0}]})
>>> T2 = strong_coupling_period(0.2, A=1, B=15, Y_star=5, Phi_inf=1.5, m=float("inf"),
...                             weighting="volume")
>>> abs(network_period(net, {1: 0.2}) - T2) < 1e-12
True
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Mapping

from hgchan.errors import InputError
from hgchan.physics.compression import compressed_polymer_fraction

if TYPE_CHECKING:
    from hgchan.network.scene import NetworkScene


def network_rates(net: NetworkScene, strains: Mapping[int, float]) -> tuple[float, float]:
    """``(r_minus, r_plus)``: the volume-weighted shared rate (module docstring); a held gel
    missing from ``strains`` is at E = 0."""
    s = net.physics
    rates = []
    for mode in (0, 1):
        num = 0.0
        den = 0.0
        for i, gel in enumerate(net.gels):
            E = float(strains.get(i, 0.0)) if gel.held else 0.0
            phi0 = 1.0 if mode == 0 else s.Phi_inf
            phi = compressed_polymer_fraction(E, phi0, s.m) if gel.held else phi0
            a = 1.0 / ((1.0 - E) * phi)
            rho = phi if s.rate_law == "linear" else 1.0
            num += a * gel.kappa * rho
            den += a
        if net.topology == "pool" and net.pool is not None:
            den += net.pool.volume
        rates.append(num / den)
    return rates[0], rates[1]


def network_period(net: NetworkScene, strains: Mapping[int, float]) -> float:
    """The strong-coupling period of the network with the held gels at ``strains``."""
    s = net.physics
    y_max = (1.0 + s.B) ** 2 / (4.0 * s.A)
    if not y_max > s.Y_star:
        raise InputError("Y_star", s.Y_star, f"strong-coupling formula needs (1+B)^2/(4A) = "
                         f"{y_max:.4g} > Y_star")
    r_minus, r_plus = network_rates(net, strains)
    return y_max / (s.A * r_plus) + (s.Y_star / s.A) * (1.0 / r_minus - 1.0 / r_plus)
