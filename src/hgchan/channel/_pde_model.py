r"""py-pde objects of the full channel: the PDE and hgchan's event-locating stiff solver.

Imported only when a scene needs the full model (py-pde is heavy).

State: a :class:`~pde.fields.FieldCollection` on one :class:`~pde.grids.CartesianGrid` over
the reference coordinate :math:`\xi \in [0, 3]` (``3n`` cells: gel 1, water, gel 2, each
front-fixed onto a unit interval). Fields ``MX``, ``MY``, ``U`` hold the amounts of X, Y
and polymer per cell (conserved variables); the field ``aux`` holds the interface
positions :math:`a_1, a_2`, the gels' switching states and the scene's parameters in its
first cells (their rate is zero; the solver's own settings - switching band, noise - stay
with the solver), so :func:`evolution_rate_kernel` is one module-level numba
function of ``(data, t)`` only: py-pde compiles it once, whatever the scene.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pde
from numba import njit
from pde.solvers.base import SolverBase

from hgchan.channel import _full_kernel as fk

AUX_A1, AUX_A2, AUX_MODE1, AUX_MODE2, AUX_PARAMS = 0, 1, 2, 3, 4
FIELDS = ("MX", "MY", "U", "aux")


@njit(cache=True)
def pack_state(data, y):
    """FieldCollection data (4, 3n) -> interleaved solver vector (9n + 2)."""
    nc = data.shape[1]
    for k in range(nc):
        y[3 * k] = data[0, k]
        y[3 * k + 1] = data[1, k]
        y[3 * k + 2] = data[2, k]
    y[3 * nc] = data[3, AUX_A1]
    y[3 * nc + 1] = data[3, AUX_A2]


@njit(cache=True)
def unpack_rate(f, out):
    nc = out.shape[1]
    for k in range(nc):
        out[0, k] = f[3 * k]
        out[1, k] = f[3 * k + 1]
        out[2, k] = f[3 * k + 2]
    for k in range(nc):
        out[3, k] = 0.0
    out[3, AUX_A1] = f[3 * nc]
    out[3, AUX_A2] = f[3 * nc + 1]


@njit(cache=True)
def evolution_rate_kernel(data, t):
    """The full channel's evolution rate on py-pde's state data (one compiled kernel)."""
    nc = data.shape[1]
    p = np.zeros(fk.N_FULL_PARAMS)
    p[:fk.N_RATE_PARAMS] = data[3, AUX_PARAMS:AUX_PARAMS + fk.N_RATE_PARAMS]
    modes = np.empty(2, dtype=np.int64)
    modes[0] = int(data[3, AUX_MODE1])
    modes[1] = int(data[3, AUX_MODE2])
    y = np.empty(3 * nc + 2)
    pack_state(data, y)
    f = np.empty_like(y)
    fk.rhs(y, p, modes, f)
    out = np.empty_like(data)
    unpack_rate(f, out)
    return out


def make_grid(cells: int) -> pde.CartesianGrid:
    """The reference grid: ``cells`` per subdomain, three unit subdomains."""
    return pde.CartesianGrid([[0.0, 3.0]], [3 * cells])


def make_state(grid: pde.CartesianGrid, y: np.ndarray, modes: np.ndarray,
               params: np.ndarray) -> pde.FieldCollection:
    nc = grid.shape[0]
    params = np.asarray(params)[:fk.N_RATE_PARAMS]
    if nc < AUX_PARAMS + len(params):
        msg = f"`cells` too small to hold the parameters ({nc} cells)"
        raise ValueError(msg)
    data = np.zeros((4, nc))
    data[0] = y[0:3 * nc:3]
    data[1] = y[1:3 * nc:3]
    data[2] = y[2:3 * nc:3]
    data[3, AUX_A1], data[3, AUX_A2] = y[3 * nc], y[3 * nc + 1]
    data[3, AUX_MODE1], data[3, AUX_MODE2] = modes
    data[3, AUX_PARAMS:AUX_PARAMS + len(params)] = params
    return pde.FieldCollection([pde.ScalarField(grid, data[i], label=FIELDS[i])
                                for i in range(4)])


class TwoGelPDE(pde.PDEBase):
    r"""Two poroelastic BZ gels and the water between them, front-fixed (see
    :mod:`hgchan.channel._full_kernel` for the equations).

    .. math::

        \partial_\tau c + q\,\partial_x c = \kappa_i \rho(\Phi) R_c + \tfrac{1}{Da}\partial_x^2 c
        \ \text{(gels)},\qquad
        \partial_\tau c = \tfrac{\ell^2}{\delta\,Da}\,\partial_x^2 c\ \text{(water)},\qquad
        \partial_\tau \Phi = \tfrac{1}{Da}\,\partial_x^2\Phi\ \text{(gels)}.

    The strain schedule lives on the PDE (``segments``): the solver applies its steps.
    """

    explicit_time_dependence = False

    def __init__(self, segments: tuple[np.ndarray, ...]):
        super().__init__()
        self.segments = segments

    def evolution_rate(self, state: pde.FieldCollection, t: float = 0) -> pde.FieldCollection:
        rate = state.copy()
        rate.data[:] = evolution_rate_kernel(state.data, t)
        return rate

    def make_evolution_rate(self, state: Any, backend: Any):
        return evolution_rate_kernel


class RodasEventSolver(SolverBase):
    """RODAS4 with block-tridiagonal + Woodbury linear algebra and exact event location.

    Registered with py-pde as ``"hgchan-rodas"``. Threshold switches of both gels are
    located on the exact step map and restarted from the state integrated to them; strain
    steps from the PDE's segments are applied at their times. The solver keeps the per-step
    summary, snapshots and event log of everything it integrated (``self.record``).
    """

    name = "hgchan-rodas"

    def __init__(self, pde_: TwoGelPDE, *, rtol: float = 1e-5, atol: float = 1e-8,
                 max_steps: int = 5_000_000, merge_tol: float = 1e-9,
                 snapshot_dt: float = 0.0, seed: int = 0,
                 solver_params: np.ndarray | None = None, **kwargs: Any):
        super().__init__(pde_, **kwargs)
        self.rtol, self.atol = rtol, atol
        self.max_steps = max_steps
        self.merge_tol = merge_tol
        self.snapshot_dt = snapshot_dt
        self.record: dict[str, list] = {"summary": [], "snap_t": [], "snaps": [],
                                        "ev_t": [], "ev_i": []}
        self.counters = np.zeros(5, dtype=np.int64)
        self.status = (0, 0.0, -1)
        self._h = 1e-4
        self._next_snap = 0.0
        self.seed = int(seed)
        # parameters F_BAND .. F_NOISEDT (switching band, sliding window, noise)
        n_extra = fk.N_FULL_PARAMS - fk.N_RATE_PARAMS
        self.solver_params = (np.zeros(n_extra) if solver_params is None
                              else np.asarray(solver_params, dtype=float)[-n_extra:])
        self._calls = 0  # each call seeds the noise anew: seed + 7919 * call

    def make_stepper(self, state: pde.FieldCollection, dt: float | None = None):
        seg_times, seg_E, seg_lo, seg_hi = self.pde.segments
        if dt:
            self._h = dt
        self.info["steps"] = 0

        def stepper(state: pde.FieldCollection, t_start: float, t_end: float) -> float:
            data = state.data
            nc = data.shape[1]
            p = np.concatenate([data[3, AUX_PARAMS:AUX_PARAMS + fk.N_RATE_PARAMS],
                                self.solver_params])
            modes = data[3, AUX_MODE1:AUX_MODE2 + 1].astype(np.int64)
            y = np.empty(3 * nc + 2)
            pack_state(data, y)
            # segments overlapping [t_start, t_end]
            i0 = max(int(np.searchsorted(seg_times, t_start, side="right")) - 1, 0)
            i1 = int(np.searchsorted(seg_times, t_end, side="left"))
            times = np.concatenate([[t_start], seg_times[i0 + 1:i1], [t_end]])
            idx = np.arange(i0, i0 + len(times) - 1).clip(0, len(seg_E) - 1)
            (status, t_fail, var, summary, snap_t, snaps, ev_t, ev_i, counters, y_end,
             modes_end, h) = fk.integrate_full(
                y, modes, float(p[fk.F_E]), p, times, seg_E[idx], seg_lo[idx], seg_hi[idx],
                self.rtol, self.atol, self._h, self.max_steps - int(self.counters[3]),
                self.merge_tol, self.snapshot_dt, self._next_snap,
                self.seed + 7919 * self._calls)
            self._calls += 1
            self._h = h
            if len(snap_t):
                self._next_snap = float(snap_t[-1]) + self.snapshot_dt
            self.counters += counters
            self.info["steps"] += int(counters[0])
            rec = self.record
            rec["summary"].append(summary)
            rec["snap_t"].append(snap_t)
            rec["snaps"].append(snaps)
            rec["ev_t"].append(ev_t)
            rec["ev_i"].append(ev_i)
            # write back the state and the parameters the segments changed
            data[0] = y_end[0:3 * nc:3]
            data[1] = y_end[1:3 * nc:3]
            data[2] = y_end[2:3 * nc:3]
            data[3, AUX_A1], data[3, AUX_A2] = y_end[3 * nc], y_end[3 * nc + 1]
            data[3, AUX_MODE1], data[3, AUX_MODE2] = modes_end
            last = idx[-1]
            data[3, AUX_PARAMS + fk.F_E] = seg_E[last]
            data[3, AUX_PARAMS + fk.F_PHI2LO] = seg_lo[last]
            data[3, AUX_PARAMS + fk.F_PHI2HI] = seg_hi[last]
            self.status = (int(status), float(t_fail), int(var))
            return float(summary[-1, fk.S_T]) if status == fk.OK else float(t_fail)

        return stepper
