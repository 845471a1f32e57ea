r"""Period formulas of the Brusselator channel.

Single oscillator at rate :math:`r` with :math:`B \gg 1` (leading order; docs/design.md §4, §5.1):

.. math::

    T_1 = \frac{(1+B)^2}{4 r A^2}.

Strong coupling (:math:`X_1 = X_2`, :math:`Y_1 = Y_2`): the pair is one Brusselator whose rate
is :math:`r_-` while :math:`Y < Y^*` and :math:`r_+` above. On the slow branch
:math:`\dot Y = r A` from :math:`\approx 0` to :math:`Y_{max} = (1+B)^2/(4A)`, so

.. math::

    T = \frac{Y_{max}}{A r_+} + \frac{Y^*}{A}\left(\frac{1}{r_-} - \frac{1}{r_+}\right),

valid while :math:`Y_{max} > Y^*`. The paper takes the shared rate as the plain mean,
:math:`r_\pm = (\rho_1^\pm + \rho_2^\pm)/2` (``weighting="paper"``), which gives its formula

.. math::

    T = \frac{(1+B)^2}{2A^2(\Phi_\infty+\Phi_2^+)}
      + \frac{2Y^*}{A}\,\frac{(\Phi_\infty-1) + (\Phi_2^+-\Phi_2^-)}
                          {(1+\Phi_2^-)(\Phi_\infty+\Phi_2^+)}.

Summing the species over both gels shows the exact strong-coupling rate is the
volume-weighted mean :math:`r = (a_1\rho_1 + a_2\rho_2)/(a_1+a_2)` (``weighting="volume"``),
with :math:`a_1 = 1/\Phi_1` and :math:`a_2 = 1/((1-E)\Phi_2)`.

When the water gap stores species (a closed container of length :math:`\ell` whose water
follows the gels, as in the full model), the shared concentration fills the whole container,
so the rate is :math:`r = (a_1\rho_1 + a_2\rho_2)/\ell` (``weighting="storage"``). With the
linear rate law :math:`a_i\Phi_i` is gel i's polymer content, :math:`1` and
:math:`1/(1-E)`: the swelling state drops out and only the sender's polymer content
modulates the period.
"""

from __future__ import annotations

import math
from typing import Callable, Literal

import numpy as np

from hgchan.errors import InputError
from hgchan.physics.compression import compressed_polymer_fraction

Weighting = Literal["paper", "volume", "storage"]


def single_oscillator_period(A: float, B: float, rate: float = 1.0) -> float:
    """Leading-order period :math:`(1+B)^2/(4 r A^2)` of one Brusselator."""
    return (1.0 + B) ** 2 / (4.0 * rate * A * A)


def strong_coupling_rates(
    E: float,
    *,
    Phi_inf: float,
    m: float,
    weighting: Weighting = "paper",
    kappa1: float = 1.0,
    kappa2: float = 1.0,
    rate_law: str = "linear",
    ell: float | None = None,
) -> tuple[float, float]:
    """Shared reaction rate ``(r_minus, r_plus)`` below and above the threshold.

    ``ell`` (the container length) is needed by the ``"storage"`` weighting only.
    """
    phi2 = (compressed_polymer_fraction(E, 1.0, m), compressed_polymer_fraction(E, Phi_inf, m))
    phi1 = (1.0, Phi_inf)
    rates = []
    for p1, p2 in zip(phi1, phi2):
        rho1 = p1 if rate_law == "linear" else 1.0
        rho2 = p2 if rate_law == "linear" else 1.0
        if weighting == "paper":
            r = 0.5 * (kappa1 * rho1 + kappa2 * rho2)
        elif weighting in ("volume", "storage"):
            a1, a2 = 1.0 / p1, 1.0 / ((1.0 - E) * p2)
            if weighting == "volume":
                total = a1 + a2
            else:
                if ell is None or not ell > a1 + a2:
                    raise InputError("ell", ell, "storage weighting needs ell > a1 + a2")
                total = ell
            r = (a1 * kappa1 * rho1 + a2 * kappa2 * rho2) / total
        else:
            raise InputError("weighting", weighting, "must be 'paper', 'volume' or 'storage'")
        rates.append(r)
    return rates[0], rates[1]


