r"""The two systems of ``hgchan analyze``: the supplement's ``coupled_system`` and the
hgchan reduced model in one switching mode.

The first is a special case of the second:

- the supplement's ``coupled_system`` (rate ratio :math:`k` on gel 2, symmetric coupling
  :math:`Q`, unresponsive gels) is exactly the reduced channel of
  :func:`coupled_system_scene` (``rate_law = "constant"``, ``kappa2 = k``, ``Phi_inf = 1``,
  ``E = 0`` and a threshold :math:`Y^*` so high that the gels never switch);
- the hgchan reduced model of any scene (docs/design.md §3), whose right-hand side is smooth in
  each of the four switching modes :math:`(m_1, m_2)`.

In one mode both are

.. math::

    \dot X_i = r_i R_X(X_i, Y_i) + w_i (X_j - X_i), \qquad
    \dot Y_i = r_i R_Y(X_i, Y_i) + w_i (Y_j - Y_i),

with the Brusselator rates :math:`R_X, R_Y` of :mod:`hgchan.physics.kinetics` (the one
copy) and rates and coupling weights :math:`(r_1, r_2, w_1, w_2)` read from the kernel's
mode table (:func:`mode_rates`; ``coupled_system``: :math:`(1, k, Q, Q)`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

from hgchan.physics.kinetics import brusselator_jacobian_entries, brusselator_rates

if TYPE_CHECKING:
    from hgchan.scenes import Scene

__all__ = ["MODES", "NO_SWITCH_Y_STAR", "ModeRates", "coupled_jacobian", "coupled_rhs",
           "coupled_system_scene", "kernel_jacobian", "kernel_rhs", "mode_rates",
           "model_jacobian", "model_rhs"]

#: threshold used by :func:`coupled_system_scene`: far above any Y the oscillators reach
NO_SWITCH_Y_STAR = 1e4
#: the switching modes ``(m1, m2)``: 0 swollen, 1 deswollen
MODES: tuple[tuple[int, int], ...] = ((0, 0), (0, 1), (1, 0), (1, 1))


def coupled_system_scene(A: float = 1.0, B: float = 50.0, k: float = 10.0, Q: float = 0.0,
                         *, Y_star: float = NO_SWITCH_Y_STAR, **changes: Any) -> Scene:
    """The supplement's ``coupled_system`` as a reduced-channel scene.

    ``rate_law = "constant"``, ``kappa1 = 1``, ``kappa2 = k``, ``Phi_inf = 1``, ``E = 0`` and
    ``Y_star`` (default 1e4) above every Y reached, so the gels never switch: the kernel's
    right-hand side and Jacobian are then exactly eq. ``coupled_system`` (tested).
    """
    from hgchan.scenes import Scene

    data = dict(name="coupled-system",
                description=f"supplement's coupled_system: A={A:g}, B={B:g}, k={k:g}",
                A=A, B=B, Q=Q, kappa1=1.0, kappa2=k, Phi_inf=1.0, E=0.0, m=math.inf,
                rate_law="constant", Y_star=Y_star)
    data.update(changes)
    return Scene(**data)


@dataclass(frozen=True)
class ModeRates:
    """Reaction multipliers ``r1, r2`` and coupling weights ``w1, w2`` of one mode."""

    r1: float
    r2: float
    w1: float
    w2: float


def mode_rates(params: np.ndarray, m1: int, m2: int) -> ModeRates:
    """The rates of mode ``(m1, m2)`` from a kernel parameter vector
    (:meth:`hgchan.channel.reduced.ReducedChannel.parameters`)."""
    from hgchan.channel.reduced import mode_coefficients

    return ModeRates(*mode_coefficients(params, m1, m2))


def model_rhs(y: np.ndarray, A: float, B: float, rates: ModeRates) -> np.ndarray:
    """Right-hand side of one smooth mode (numpy; equals the kernel's ``rhs_pure``)."""
    X1, Y1, X2, Y2 = y
    r1, r2, w1, w2 = rates.r1, rates.r2, rates.w1, rates.w2
    rx1, ry1 = brusselator_rates(X1, Y1, A, B)
    rx2, ry2 = brusselator_rates(X2, Y2, A, B)
    return np.array([r1 * rx1 + w1 * (X2 - X1), r1 * ry1 + w1 * (Y2 - Y1),
                     r2 * rx2 + w2 * (X1 - X2), r2 * ry2 + w2 * (Y1 - Y2)])


def model_jacobian(y: np.ndarray, A: float, B: float, rates: ModeRates) -> np.ndarray:
    """Jacobian of :func:`model_rhs` (equals the kernel's ``jac_pure``)."""
    X1, Y1, X2, Y2 = y
    r1, r2, w1, w2 = rates.r1, rates.r2, rates.w1, rates.w2
    a11, a12, a21, a22 = brusselator_jacobian_entries(X1, Y1, A, B)
    b11, b12, b21, b22 = brusselator_jacobian_entries(X2, Y2, A, B)
    return np.array([
        [r1 * a11 - w1, r1 * a12, w1, 0.0],
        [r1 * a21, r1 * a22 - w1, 0.0, w1],
        [w2, 0.0, r2 * b11 - w2, r2 * b12],
        [0.0, w2, r2 * b21, r2 * b22 - w2],
    ])


def coupled_rhs(y: Sequence[float], A: float, B: float, k: float, Q: float) -> np.ndarray:
    """Right-hand side of the supplement's eq. ``coupled_system``: :func:`model_rhs` with
    :math:`(r_1, r_2, w_1, w_2) = (1, k, Q, Q)`."""
    return model_rhs(np.array([float(v) for v in y]), A, B, ModeRates(1.0, k, Q, Q))


def coupled_jacobian(y: Sequence[float], A: float, B: float, k: float,
                     Q: float) -> np.ndarray:
    """Jacobian of :func:`coupled_rhs`; at :math:`(A, B/A, A, B/A)` the supplement's matrix."""
    return model_jacobian(np.array([float(v) for v in y]), A, B, ModeRates(1.0, k, Q, Q))


def kernel_jacobian(y: np.ndarray, params: np.ndarray, m1: int, m2: int) -> np.ndarray:
    """The compiled kernel's Jacobian ``jac_pure`` in mode ``(m1, m2)``."""
    from hgchan.channel.reduced import kernel_jacobian as compiled

    return compiled(y, params, m1, m2)


def kernel_rhs(y: np.ndarray, params: np.ndarray, m1: int, m2: int) -> np.ndarray:
    """The compiled kernel's right-hand side ``rhs_pure`` in mode ``(m1, m2)``."""
    from hgchan.channel.reduced import kernel_rhs as compiled

    return compiled(y, params, m1, m2)
