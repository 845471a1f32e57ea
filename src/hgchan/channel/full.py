r"""The full channel: two poroelastic gels with moving boundaries and the water gap.

docs/design.md §2 on py-pde's abstractions (:mod:`hgchan.channel._pde_model`) with hgchan's
stiff event-locating solver (:mod:`hgchan.channel._full_kernel`). This module itself does
not import py-pde: that happens when a full-model scene is transmitted.

How a strain step acts on gel 2 (the paper leaves it open): the step is *undrained*. Water
and polymer cannot move instantly, so at the switch gel 2 keeps its polymer fraction and
concentrations and its width scales by :math:`(1-E_{old})/(1-E_{new})` (vertical compression
at fixed lateral confinement): its polymer per unit length becomes :math:`a_0/(1-E_{new})`,
the value the reduced model's :math:`a_2 = a_0/((1-E)\Phi_2)` implies. The gel then drains
towards the new interface equilibrium :math:`\Phi_2^\pm(E_{new})` by poroelastic diffusion.
The water gap loses the width gel 2 gains, at unchanged concentration.

Switching: gel i switches when Y at its interface crosses :math:`Y^*`, with a Schmitt band
of relative width ``switch_band`` (default :math:`10^{-3}`) between the up and the down
level, so the brief re-crossing right after a gel starts to reswell does not switch it
back; crossings are events located on the exact step map.

Sliding: in some regimes (short gap, fast swelling) a reswelling gel draws in water richer
in Y, which lifts Y at its interface straight back over the threshold: a relay that would
switch thousands of times (measured on ``short-gap-full``: 5217 switches in 1000 tau with a
band of 1e-3, and the band's width as the overshoot whatever the band). A switch back within
``slide_window`` (0.05 tau) of the previous one therefore puts the gel in a *sliding* state:
its interface value follows the continuous ramp from the swollen to the deswollen value
across :math:`Y^*(1 \pm w)` (``slide_width`` w = 1e-2), the equivalent control that holds Y
at the interface at the threshold, until Y leaves the ramp (an event), when the gel takes
the state on that side.

Record: a quiet run keeps a summary row (:data:`~hgchan.channel._full_kernel.N_SUMMARY`
columns) at every accepted step, about 1-4 per tau. A noisy run takes thousands of steps
per tau (docs/design.md §3.2: the error control resolves the decay of every cell's kick)
and keeps a row every :data:`NOISY_SPACING` tau only (:class:`~hgchan.channel.integrator.
ChunkedRun`'s ``min_spacing``: the first row in each bin of that width), with every row at
an event (switch, slide) and at a strain step, and the last one. Why that loses nothing the
receivers measure:

* the kicks act on X and Y only, never on the polymer or the interfaces, so between two
  events a gel's width is a deterministic, smooth function of time (the poroelastic drain
  towards the mode's :math:`\Phi_{eq}`); the noise enters the width through the switch times,
  whose rows are all kept (and while a gel slides, through Y at its interface: slide-in
  and slide-out are events too, ~2e-3 tau apart in the runs measured below);
* a receiver reads a crossing of a level by the width by linear interpolation between rows.
  On a monotone piece the crossing lies between the same two kept rows in both records, so
  it moves by at most their spacing, :math:`\Delta + h \le 0.02` tau (h <= ``noise_dt``);
  a period, the difference of two crossings, by at most 0.04 tau. Where the piece is smooth
  the shift is :math:`\Delta^2 |a''| / (8 |a'|)`. Right after a switch the drain is a
  diffusive layer, :math:`a - a_s \propto \sqrt{\tau - \tau_s}` (measured :math:`a = 1 -
  0.48\sqrt{\tau - \tau_s}` on paper-send-signal-full), where :math:`a''/a' = -1/(2x)` at x
  after the switch: the shift is :math:`\approx \Delta^2 / (16 x)`, 6e-5 tau at that
  scene's midpoint crossing (x ~ 0.1 tau), 4.5e-4 tau at short-gap-full's (Da = 0.1, x ~
  0.015 tau);
* the shortest full-model period is ~130 tau (``short-gap-full``; the paper's reduced
  scene's is 32.5 tau), > 3000 rows per period, and the noisy sensor's frames
  (:data:`~hgchan.receiver.sensor.NOISE_FRAME`, 0.05 tau) are 5 rows apart.

Measured (short-gap-full, X0 = 1, Y0 = 4, 8 cells, ``chemical_noise = 0.01``, 300 tau,
seeds 1 and 2, every step recorded and the kept rows picked from it): the kept record
holds 30 016 of 1.37e6 rows; the width's midpoint crossings move by 1e-4 to 6.2e-4 tau,
the periods between them by 7.6e-5 and 2.8e-5 tau, the zero-crossing receiver's crossing
(its running mean moves too) by 1.1e-4 and 3.4e-3 tau. The noise itself moves the period
(reswell to reswell) to 135.46 and 133.82 tau against the quiet 134.46: a spread of 1.6
tau, 400 times the largest shift. tests/channel/test_full.py checks the selection and the
bound on one noisy run of 1 tau.
"""

