r"""Brusselator kinetics.

With the feeds :math:`A, B` in excess,

.. math::

    R_X = A + X^2 Y - (1+B) X, \qquad R_Y = B X - X^2 Y,

with the single fixed point :math:`(A, B/A)`, where the Jacobian

.. math::

    J = \begin{pmatrix} B - 1 & A^2 \\ -B & -A^2 \end{pmatrix}

has :math:`\det J = A^2` and :math:`\operatorname{tr} J = B - 1 - A^2`: a Hopf bifurcation at
:math:`B = 1 + A^2`.
"""

from __future__ import annotations

import numpy as np


def brusselator_rates(X, Y, A: float, B: float):
    """``(R_X, R_Y)`` at concentrations ``X, Y`` (scalars or arrays)."""
    x2y = X * X * Y
    return A + x2y - (1.0 + B) * X, B * X - x2y


def brusselator_jacobian(X: float, Y: float, A: float, B: float) -> np.ndarray:
    """The 2x2 Jacobian of ``(R_X, R_Y)`` with respect to ``(X, Y)``."""
    return np.array([[2 * X * Y - (1 + B), X * X], [B - 2 * X * Y, -X * X]])


def fixed_point(A: float, B: float) -> tuple[float, float]:
    """The Brusselator's fixed point ``(A, B/A)``."""
    return A, B / A
