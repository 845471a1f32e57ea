r"""Brusselator kinetics: the one definition every model, analysis and benchmark uses.

With the feeds :math:`A, B` in excess,

.. math::

    R_X = A + X^2 Y - (1+B) X, \qquad R_Y = B X - X^2 Y,

with the single fixed point :math:`(A, B/A)`, where the Jacobian

.. math::

    J = \begin{pmatrix} B - 1 & A^2 \\ -B & -A^2 \end{pmatrix}

has :math:`\det J = A^2` and :math:`\operatorname{tr} J = B - 1 - A^2`: a Hopf bifurcation at
:math:`B = 1 + A^2`.

The chemical Langevin form splits :math:`R` into its four reactions
:math:`\varnothing \to X`, :math:`2X + Y \to 3X`, :math:`B + X \to Y`, :math:`X \to \varnothing`
with propensities :math:`(A,\ X^2 Y,\ B X,\ X)` and stoichiometries
:math:`(1, 0), (1, -1), (-1, 1), (-1, 0)` (:data:`STOICHIOMETRY`).

The functions are plain arithmetic, so they take scalars or numpy arrays, and the compiled
kernels wrap the same function objects with ``numba.njit`` (no second copy of the equations).
"""

from __future__ import annotations

import numpy as np

STOICHIOMETRY = ((1.0, 0.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, 0.0))
"""Change of (X, Y) per firing of each reaction, in the order of :func:`propensities`."""


def brusselator_rates(X, Y, A, B):
    """``(R_X, R_Y)`` at concentrations ``X, Y`` (scalars or arrays).

    >>> brusselator_rates(1.0, 15.0, 1.0, 15.0)  # the fixed point (A, B/A)
    (0.0, 0.0)
    """
    x2y = X * X * Y
    return A + x2y - (1.0 + B) * X, B * X - x2y


def brusselator_jacobian_entries(X, Y, A, B):
    """``(dRX/dX, dRX/dY, dRY/dX, dRY/dY)`` as a tuple (scalars or arrays).

    >>> brusselator_jacobian_entries(1.0, 15.0, 1.0, 15.0)  # (B-1, A^2, -B, -A^2)
    (14.0, 1.0, -15.0, -1.0)
    """
    xy2 = 2.0 * X * Y
    xx = X * X
    return xy2 - (1.0 + B), xx, B - xy2, -xx


def brusselator_jacobian(X: float, Y: float, A: float, B: float) -> np.ndarray:
    """The 2x2 Jacobian of ``(R_X, R_Y)`` with respect to ``(X, Y)``."""
    jxx, jxy, jyx, jyy = brusselator_jacobian_entries(X, Y, A, B)
    return np.array([[jxx, jxy], [jyx, jyy]])


def propensities(X, Y, A, B):
    """The four reaction propensities ``(A, X^2 Y, B X, X)`` of the Langevin form.

    Summed with :data:`STOICHIOMETRY` they give :func:`brusselator_rates`:

    >>> a = propensities(0.5, 2.0, 1.0, 3.0)
    >>> sum(s[0] * r for s, r in zip(STOICHIOMETRY, a)), brusselator_rates(0.5, 2.0, 1.0, 3.0)[0]
    (-0.5, -0.5)
    """
    return A + 0.0 * X, X * X * Y, B * X, X


def langevin_kick(X, Y, a1, a2, a3, a4, r, sig):
    r"""``(X, Y)`` after one chemical Langevin increment: reaction :math:`j` with propensity
    :math:`r a_j` (:func:`propensities`) adds :math:`\nu_j\,\sigma\sqrt{r a_j}\,\xi_j`
    (:data:`STOICHIOMETRY`, :math:`\xi_j` standard normal, drawn in the order j = 1..4);
    ``sig`` is the noise amplitude times the square root of the step over the volume.
    Reflected at zero. The compiled kernels call it jitted; with ``sig = 0`` nothing moves:

    >>> [float(c) for c in langevin_kick(0.5, 2.0, *propensities(0.5, 2.0, 1.0, 3.0), 1.0, 0.0)]
    [0.5, 2.0]
    """
    s1 = np.sqrt(max(r * a1, 0.0)) * np.random.normal()
    s2 = np.sqrt(max(r * a2, 0.0)) * np.random.normal()
    s3 = np.sqrt(max(r * a3, 0.0)) * np.random.normal()
    s4 = np.sqrt(max(r * a4, 0.0)) * np.random.normal()
    return abs(X + sig * (s1 + s2 - s3 - s4)), abs(Y + sig * (s3 - s2))


def fixed_point(A: float, B: float) -> tuple[float, float]:
    """The Brusselator's fixed point ``(A, B/A)``."""
    return A, B / A
