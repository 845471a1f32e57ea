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
from hgchan.channel._cache import stamp_cached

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
    fk.rate(y, p, modes, f)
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

    Registered with py-pde as ``"hgchan-rodas"``: hgchan's integrator core
    (:mod:`hgchan.channel._rodas`) with the full model's terms
    (:mod:`hgchan.channel._full_kernel`). Threshold switches of both gels are located on
    the exact step map and restarted from the state integrated to them; strain steps from
    the PDE's segments are applied at their times. The run (:attr:`run`, a
    :class:`~hgchan.channel.integrator.ChunkedRun`) keeps the per-step summary (one row
    per ``min_spacing`` tau and the events' rows, when that is set) and the event log of
    everything it integrated.
    """

    name = "hgchan-rodas"

    def __init__(self, pde_: TwoGelPDE, *, rtol: float = 1e-5, atol: float = 1e-8,
                 max_steps: int | None = None, merge_tol: float = 1e-9, seed: int = 0,
                 solver_params: np.ndarray | None = None, min_spacing: float = 0.0,
                 **kwargs: Any):
        super().__init__(pde_, **kwargs)
        self.min_spacing = float(min_spacing)  # the run's record spacing (ChunkedRun)
        self.rtol, self.atol = rtol, atol
        self.max_steps = max_steps
        self.merge_tol = merge_tol
        self.seed = int(seed)
        # parameters F_BAND .. F_NOISEDT (switching band, sliding window, noise)
        n_extra = fk.N_FULL_PARAMS - fk.N_RATE_PARAMS
        self.solver_params = (np.zeros(n_extra) if solver_params is None
                              else np.asarray(solver_params, dtype=float)[-n_extra:])
        self.run: Any = None

    def start(self, state: pde.FieldCollection, dt: float = 1e-4) -> Any:
        """The :class:`~hgchan.channel.integrator.ChunkedRun` of this state (created once)."""
        from hgchan.channel.integrator import ChunkedRun

        if self.run is None:
            data = state.data
            nc = data.shape[1]
            p = np.concatenate([data[3, AUX_PARAMS:AUX_PARAMS + fk.N_RATE_PARAMS],
                                self.solver_params])
            modes = data[3, AUX_MODE1:AUX_MODE2 + 1].astype(np.int64)
            y = np.empty(3 * nc + 2)
            pack_state(data, y)
            self.run = ChunkedRun(
                fk.advance, y, p, modes, fk.workspace(y.size, nc // 3), self.pde.segments,
                rec_width=fk.N_SUMMARY, h0=dt, rtol=self.rtol, atol=self.atol,
                merge_tol=self.merge_tol, noise_dt=float(p[fk.F_NOISEDT]), hmin=1e-13,
                record=True, jumps=False,
                noisy=p[fk.F_NOISE] > 0, seed=self.seed, max_steps=self.max_steps,
                min_spacing=self.min_spacing,
                rhs_per_step=5, rhs_per_jacobian=3,  # f(y0) (stage 1 reuses it), the a1, a2 columns
                kernel_name="the full-model kernel", what="the full model")
        return self.run

    def write_back(self, state: pde.FieldCollection) -> None:
        """Copy the run's state (amounts, interfaces, modes, strain) into ``state``."""
        run = self.run
        data = state.data
        nc = data.shape[1]
        y = run.y
        data[0] = y[0:3 * nc:3]
        data[1] = y[1:3 * nc:3]
        data[2] = y[2:3 * nc:3]
        data[3, AUX_A1], data[3, AUX_A2] = y[3 * nc], y[3 * nc + 1]
        data[3, AUX_MODE1], data[3, AUX_MODE2] = run.modes
        data[3, AUX_PARAMS:AUX_PARAMS + fk.N_RATE_PARAMS] = run.p[:fk.N_RATE_PARAMS]

    def make_stepper(self, state: pde.FieldCollection, dt: float | None = None):
        run = self.start(state, dt or 1e-4)
        self.info["steps"] = 0

        def stepper(state: pde.FieldCollection, t_start: float, t_end: float) -> float:
            from hgchan.channel import _rodas as core

            while run.t < t_end:
                result = run.step_chunk(t_end)
                if result != core.MORE:
                    break
            self.write_back(state)
            self.info["steps"] = run.counters["steps"]
            return run.t

        return stepper


stamp_cached(globals())  # recompiled when any kernel source changes (see _cache)
