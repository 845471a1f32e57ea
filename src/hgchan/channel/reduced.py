r"""The reduced channel: two well-mixed gels coupled through quasi-static water.

docs/design.md §3. For species :math:`c \in \{X, Y\}` in gel :math:`i \ne j`,

.. math::

    \frac{dc_i}{d\tau} = \kappa_i\,\rho(\Phi_i)\,R_c(X_i, Y_i)
                         + Q_g \frac{a_0}{a_i} (c_j - c_i),
    \qquad a_1 = \frac{a_0}{\Phi_1},\quad a_2 = \frac{a_0}{(1-E)\,\Phi_2},

with :math:`\rho(\Phi) = \Phi` (``rate_law = "linear"``) or 1 (``"constant"``),
and, with ``water = "quasi-static-storage"``, the gap's inventory lumped onto the gels: the
left side becomes :math:`(a_i + g/2)\,dc_i/d\tau` with the whole gel term multiplied by
:math:`a_i` (:math:`g = \ell - a_1 - a_2`; the linear profile holds :math:`g(c_1+c_2)/2`),
:math:`Q_g = Q` (``gap = "ell"``) or :math:`Q\,\ell/(\ell - a_1 - a_2)` (``gap = "exact"``),
and the gels switching instantly at the threshold (``swelling = "instant"``) or relaxing to
the switched equilibrium at rate :math:`1/Da` (``"lumped"``: :math:`\Phi_i` join the state,
:math:`\dot\Phi_i = (\Phi_{eq,i} - \Phi_i)/Da`; a strain step then changes :math:`a_2` at
fixed :math:`\Phi_2`, undrained, as in the full model):
:math:`\Phi_1 \in \{1, \Phi_\infty\}`, :math:`\Phi_2 \in \{\Phi_2^-, \Phi_2^+\}` from the
compression law with the strain of the current slot. The right-hand side jumps at
:math:`Y_i = Y^*`; each crossing is located as an event by the integrator core
(:mod:`hgchan.channel._rodas`, RODAS4) with this model's terms
(:mod:`hgchan.channel._reduced_kernel`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from hgchan.channel.base import EVENT_KINDS, Channel, ChannelTrace, EventLog, strain_segments
from hgchan.errors import InputError, NumericalError
from hgchan.physics.compression import compressed_polymer_fraction

if TYPE_CHECKING:
    from hgchan.channel.integrator import ChunkedRun
    from hgchan.scenes import Scene
    from hgchan.transmitter import StrainSchedule

_VARIABLES = ("X1", "Y1", "X2", "Y2", "Phi1", "Phi2")


class ReducedChannel(Channel):
    """Coupled-oscillator ODE model of the two-gel channel (module docstring).

    Args:
        scene: the scene; its effects must all be the reduced model's.
        rtol, atol: local error tolerances of the RODAS4 integrator.
        max_steps: an optional bound on attempted steps (None, the default: no bound; a
            run of any length returns to Python in chunks, so Ctrl-C always works).
        merge_tol: crossings of both gels within this time are switched together.
        record: keep the full time series (False keeps only events: for sweeps;
            ``"receiver"`` keeps what the receiver needs, for long messages: the rows
            where a polymer fraction or the strain changes, so ``Phi``, ``width`` and
            ``strain`` are the full record's piecewise-linear functions exactly, jump
            pairs included, while ``X`` and ``Y`` are kept at those rows only
            (:meth:`hgchan.channel.integrator.ChunkedRun._store`; ``extra["record"]``
            says which).
        initial_state: ``(X1, Y1, X2, Y2)`` at tau = 0; default the scene's uniform X0, Y0.
        noise_dt: largest step with chemical noise on (the noise is split from the
            deterministic step, strong order 1/2 (Euler-Maruyama)); the noise is seeded by the scene's seed.
    """

    name = "reduced"

    def __init__(self, scene: Scene, *, rtol: float = 1e-5, atol: float = 1e-8,
                 max_steps: int | None = None, merge_tol: float = 1e-9, record: bool = True,
                 initial_state: Any = None, noise_dt: float = 0.01,
                 progress: Any = None, **options: Any):
        super().__init__(scene, **options)
        from hgchan.budget import check_rtol

        check_rtol(rtol)
        if not atol > 0:
            raise InputError("atol", atol, "must be positive")
        self.rtol, self.atol = float(rtol), float(atol)
        self.max_steps = None if max_steps is None else int(max_steps)
        self.merge_tol = float(merge_tol)
        if record not in (True, False, "receiver"):
            raise InputError("record", record, 'must be true, false or "receiver"')
        self.record = record if record == "receiver" else bool(record)
        if not noise_dt > 0:
            raise InputError("noise_dt", noise_dt, "must be positive")
        self.noise_dt = float(noise_dt)
        self.progress = progress
        if initial_state is None:
            initial_state = (scene.X0, scene.Y0, scene.X0, scene.Y0)
        self.initial_state = np.asarray(initial_state, dtype=float)
        if self.initial_state.shape != (4,) or np.any(~np.isfinite(self.initial_state)) or \
                np.any(self.initial_state < 0):
            raise InputError("initial_state", list(np.ravel(initial_state)),
                             "must be four finite non-negative values (X1, Y1, X2, Y2)")

    @classmethod
    def supports(cls, scene: Scene) -> str | None:
        from hgchan.effects import unsupported

        return unsupported(scene, cls.name)

    @classmethod
    def cost(cls) -> float:
        return 1.0

    @property
    def columns(self) -> int:
        """Columns of a trace row: t, the state (4, or 6 with lumped swelling), Phi1,
        Phi2 and E."""
        return (6 if self.scene.swelling == "lumped" else 4) + 4

    def keep_for_receiver(self, duration: float) -> None:
        """Keep the receiver's record (``record="receiver"``) for a run of ``duration``
        tau whose full record would be large (:func:`hgchan.budget.receiver_record`);
        a run that keeps no record, or that was asked for one explicitly, is left as
        it is by the caller (:func:`hgchan.link.send_symbols`), and so is lumped
        swelling, whose Phi changes at every step (nothing to leave out)."""
        from hgchan.budget import receiver_record, rows_per_tau, scene_speed

        speed = scene_speed(self.scene)
        per_tau = rows_per_tau(self.rtol, noise=self.scene.chemical_noise, speed=speed)
        if self.record is True and self.scene.swelling != "lumped" and receiver_record(
                duration, self.rtol, self.columns, speed, per_tau):
            self.record = "receiver"

    def parameters(self, strain: float = 0.0, *, table: bool = True) -> np.ndarray:
        """The kernel's parameter vector for this scene at one strain; ``table``: with the
        pure modes' coefficients filled in (the kernel fills them itself at each segment)."""
        from hgchan.channel import _reduced_kernel as k

        s = self.scene
        p = np.zeros(k.N_PARAMS)
        p[k.P_A], p[k.P_B], p[k.P_Q], p[k.P_YS] = s.A, s.B, s.coupling, s.Y_star
        p[k.P_K1], p[k.P_K2], p[k.P_PHIINF] = s.kappa1, s.kappa2, s.Phi_inf
        p[k.P_PHI2LO] = compressed_polymer_fraction(strain, 1.0, s.m)
        p[k.P_PHI2HI] = compressed_polymer_fraction(strain, s.Phi_inf, s.m)
        p[k.P_E] = strain
        p[k.P_RATELAW] = 0.0 if s.rate_law == "linear" else 1.0
        p[k.P_GAP] = 0.0 if s.gap == "ell" else 1.0
        p[k.P_ELL] = s.ell
        p[k.P_STORAGE] = 1.0 if s.water == "quasi-static-storage" else 0.0
        p[k.P_INVDA] = 1.0 / s.Da
        p[k.P_NOISE] = s.chemical_noise
        p[k.P_NOISEDT] = self.noise_dt
        if table:
            k.fill_table(p)
        return p

    def transmit(self, schedule: StrainSchedule) -> ChannelTrace:
        from hgchan.channel._ahead import compiling_ahead
        from hgchan.channel.integrator import FAILURES, preparing

        s = self.scene
        # lumped swelling: Phi moves at every step, so the receiver's record keeps them all
        self.check_budget(schedule.duration, self.columns, rtol=self.rtol,
                          record=True if self.record and s.swelling == "lumped"
                          else self.record)
        what = f"scene {s.name!r}, reduced model"
        with preparing(schedule.duration, what):  # loading the compiled kernel
            from hgchan.channel import _reduced_kernel as k
        entry = k.advance_noisy if s.chemical_noise > 0 else k.advance
        # on a first run, a helper process compiles the step meanwhile (_ahead)
        with compiling_ahead(k, entry):
            with preparing(schedule.duration, what):
                run = self._start(schedule)
            ok = run.run(progress=self.progress, what=what)
        if not ok:
            var = run.fail_variable
            variable = _VARIABLES[var] if 0 <= var < len(_VARIABLES) else "state"
            raise NumericalError(s.name, run.fail_time, variable, FAILURES[run.status])
        return self._trace(run)

    def _start(self, schedule: StrainSchedule) -> ChunkedRun:
        from hgchan.channel import _reduced_kernel as k
        from hgchan.channel.integrator import ChunkedRun

        s = self.scene
        segments = strain_segments(s, schedule)
        times, levels, lo, hi = segments
        y0 = self.initial_state.copy()
        if s.swelling == "lumped":
            # the polymer fractions join the state, at the initial modes' equilibrium
            phi1 = s.Phi_inf if y0[1] > s.Y_star else 1.0
            phi2 = hi[0] if y0[3] > s.Y_star else lo[0]
            y0 = np.concatenate([y0, [phi1, phi2]])
        p = self.parameters(float(levels[0]), table=False)  # begin_segment fills it
        modes = np.array([1 if y0[1 + 2 * g] > s.Y_star else 0 for g in range(2)])
        n = y0.size  # a row: (t, y..., Phi1, Phi2, E)
        keep = (1 + n, 2 + n, 3 + n) if self.record == "receiver" else None
        run = ChunkedRun(
            k.advance, y0, p, modes, k.workspace(y0.size), segments, rec_width=y0.size + 4,
            h0=min(1e-3, 1e-3 * float(np.min(np.diff(schedule.switch_times)))),
            rtol=self.rtol, atol=self.atol, merge_tol=self.merge_tol, noise_dt=self.noise_dt,
            record=bool(self.record), keep_columns=keep, jumps=True,
            noisy=s.chemical_noise > 0, seed=s.seed,
            max_steps=self.max_steps, kernel_name="the reduced-model kernel",
            what=f"scene {s.name!r}, the reduced model")
        return run

    def _trace(self, run: ChunkedRun) -> ChannelTrace:
        s = self.scene
        rows = run.trace_rows()
        n = run.y.size
        t, y, phi, strain = rows[:, 0], rows[:, 1:1 + n], rows[:, 1 + n:3 + n], rows[:, 3 + n]
        width = np.column_stack([1.0 / phi[:, 0], 1.0 / ((1.0 - strain) * phi[:, 1])])
        ev_t, ev_i = run.events()
        events = EventLog(
            t=ev_t, gel=ev_i[:, 0].copy(),
            kind=np.array([EVENT_KINDS[int(c)] for c in ev_i[:, 1]], dtype=object),
            merged=ev_i[:, 2].astype(bool))
        stats = {**run.counters, "wall_time": run.wall, "rtol": self.rtol, "atol": self.atol,
                 "rows": rows.shape[0], "rows_computed": run.rows_seen}
        record = "receiver" if run.compacted else "every step" if self.record else "none"
        trace = ChannelTrace(scene=s.name, model=self.name, t=t.copy(),
                             X=y[:, 0:4:2].copy(), Y=y[:, 1:4:2].copy(), Phi=phi.copy(),
                             width=width, strain=strain.copy(), events=events, stats=stats,
                             extra={"record": record})
        run.rows.clear()  # the copies above are the record now
        return trace


def mode_coefficients(params: np.ndarray, m1: int, m2: int) -> tuple[float, float, float, float]:
    """``(r1, r2, w1, w2)``: reaction multipliers and coupling weights of mode ``(m1, m2)``
    from a parameter vector of :meth:`ReducedChannel.parameters`."""
    from hgchan.channel import _reduced_kernel as k

    base = k.P_TABLE + 4 * (2 * int(m1) + int(m2))
    return tuple(float(v) for v in params[base:base + 4])  # type: ignore[return-value]


def kernel_rhs(y: np.ndarray, params: np.ndarray, m1: int, m2: int) -> np.ndarray:
    """The compiled right-hand side in the pure mode ``(m1, m2)`` (for analyses and tests)."""
    from hgchan.channel import _reduced_kernel as k

    out = np.empty(4)
    k.rhs_pure(np.ascontiguousarray(y, dtype=float), params, int(m1), int(m2), out)
    return out


def kernel_jacobian(y: np.ndarray, params: np.ndarray, m1: int, m2: int) -> np.ndarray:
    """The compiled analytic Jacobian in the pure mode ``(m1, m2)``."""
    from hgchan.channel import _reduced_kernel as k

    J = np.empty((4, 4))
    k.jac_pure(np.ascontiguousarray(y, dtype=float), params, int(m1), int(m2), J)
    return J