from __future__ import annotations

import sys
from typing import TYPE_CHECKING, Any, Callable

import numpy as np

from hgchan.channel.base import EVENT_KINDS, Channel, ChannelTrace, EventLog, strain_segments
from hgchan.errors import InputError, Interrupted, NumericalError
from hgchan.physics.compression import compressed_polymer_fraction

if TYPE_CHECKING:
    from hgchan.scenes import Scene
    from hgchan.transmitter import StrainSchedule

__all__ = ["FullChannel", "Interrupted"]


MIN_CELLS, MAX_CELLS = 8, 5000
#: tau between the ordinary rows a noisy full-model run keeps (module docstring, Record):
#: at most ``1 / NOISY_SPACING`` rows per tau, plus the events
NOISY_SPACING = 0.01


#: a noisy run estimated at more CPU seconds than this says so before it starts
ANNOUNCE_AFTER = 30.0
_announced: set[str] = set()


def record_spacing_of(option: float | None, noise: float) -> float:
    """tau between the ordinary rows a full-model run keeps: ``option`` when given (>= 0,
    else InputError on ``record_spacing``), else :data:`NOISY_SPACING` with chemical noise
    and 0 (every step) without (module docstring, Record).

    >>> record_spacing_of(None, 0.01), record_spacing_of(None, 0.0), record_spacing_of(0, 0.01)
    (0.01, 0.0, 0.0)
    """
    if option is None:
        return NOISY_SPACING if noise > 0 else 0.0
    if isinstance(option, bool) or not isinstance(option, (int, float)) or not option >= 0:
        raise InputError("record_spacing", option, "must be >= 0 (0: every step)")
    return float(option)


def check_full_run(channel: Channel, duration: float, columns: int, *, gels: int) -> None:
    """Before a full-model run (:class:`FullChannel`, the row model): refuse one whose
    record (the rows it keeps: :func:`hgchan.budget.full_rows_per_tau`) or, with chemical
    noise, whose step count would exceed a limit (exit 2, naming the field), and say what
    a long noisy one will roughly cost (one status line on stderr, as for compiling)."""
    from hgchan import budget

    physics = getattr(channel.scene, "physics", channel.scene)
    spacing = channel.record_spacing  # type: ignore[attr-defined]
    cells, rtol = channel.cells, channel.rtol  # type: ignore[attr-defined]
    per_tau = budget.full_rows_per_tau(rtol, gels, spacing, budget.scene_speed(channel.scene))
    need = channel.check_budget(duration, columns, rtol=rtol, gels=gels, per_tau=per_tau)
    sigma = float(physics.chemical_noise)
    if sigma <= 0:
        return
    what = f"the {channel.name} model"
    steps_per_tau = budget.noisy_steps_per_tau(sigma, cells, float(physics.Da))
    steps, seconds = budget.check_steps(duration, steps_per_tau, what=what, cells=cells,
                                        gels=gels)
    line = (f"chemical noise on {what}: about {steps:.2g} steps ({steps_per_tau:.2g} per "
            f"tau over {duration:.4g} tau, {cells} cells per subdomain), roughly "
            f"{budget.duration_text(seconds)} of CPU; keeping a row every {spacing:g} tau "
            f"(~{budget.human(need)})")
    if seconds >= ANNOUNCE_AFTER and line not in _announced:
        _announced.add(line)  # once per process (a sweep's cells repeat it)
        sys.stderr.write(line + "\n")
        sys.stderr.flush()


