r"""The full model of N gels in a row: poroelastic gels, moving interfaces, diffusive water.

docs/networks.md §9. A network scene with ``topology = "row"`` and the full model's fields
(``gel_interior = "resolved"``, ``swelling = "poroelastic"``, ``water = "diffusive"``) is
the 1-D container gel | water | gel | ... | gel, :math:`2N - 1` subdomains, front-fixed
(the equations are in :mod:`hgchan.channel._full_row_kernel`), on py-pde's objects
(:mod:`hgchan.channel._row_pde`: the state as fields on the reference grid, the PDE's
evolution rate) and hgchan's compiled RODAS4 solver. The two-gel full model
(:class:`~hgchan.channel.full.FullChannel`) is the row of two, to the last bit.

Geometry: the gels are placed by ``position`` (each gel's left edge, in units of the
swollen width :math:`a_0`). The walls are at the first gel's left edge and at the last
gel's right edge (``position + 1``); the end gels stay against their walls, an interior
gel starts centred on ``position + 1/2``. A held gel starts at its compressed width
:math:`a_0/((1-E)\Phi^-(E))`. The scene's ``ell`` sets the water's diffusivity
:math:`\ell^2/(\delta\,Da)`, as in the two-gel model (where it is also the container's
length); the gaps come from the positions.

Gels: free gels switch at :math:`Y^*` with the Schmitt band, held gels (senders, relays)
follow their strain schedules with the compression law's :math:`\Phi^\mp(E)`, and a strain
step is undrained, as for gel 2 of the two-gel model; sliding as there. An interior gel
switches on the mean of Y at its two interfaces. Chemical noise as in the two-gel model: a
chemical Langevin kick of every gel cell (and water cell with the catalyst in the water),
:math:`\sigma/\sqrt{\Delta x}`, after each step, the step capped at ``noise_dt``, seeded
by the scene's ``seed``; a row of two draws the two-gel model's numbers in its order.
Not implemented: topologies other than a row.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Callable, ClassVar, Mapping

import numpy as np

from hgchan.channel.base import EVENT_KINDS, Channel, ChannelTrace, EventLog
from hgchan.channel.full import check_cells, check_full_run, record_spacing_of
from hgchan.errors import InputError, NumericalError
from hgchan.physics.compression import compressed_polymer_fraction

if TYPE_CHECKING:
    from hgchan.network.scene import NetworkScene
    from hgchan.transmitter import StrainSchedule

__all__ = ["FullRowChannel"]


class FullRowChannel(Channel):
    r"""N resolved gels and the water between them in a row, moving interfaces.

    .. math::

        \partial_\tau c + q\,\partial_x c = \kappa_g \rho(\Phi) R_c
            + \tfrac{1}{Da}\partial_x^2 c\ \text{(gel g)},\qquad
        \partial_\tau c = \tfrac{\ell^2}{\delta\,Da}\,\partial_x^2 c\ \text{(water)},\qquad
        \partial_\tau \Phi = \tfrac{1}{Da}\,\partial_x^2\Phi,\qquad
        \dot x_j = -\frac{\partial_x \Phi}{Da\,\Phi_{eq}}\Big|_{x_j}.

    Args:
        scene: a :class:`~hgchan.network.scene.NetworkScene` (row, full-model fields).
        cells: cells per subdomain (each gel and each gap), at least 8.
        rtol, atol, merge_tol, switch_band, slide_width, slide_window, chunk, progress,
            max_steps, noise_dt, record_spacing: as for
            :class:`~hgchan.channel.full.FullChannel`.
    """

    name = "full-row"
    networks: ClassVar[bool] = True

    def __init__(self, scene: NetworkScene, *, cells: int = 12, rtol: float = 1e-5,
                 atol: float = 1e-8, max_steps: int | None = None, merge_tol: float = 1e-9,
                 switch_band: float = 1e-3, slide_width: float = 1e-2,
                 slide_window: float = 0.05, chunk: float = 50.0, noise_dt: float = 0.01,
                 record_spacing: float | None = None,
                 progress: Callable[[float, float], None] | None = None, **options: Any):
        super().__init__(scene, **options)  # type: ignore[arg-type]
        from hgchan.network.scene import row_refusal

        found = row_refusal(scene)
        if found is not None:
            raise InputError(*found)
        from hgchan.budget import check_rtol

        self.cells = check_cells(cells)
        check_rtol(rtol)
        if not atol > 0:
            raise InputError("atol", atol, "must be positive")
        if not 0 <= switch_band < 0.5:
            raise InputError("switch_band", switch_band, "must lie in [0, 0.5)")
        if not switch_band < slide_width < 0.5:
            raise InputError("slide_width", slide_width,
                             f"must lie in (switch_band = {switch_band:g}, 0.5)")
        if not chunk > 0:
            raise InputError("chunk", chunk, "must be positive")
        if not noise_dt > 0:
            raise InputError("noise_dt", noise_dt, "must be positive")
        self.noise_dt = float(noise_dt)
        self.rtol, self.atol = float(rtol), float(atol)
        self.max_steps = None if max_steps is None else int(max_steps)
        self.merge_tol, self.switch_band = float(merge_tol), float(switch_band)
        self.slide_width, self.slide_window = float(slide_width), float(slide_window)
        self.chunk = float(chunk)
        self.progress = progress
        record_spacing_of(record_spacing, 0.0)  # checked now, used by record_spacing
        self._record_spacing = record_spacing

    @classmethod
    def supports(cls, scene: Any) -> str | None:
        if not getattr(scene, "is_network", False):
            return "not a network scene (two gels: the full model)"
        from hgchan.network.scene import row_refusal

        found = row_refusal(scene)
        if found is None:
            return None
        field, value, why = found
        return f"{field} = {value!r} {why}"

    @classmethod
    def cost(cls) -> float:
        return 100.0

    @property
    def record_spacing(self) -> float:
        """tau between the ordinary rows kept, as for the two-gel model
        (:func:`~hgchan.channel.full.record_spacing_of`)."""
        return record_spacing_of(self._record_spacing, self.scene.physics.chemical_noise)

    # ------------------------------------------------------------------ geometry
    @property
    def order(self) -> np.ndarray:
        """Scene indices of the gels from left to right."""
        return np.array(sorted(range(self.scene.n), key=lambda i: self.scene.gels[i].position),
                        dtype=np.int64)

    def length(self) -> float:
        """Container length: the first gel's left edge to the last gel's right edge."""
        pos = [self.scene.gels[i].position for i in self.order]
        return float(pos[-1] + 1.0 - pos[0])

    def initial_state(self, strains: np.ndarray) -> np.ndarray:
        """Every gel swollen at equilibrium (held gels at their first strain ``strains[u]``,
        left to right), the scene's X0, Y0 everywhere."""
        net, s = self.scene, self.scene.physics
        order = self.order
        N, n = net.n, self.cells
        L = self.length()
        x0 = net.gels[order[0]].position
        widths = np.array([1.0 / ((1.0 - strains[u]) * compressed_polymer_fraction(
            strains[u], 1.0, s.m)) if net.gels[order[u]].held else 1.0 for u in range(N)])
        lefts = np.empty(N)
        for u in range(N):
            if u == 0:
                lefts[u] = 0.0
            elif u == N - 1:
                lefts[u] = L - widths[u]
            else:
                lefts[u] = net.gels[order[u]].position - x0 + 0.5 - 0.5 * widths[u]
        nd = 2 * N - 1
        y = np.empty(3 * n * nd + 2 * N - 2)
        g0 = 3 * n * nd
        y[g0:g0 + N] = widths
        y[g0 + N:] = lefts[1:N - 1]
        for d in range(nd):
            u = d // 2
            if d % 2 == 0:
                width = widths[u]
                phi = 1.0 if not net.gels[order[u]].held else compressed_polymer_fraction(
                    strains[u], 1.0, s.m)
            else:  # the expressions of the two-gel model's gap for two gels
                lft = lefts[u] + widths[u]
                width = (L - lft) - widths[N - 1] if u == N - 2 else lefts[u + 1] - lft
                phi = 0.0
                if not width > 0:
                    k = int(order[u + 1])
                    raise InputError(f"gels[{k}].position", net.gels[k].position,
                                     f"leaves no water between {net.gels[order[u]].name!r} "
                                     f"and {net.gels[k].name!r} at their starting widths")
            dx = width / n
            block = np.empty((n, 3))
            block[:, 0] = s.X0 * dx
            block[:, 1] = s.Y0 * dx
            block[:, 2] = phi * dx
            y[3 * d * n:3 * (d + 1) * n] = block.ravel()
        return y

    def parameters(self, strains: np.ndarray) -> np.ndarray:
        from hgchan.channel import _full_row_kernel as rk

        net, s = self.scene, self.scene.physics
        N = net.n
        p = np.zeros(rk.N_SCALARS + rk.N_PER_GEL * N)
        p[rk.P_A], p[rk.P_B], p[rk.P_YS] = s.A, s.B, s.Y_star
        p[rk.P_RATELAW] = 0.0 if s.rate_law == "linear" else 1.0
        p[rk.P_DG] = 1.0 / s.Da
        p[rk.P_DW] = s.ell ** 2 / (s.delta * s.Da)
        p[rk.P_L] = self.length()
        p[rk.P_N] = self.cells
        p[rk.P_NG] = N
        p[rk.P_ADVECT] = 1.0 if s.advection else 0.0
        p[rk.P_CATWATER] = 1.0 if s.catalyst_in_water else 0.0
        p[rk.P_SLIDEW] = self.slide_width
        p[rk.P_BAND] = self.switch_band
        p[rk.P_SLIDEWIN] = self.slide_window
        p[rk.P_NOISE] = s.chemical_noise
        for u, i in enumerate(self.order):
            base = rk.N_SCALARS + rk.N_PER_GEL * u
            p[base + rk.G_KAPPA] = net.gels[i].kappa
            p[base + rk.G_E] = strains[u]
        return p

    def tables(self, strain: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per merged segment and gel (left to right): strain, Phi_eq swollen and deswollen."""
        net, s = self.scene, self.scene.physics
        order = self.order
        seg_E = strain[:, order].copy()
        lo = np.ones_like(seg_E)
        hi = np.full_like(seg_E, s.Phi_inf)
        cache: dict[float, tuple[float, float]] = {}
        for u, i in enumerate(order):
            if not net.gels[i].held:
                continue
            for k, E in enumerate(seg_E[:, u]):
                E = float(E)
                if E not in cache:
                    cache[E] = (compressed_polymer_fraction(E, 1.0, s.m),
                                compressed_polymer_fraction(E, s.Phi_inf, s.m))
                lo[k, u], hi[k, u] = cache[E]
        return seg_E, lo, hi

    # ------------------------------------------------------------------ running
    def transmit(self, schedules: Mapping[int, StrainSchedule] | StrainSchedule
                 ) -> ChannelTrace:
        """Simulate the row driven by the held gels' schedules (gel index -> schedule; a
        single schedule drives the first sender)."""
        from hgchan.channel.integrator import preparing
        from hgchan.channel.network import NetworkChannel
        from hgchan.transmitter import StrainSchedule as _Schedule

        net = self.scene
        if isinstance(schedules, _Schedule):
            schedules = {net.senders[0]: schedules}
        times, strain = NetworkChannel.segments(self, schedules)  # type: ignore[arg-type]
        t_end = float(times[-1])
        what = f"scene {net.name!r}, full row model ({net.n} gels)"
        with preparing(t_end, what):
            from hgchan.channel import _full_row_kernel as rk
        check_full_run(self, t_end - float(times[0]), 1 + rk.N_ROW * net.n, gels=net.n)
        from hgchan.channel._ahead import compiling_ahead

        # on a first run, a helper process compiles part of the kernel meanwhile (_ahead);
        # started before py-pde is imported, for the head start
        entry = rk.advance_noisy if net.physics.chemical_noise > 0 else rk.advance
        with compiling_ahead(rk, entry):
            return self._transmit(times, strain, what)

    def _transmit(self, times: np.ndarray, strain: np.ndarray, what: str) -> ChannelTrace:
        from hgchan.channel import _full_row_kernel as rk
        from hgchan.channel.integrator import FAILURES, ChunkedRun, preparing

        net = self.scene
        t_end = float(times[-1])
        with preparing(t_end, what):  # importing py-pde, loading the kernel
            from hgchan.channel import _row_pde as rp

            seg_E, lo, hi = self.tables(strain)
            p = self.parameters(seg_E[0])
            state = rp.make_state(rp.make_grid(self.cells, net.n),
                                  self.initial_state(seg_E[0]), net.n)
            eq = rp.RowPDE(p, np.zeros(net.n, dtype=np.int64), net.n)
            y0 = rp.pack(state.data, net.n)
            ws = rk.workspace(self.cells, net.n, (seg_E, lo, hi))
            nseg = seg_E.shape[0]
            segments = (times, np.arange(nseg, dtype=float), np.zeros(nseg), np.zeros(nseg))
            run = ChunkedRun(rk.advance, y0, p, np.zeros(net.n, dtype=np.int64), ws, segments,
                             rec_width=1 + rk.N_ROW * net.n, h0=1e-4, rtol=self.rtol,
                             atol=self.atol, merge_tol=self.merge_tol, hmin=1e-13,
                             record=True, jumps=False, max_steps=self.max_steps,
                             rhs_per_step=5, rhs_per_jacobian=1 + 2 * net.n - 2,
                             noisy=net.physics.chemical_noise > 0, seed=net.physics.seed,
                             noise_dt=self.noise_dt, min_spacing=self.record_spacing,
                             kernel_name=f"the full row kernel ({net.n} gels)",
                             what=f"scene {net.name!r}, the full row model")
            stops = np.arange(float(times[0]) + self.chunk, t_end, self.chunk)
        ok = run.run(stops=stops, progress=self.progress, what=what)
        if not ok:
            raise NumericalError(net.name, run.fail_time,
                                 self.variable_name(run.fail_variable, run.status),
                                 FAILURES[run.status])
        rp.unpack(run.y, state.data, net.n)  # the final state, as py-pde fields
        eq.modes[:] = run.modes
        eq.p[:] = run.p
        return self._trace(run, times, strain, state, eq)

    def variable_name(self, var: int, status: int = 0) -> str:
        """What the kernel's failing variable ``var`` is, in the scene's names."""
        from hgchan.channel import _rodas as core

        net = self.scene
        names = [net.gels[i].name for i in self.order]
        N, n = net.n, self.cells
        if status == core.FAIL_CHATTER and 0 <= var < N:
            return f"Y at gel {names[var]!r}'s interface"
        if var < 0:
            return "state"
        g0 = 3 * n * (2 * N - 1)
        if var >= g0:
            r = var - g0
            return (f"width of gel {names[r]!r}" if r < N
                    else f"left edge of gel {names[r - N + 1]!r}")
        cell, comp = divmod(var, 3)
        d = cell // n
        region = (f"gel {names[d // 2]!r}" if d % 2 == 0
                  else f"the water between {names[d // 2]!r} and {names[d // 2 + 1]!r}")
        return f"{('X', 'Y', 'Phi')[comp]} in {region} cell {cell % n}"

    def _trace(self, run: Any, times: np.ndarray, strain: np.ndarray, state: Any,
               eq: Any) -> ChannelTrace:
        from hgchan.channel import _full_row_kernel as rk

        net = self.scene
        N = net.n
        order = self.order
        rows = run.trace_rows()
        per = rows[:, 1:].reshape(rows.shape[0], N, rk.N_ROW)
        cols = np.argsort(order)  # scene gel i is kernel gel cols[i]
        pick = per[:, cols, :]
        ev_t, ev_i = run.events()
        gel = order[ev_i[:, 0]] if ev_i.size else np.empty(0, dtype=np.int64)
        kinds = [EVENT_KINDS[int(c)] for c in ev_i[:, 1]]
        events = with_strain_steps(times, strain, ev_t, gel, kinds, ev_i[:, 2].astype(bool))
        stats = {**run.counters, "wall_time": run.wall, "rtol": self.rtol, "atol": self.atol,
                 "cells": self.cells, "kernel": "full-row",
                 "unknowns": int(run.y.size), "rows": rows.shape[0],
                 "rows_computed": run.rows_seen, "record_spacing": self.record_spacing}
        return ChannelTrace(
            scene=net.name, model=self.name, t=rows[:, 0].copy(),
            X=pick[:, :, rk.R_X].copy(), Y=pick[:, :, rk.R_Y].copy(),
            Phi=pick[:, :, rk.R_PHI].copy(), width=pick[:, :, rk.R_WIDTH].copy(),
            strain=pick[:, :, rk.R_E].copy(), events=events, stats=stats,
            extra={"names": net.names, "kernel": "full-row", "cells": self.cells,
                   "Y_switch": pick[:, :, rk.R_YSW].copy(), "state": state, "pde": eq,
                   "order": order, "length": self.length()})


def with_strain_steps(times: np.ndarray, strain: np.ndarray, ev_t: np.ndarray,
                      gel: np.ndarray, kinds: list[str], merged: np.ndarray) -> EventLog:
    """The kernel's events and a ``strain`` event wherever a gel's strain changes between
    merged segments (``strain[segment, gel]`` in scene order), in time order."""
    seg, g = np.nonzero(np.diff(strain, axis=0) != 0)
    all_t = np.r_[ev_t, times[seg + 1]]
    all_g = np.r_[gel, g].astype(np.int64)
    all_k = np.array(list(kinds) + ["strain"] * seg.size, dtype=object)
    all_m = np.r_[merged, np.zeros(seg.size, dtype=bool)]
    at = np.argsort(all_t, kind="stable")
    return EventLog(t=all_t[at], gel=all_g[at], kind=all_k[at], merged=all_m[at])