def strong_coupling_period(
    E: float,
    *,
    A: float,
    B: float,
    Y_star: float,
    Phi_inf: float,
    m: float,
    weighting: Weighting = "paper",
    kappa1: float = 1.0,
    kappa2: float = 1.0,
    rate_law: str = "linear",
    ell: float | None = None,
) -> float:
    """Strong-coupling period T(E) of the two-gel channel (module docstring)."""
    y_max = (1.0 + B) ** 2 / (4.0 * A)
    if not y_max > Y_star:
        raise InputError(
            "Y_star", Y_star,
            f"strong-coupling formula needs (1+B)^2/(4A) = {y_max:.4g} > Y_star",
        )
    r_minus, r_plus = strong_coupling_rates(
        E, Phi_inf=Phi_inf, m=m, weighting=weighting, kappa1=kappa1, kappa2=kappa2,
        rate_law=rate_law, ell=ell,
    )
    return y_max / (A * r_plus) + (Y_star / A) * (1.0 / r_minus - 1.0 / r_plus)


def tabulate_period(period_of_strain: Callable[[float], float], *, E_max: float = 0.99,
                    n_grid: int = 400) -> tuple[np.ndarray, np.ndarray]:
    """``(E, T(E))`` on a grid of ``[0, E_max]``, where the formula applies."""
    def safe(e: float) -> float:
        try:
            return period_of_strain(e)
        except InputError:  # outside the formula's validity (e.g. a2 > ell): skipped
            return math.nan

    grid = np.linspace(0.0, E_max, n_grid)
    values = np.array([safe(e) for e in grid])
    valid = np.isfinite(values)
    return grid[valid], values[valid]


def invert_period(
    period: float,
    period_of_strain: Callable[[float], float],
    *,
    E_max: float = 0.99,
    n_grid: int = 400,
    table: tuple[np.ndarray, np.ndarray] | None = None,
) -> float:
    """The strain whose formula period equals ``period`` (nan if ``period`` is nan).

    ``period_of_strain`` is tabulated on ``[0, E_max]`` (or ``table`` from
    :func:`tabulate_period` is reused); the root is polished in the
    bracketing interval (Illinois method). A period outside the tabulated range returns the
    nearer end of ``[0, E_max]``.
    """
    if not math.isfinite(period):
        return math.nan
    grid, values = table if table is not None else tabulate_period(
        period_of_strain, E_max=E_max, n_grid=n_grid)
    if grid.size == 0:
        return math.nan
    diff = values - period
    sign_change = np.flatnonzero(np.sign(diff[:-1]) * np.sign(diff[1:]) <= 0)
    if sign_change.size == 0:
        return float(grid[int(np.argmin(np.abs(diff)))])
    k = int(sign_change[0])
    if diff[k] == 0:
        return float(grid[k])
    return bracketed_root(lambda e: period_of_strain(e) - period, float(grid[k]),
                          float(grid[k + 1]), float(diff[k]), float(diff[k + 1]))


def bracketed_root(f: Callable[[float], float], a: float, b: float, fa: float, fb: float,
                   xtol: float = 1e-12, max_iter: int = 100) -> float:
    """A root of ``f`` in ``[a, b]`` where ``fa, fb`` (the values at the ends) differ in
    sign: the Illinois method (regula falsi, the end kept twice has its value halved),
    superlinear and never leaving the bracket; stops when the bracket is below ``xtol``.

    >>> round(bracketed_root(lambda x: x * x - 2.0, 1.0, 2.0, -1.0, 2.0), 12)
    1.414213562373
    """
    if fa == 0.0:
        return a
    if fb == 0.0:
        return b
    side = 0
    for _ in range(max_iter):
        x = b - fb * (b - a) / (fb - fa)
        if not a < x < b:
            x = 0.5 * (a + b)
        fx = f(x)
        if fx == 0.0:
            return x
        if (fx > 0) == (fb > 0):
            b, fb = x, fx
            if side == 1:
                fa *= 0.5
            side = 1
        else:
            a, fa = x, fx
            if side == -1:
                fb *= 0.5
            side = -1
        if abs(b - a) <= xtol:
            break
    return a if abs(fa) < abs(fb) else b
