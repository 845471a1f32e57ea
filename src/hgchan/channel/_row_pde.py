r"""py-pde objects of the full row model: the state as fields and the PDE's evolution rate.

Imported only when a full row scene runs (py-pde is heavy). The state is a
:class:`~pde.fields.FieldCollection` on one :class:`~pde.grids.CartesianGrid` over the
reference coordinate :math:`\xi \in [0, 2N - 1]` (``n`` cells per subdomain: gel 0, water
0, gel 1, ..., each front-fixed onto a unit interval). Fields ``MX``, ``MY``, ``U`` hold
the amounts per cell, the field ``geometry`` the gel widths and interior left edges in its
first ``2N - 2`` cells (their rate in its first cells too, zero elsewhere). The equations
are in :mod:`hgchan.channel._full_row_kernel`; :class:`RowPDE` evaluates them through the
kernel's compiled rate, and :class:`~hgchan.channel.full_row.FullRowChannel` integrates the
packed state with hgchan's RODAS4 core and writes the result back into the fields.
"""

from __future__ import annotations

import numpy as np
import pde

FIELDS = ("MX", "MY", "U", "geometry")


def make_grid(cells: int, gels: int) -> pde.CartesianGrid:
    """The reference grid: ``cells`` per subdomain, ``2 gels - 1`` unit subdomains."""
    nd = 2 * gels - 1
    return pde.CartesianGrid([[0.0, float(nd)]], [nd * cells])


def pack(data: np.ndarray, gels: int) -> np.ndarray:
    """FieldCollection data ``(4, cells)`` -> the kernel's interleaved state vector."""
    nc = data.shape[1]
    y = np.empty(3 * nc + 2 * gels - 2)
    y[0:3 * nc:3], y[1:3 * nc:3], y[2:3 * nc:3] = data[0], data[1], data[2]
    y[3 * nc:] = data[3, :2 * gels - 2]
    return y


def unpack(y: np.ndarray, data: np.ndarray, gels: int) -> None:
    """The kernel's state vector (or rate) -> FieldCollection data, in place."""
    nc = data.shape[1]
    data[0], data[1], data[2] = y[0:3 * nc:3], y[1:3 * nc:3], y[2:3 * nc:3]
    data[3] = 0.0
    data[3, :2 * gels - 2] = y[3 * nc:]


def make_state(grid: pde.CartesianGrid, y: np.ndarray, gels: int) -> pde.FieldCollection:
    data = np.zeros((4, grid.shape[0]))
    unpack(y, data, gels)
    return pde.FieldCollection([pde.ScalarField(grid, data[i], label=FIELDS[i])
                                for i in range(4)])


class RowPDE(pde.PDEBase):
    r"""N poroelastic BZ gels and the water between them in a row, front-fixed.

    .. math::

        \partial_\tau c + q\,\partial_x c = \kappa_g \rho(\Phi) R_c
            + \tfrac{1}{Da}\partial_x^2 c\ \text{(gel g)},\qquad
        \partial_\tau c = \tfrac{\ell^2}{\delta\,Da}\,\partial_x^2 c\ \text{(water)},\qquad
        \partial_\tau \Phi = \tfrac{1}{Da}\,\partial_x^2\Phi\ \text{(gels)},

    with moving interfaces (:mod:`hgchan.channel._full_row_kernel`). ``p`` is the
    kernel's parameter vector and ``modes`` the gels' switching states (left to right).
    """

    explicit_time_dependence = False

    def __init__(self, p: np.ndarray, modes: np.ndarray, gels: int):
        super().__init__()
        self.p = np.asarray(p, dtype=float)
        self.modes = np.asarray(modes, dtype=np.int64)
        self.gels = int(gels)

    def evolution_rate(self, state: pde.FieldCollection, t: float = 0) -> pde.FieldCollection:
        from hgchan.channel import _full_row_kernel as rk

        y = pack(state.data, self.gels)
        f = np.empty_like(y)
        rk.rate(y, self.p, self.modes, np.empty(2 * self.gels - 2), f)
        rate = state.copy()
        unpack(f, rate.data, self.gels)
        return rate