def check_cells(cells: Any) -> int:
    """``cells`` per subdomain if it is an integer in [8, 5000], else InputError on it."""
    if isinstance(cells, bool) or not isinstance(cells, (int, np.integer)) \
            or not MIN_CELLS <= int(cells) <= MAX_CELLS:
        raise InputError("cells", cells,
                         f"must lie in [{MIN_CELLS}, {MAX_CELLS}] per subdomain")
    return int(cells)


class FullChannel(Channel):
    """Resolved gels and water, moving interfaces (module docstring).

    Args:
        scene: a scene with ``gel_interior = "resolved"``, ``swelling = "poroelastic"``,
            ``water = "diffusive"``.
        cells: cells per subdomain (gel 1, water, gel 2), at least 8.
        rtol, atol: local error tolerances (atol on concentrations).
        switch_band: relative Schmitt band of the threshold switch.
        slide_width: relative half-width of the response ramp of a sliding gel.
        slide_window: a switch back within this time of the previous one starts sliding.
        noise_dt: largest step with chemical noise on (operator split, strong order 1/2 (Euler-Maruyama)).
        snapshot_dt: keep the full profiles every this many tau (0: none).
        record_spacing: tau between the summary rows kept (events' rows are all kept; 0:
            every step; default :data:`NOISY_SPACING` with chemical noise, else 0).
        chunk: tau integrated between progress reports (Ctrl-C is checked between chunks).
        progress: ``callback(t, t_end)`` after each chunk.
    """

    name = "full"

    def __init__(self, scene: Scene, *, cells: int = 24, rtol: float = 1e-5,
                 atol: float = 1e-8, max_steps: int | None = None, merge_tol: float = 1e-9,
                 switch_band: float = 1e-3, slide_width: float = 1e-2,
                 slide_window: float = 0.05, snapshot_dt: float = 0.0, chunk: float = 50.0,
                 noise_dt: float = 0.01,
                 record_spacing: float | None = None,
                 progress: Callable[[float, float], None] | None = None, **options: Any):
        super().__init__(scene, **options)
        check_cells(cells)
        from hgchan.budget import check_rtol

        check_rtol(rtol)
        if not 0 <= switch_band < 0.5:
            raise InputError("switch_band", switch_band, "must lie in [0, 0.5)")
        self.cells = int(cells)
        self.rtol, self.atol = float(rtol), float(atol)
        self.max_steps = None if max_steps is None else int(max_steps)
        self.merge_tol = float(merge_tol)
        self.switch_band = float(switch_band)
        if not switch_band < slide_width < 0.5:
            raise InputError("slide_width", slide_width,
                             f"must lie in (switch_band = {switch_band:g}, 0.5)")
        self.slide_width = float(slide_width)
        self.slide_window = float(slide_window)
        if not noise_dt > 0:
            raise InputError("noise_dt", noise_dt, "must be positive")
        self.noise_dt = float(noise_dt)
        self.snapshot_dt = float(snapshot_dt)
        self.chunk = float(chunk)
        self.progress = progress
        record_spacing_of(record_spacing, 0.0)  # checked now, used by record_spacing
        self._record_spacing = record_spacing

    @classmethod
    def supports(cls, scene: Scene) -> str | None:
        from hgchan.effects import unsupported

        return unsupported(scene, cls.name)

    @classmethod
    def cost(cls) -> float:
        return 100.0

    @property
    def record_spacing(self) -> float:
        """tau between the ordinary rows kept: :data:`NOISY_SPACING` with chemical noise,
        else 0 (every step; module docstring, Record)."""
        return record_spacing_of(self._record_spacing, self.scene.chemical_noise)

    def parameters(self, strain: float = 0.0) -> np.ndarray:
        from hgchan.channel import _full_kernel as fk

        s = self.scene
        p = np.zeros(fk.N_FULL_PARAMS)
        p[fk.F_A], p[fk.F_B], p[fk.F_YS] = s.A, s.B, s.Y_star
        p[fk.F_K1], p[fk.F_K2], p[fk.F_PHIINF] = s.kappa1, s.kappa2, s.Phi_inf
        p[fk.F_PHI2LO] = compressed_polymer_fraction(strain, 1.0, s.m)
        p[fk.F_PHI2HI] = compressed_polymer_fraction(strain, s.Phi_inf, s.m)
        p[fk.F_E] = strain
        p[fk.F_RATELAW] = 0.0 if s.rate_law == "linear" else 1.0
        p[fk.F_DG] = 1.0 / s.Da
        p[fk.F_DW] = s.ell ** 2 / (s.delta * s.Da)
        p[fk.F_ELL] = s.ell
        p[fk.F_N] = self.cells
        p[fk.F_ADVECT] = 1.0 if s.advection else 0.0
        p[fk.F_CATWATER] = 1.0 if s.catalyst_in_water else 0.0
        p[fk.F_BAND] = self.switch_band
        p[fk.F_SLIDEW] = self.slide_width
        p[fk.F_SLIDEWIN] = self.slide_window
        p[fk.F_NOISE] = s.chemical_noise
        p[fk.F_NOISEDT] = self.noise_dt
        return p

    def initial_state(self, strain: float) -> np.ndarray:
        """Both gels swollen at equilibrium (gel 2 at the first strain), X0 and Y0 everywhere."""
        s = self.scene
        n = self.cells
        phi2 = compressed_polymer_fraction(strain, 1.0, s.m)
        a1 = 1.0
        a2 = 1.0 / ((1.0 - strain) * phi2)
        if a1 + a2 >= s.ell:
            raise InputError("ell", s.ell, f"is too short for gel widths {a1:g} + {a2:.3g}")
        dx = np.concatenate([np.full(n, a1 / n), np.full(n, (s.ell - a1 - a2) / n),
                             np.full(n, a2 / n)])
        phi = np.concatenate([np.ones(n), np.zeros(n), np.full(n, phi2)])
        y = np.empty(9 * n + 2)
        y[0:9 * n:3] = s.X0 * dx
        y[1:9 * n:3] = s.Y0 * dx
        y[2:9 * n:3] = phi * dx
        y[9 * n], y[9 * n + 1] = a1, a2
        return y

    def transmit(self, schedule: StrainSchedule) -> ChannelTrace:
        from hgchan.channel._ahead import compiling_ahead
        from hgchan.channel.integrator import preparing

        s = self.scene
        what = f"scene {s.name!r}, full model"
        with preparing(schedule.duration, what):
            from hgchan.channel import _full_kernel as fk
        check_full_run(self, schedule.duration, fk.N_SUMMARY, gels=2)
        entry = fk.advance_noisy if s.chemical_noise > 0 else fk.advance
        # on a first run, a helper process compiles part of the kernel meanwhile (_ahead);
        # started before py-pde is imported, for the head start
        with compiling_ahead(fk, entry):
            return self._transmit(schedule, what)

    def _transmit(self, schedule: StrainSchedule, what: str) -> ChannelTrace:
        from hgchan.channel import _full_kernel as fk
        from hgchan.channel.integrator import FAILURES, preparing

        s = self.scene
        with preparing(schedule.duration, what):  # importing py-pde, loading the kernels
            from hgchan.channel import _pde_model as pm

            segments = strain_segments(s, schedule)
            levels = segments[1]
            E0 = float(levels[0])
            p = self.parameters(E0)
            grid = pm.make_grid(self.cells)
            state = pm.make_state(grid, self.initial_state(E0), np.zeros(2), p)
            eq = pm.TwoGelPDE(segments)
            solver = pm.RodasEventSolver(eq, rtol=self.rtol, atol=self.atol,
                                         max_steps=self.max_steps, merge_tol=self.merge_tol,
                                         seed=s.seed, solver_params=p[fk.N_RATE_PARAMS:],
                                         min_spacing=self.record_spacing)
            run = solver.start(state, dt=1e-4)
            t_end = schedule.duration
            stops = np.arange(self.chunk, t_end, self.chunk) if self.chunk > 0 else np.empty(0)
            snap_t: list[float] = []
            snaps: list[np.ndarray] = []
            if self.snapshot_dt > 0:
                snap_times = np.arange(0.0, t_end, self.snapshot_dt)
                stops = np.union1d(stops, snap_times[snap_times > 0])
                snap_t.append(0.0)
                snaps.append(run.y.copy())

        def on_stop(t: float) -> None:
            if self.snapshot_dt > 0 and np.isclose(t / self.snapshot_dt,
                                                   round(t / self.snapshot_dt)):
                snap_t.append(t)
                snaps.append(run.y.copy())

        ok = run.run(stops=stops, on_stop=on_stop, progress=self.progress, what=what)
        if not ok:
            raise NumericalError(s.name, run.fail_time, self._variable_name(run.fail_variable),
                                 FAILURES[run.status])
        solver.write_back(state)
        summary = run.trace_rows()
        ev_t, ev_i = run.events()
        events = EventLog(t=ev_t, gel=ev_i[:, 0].copy(),
                          kind=np.array([EVENT_KINDS[int(c)] for c in ev_i[:, 1]],
                                        dtype=object),
                          merged=ev_i[:, 2].astype(bool))
        stats = {**run.counters, "wall_time": run.wall, "rtol": self.rtol, "atol": self.atol,
                 "cells": self.cells, "rows": summary.shape[0], "rows_computed": run.rows_seen,
                 "record_spacing": self.record_spacing}
        ntot = 9 * self.cells + 2
        return ChannelTrace(
            scene=s.name, model=self.name, t=summary[:, fk.S_T].copy(),
            X=summary[:, [fk.S_X1, fk.S_X2]].copy(), Y=summary[:, [fk.S_Y1, fk.S_Y2]].copy(),
            Phi=summary[:, [fk.S_PHI1, fk.S_PHI2]].copy(),
            width=summary[:, [fk.S_A1, fk.S_A2]].copy(), strain=summary[:, fk.S_E].copy(),
            events=events, stats=stats,
            extra={"Y_walls": summary[:, [fk.S_Y0, fk.S_YL]].copy(),
                   "Y_interfaces": summary[:, [fk.S_YI1, fk.S_YI2]].copy(),
                   "snapshot_t": np.array(snap_t),
                   "snapshots": np.array(snaps) if snaps else np.empty((0, ntot)),
                   "cells": self.cells})

    def _variable_name(self, var: int) -> str:
        n = self.cells
        if var < 0:
            return "state"
        if var >= 9 * n:
            return ("a1", "a2")[min(var - 9 * n, 1)]
        cell, comp = divmod(var, 3)
        region = ("gel 1", "water", "gel 2")[min(cell // n, 2)]
        return f"{('X', 'Y', 'Phi')[comp]} in {region} cell {cell % n}"

    def profiles(self, trace: ChannelTrace, k: int) -> dict[str, np.ndarray]:
        """Cell-centre profiles ``x, X, Y, Phi`` (Phi nan in the water) of snapshot ``k``."""
        y = trace.extra["snapshots"][k]
        n = self.cells
        a1, a2 = y[9 * n], y[9 * n + 1]
        ell = self.scene.ell
        edges = np.concatenate([np.linspace(0, a1, n + 1), np.linspace(a1, ell - a2, n + 1)[1:],
                                np.linspace(ell - a2, ell, n + 1)[1:]])
        dx = np.diff(edges)
        phi = y[2:9 * n:3] / dx
        phi[n:2 * n] = np.nan
        return {"x": 0.5 * (edges[1:] + edges[:-1]), "X": y[0:9 * n:3] / dx,
                "Y": y[1:9 * n:3] / dx, "Phi": phi}
