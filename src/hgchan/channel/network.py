r"""The network channel: N well-mixed gels (and a water pool) coupled through the water.

docs/networks.md §1. For gel :math:`i` and :math:`c \in \{X, Y\}`,

.. math::

    \frac{dc_i}{d\tau} = \kappa_i\Phi_i\,R_c(X_i, Y_i)
        + \frac{a_0}{a_i} \sum_j Q_{ij}\,(c_j - c_i),
    \qquad a_i = \frac{a_0}{(1 - E_i)\,\Phi_i},

with :math:`Q_{ij}` from the scene's topology (:meth:`NetworkScene.coupling_matrix`), and a
pool with storage :math:`V_w\,dc_w/d\tau = \sum_j G_j (c_j - c_w)` as one more node. A free gel
has :math:`E_i = 0` and :math:`\Phi_i \in \{1, \Phi_\infty\}`; a held gel (sender, relay) its
own strain schedule :math:`E_i(\tau)` and the compression law's :math:`\Phi^\mp(E_i)`.

Integrated by the same compiled RODAS4 core as the two-gel model
(:mod:`hgchan.channel._network_kernel`), with a banded LU over the reverse Cuthill-McKee
order of the gels. A network of two gels (one held, one free, one edge) is by default
handed to the two-gel reduced kernel, which is that model exactly (``kernel="auto"``);
``kernel="network"`` forces the N-gel kernel (tests compare the two).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, ClassVar, Mapping

import numpy as np

from hgchan.channel.base import Channel, ChannelTrace, EventLog
from hgchan.errors import InputError, NumericalError
from hgchan.physics.compression import compressed_polymer_fraction

if TYPE_CHECKING:
    from hgchan.network.scene import NetworkScene
    from hgchan.transmitter import StrainSchedule

KERNELS = ("auto", "network", "two-gel")


class NetworkChannel(Channel):
    """N-gel reduced model (module docstring).

    Args:
        scene: a :class:`~hgchan.network.scene.NetworkScene`.
        rtol, atol: local error tolerances.
        kernel: ``"auto"`` (two gels go to the two-gel kernel), ``"network"`` or
            ``"two-gel"`` (refused unless the network is a two-gel link).
        record: keep every step (False: events only).
        initial_state: ``(X_0, Y_0, X_1, Y_1, ...)`` per gel (then the pool's two), default
            the scene's uniform ``X0, Y0``.
        progress: ``progress(t, t_end)`` callback.
        noise_dt: largest step with chemical noise on (split from the deterministic step,
            strong order 1/2 (Euler-Maruyama), as in the two-gel model), seeded by the scene's ``seed``.
        chunk_steps: steps per call of the compiled code (the run does not depend on it).
    """

    name = "network"
    networks: ClassVar[bool] = True

    def __init__(self, scene: NetworkScene, *, rtol: float = 1e-5, atol: float = 1e-8,
                 kernel: str = "auto", record: bool = True, initial_state: Any = None,
                 merge_tol: float = 1e-9, progress: Any = None, max_steps: int | None = None,
                 chunk_steps: int = 20_000, noise_dt: float = 0.01, **options: Any):
        super().__init__(scene, **options)  # type: ignore[arg-type]
        from hgchan.budget import check_rtol

        check_rtol(rtol)
        if not atol > 0:
            raise InputError("atol", atol, "must be positive")
        if kernel not in KERNELS:
            raise InputError("kernel", kernel, f"must be one of {', '.join(KERNELS)}")
        self.rtol, self.atol, self.kernel = float(rtol), float(atol), kernel
        self.record, self.merge_tol, self.progress = bool(record), float(merge_tol), progress
        self.max_steps = max_steps
        self.chunk_steps = int(chunk_steps)
        if not noise_dt > 0:
            raise InputError("noise_dt", noise_dt, "must be positive")
        self.noise_dt = float(noise_dt)
        s = scene.physics
        n_nodes = self.n_nodes
        if initial_state is None:
            initial_state = np.tile([s.X0, s.Y0], n_nodes)
        y0 = np.asarray(initial_state, dtype=float).ravel()
        if y0.shape != (2 * n_nodes,) or not np.all(np.isfinite(y0)) or np.any(y0 < 0):
            raise InputError("initial_state", list(y0), f"must be {2 * n_nodes} finite "
                             "non-negative values (X, Y of each gel, then of the pool)")
        self.initial_state = y0

    # ------------------------------------------------------------------ registry
    @classmethod
    def supports(cls, scene: Any) -> str | None:
        if not getattr(scene, "is_network", False):
            return "not a network scene (two gels: the reduced or full model)"
        from hgchan.effects import unsupported

        return unsupported(scene.physics, "network")

    @classmethod
    def cost(cls) -> float:
        return 1.5

    # ------------------------------------------------------------------ structure
    @property
    def has_pool_node(self) -> bool:
        net = self.scene
        return net.topology == "pool" and net.pool is not None and net.pool.volume > 0

    @property
    def n_nodes(self) -> int:
        return self.scene.n + (1 if self.has_pool_node else 0)

    def is_two_gel_link(self) -> bool:
        """Two gels, one held and one free, one coupling: the two-gel model exactly."""
        net = self.scene
        return (net.n == 2 and not self.has_pool_node
                and sorted(g.held for g in net.gels) == [False, True])

    def node_order(self) -> np.ndarray:
        """Kernel position of each gel: reverse Cuthill-McKee on the coupling graph (a
        row keeps half-bandwidth 2 whatever order its gels are listed in)."""
        from scipy.sparse import csr_matrix
        from scipy.sparse.csgraph import reverse_cuthill_mckee

        M = self.scene.coupling_matrix()
        if self.scene.n <= 2 or not np.any(M):
            return np.arange(self.scene.n)
        perm = reverse_cuthill_mckee(csr_matrix(M > 0), symmetric_mode=True)
        pos = np.empty(self.scene.n, dtype=np.int64)
        pos[perm] = np.arange(self.scene.n)
        return pos

    def edges(self, pos: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(u, v, q)`` in kernel positions: gel-gel couplings, then the pool's."""
        net = self.scene
        M = net.coupling_matrix()
        iu, ju = np.nonzero(np.triu(M, 1))
        u, v, q = list(pos[iu]), list(pos[ju]), list(M[iu, ju])
        if self.has_pool_node:
            for i, G in enumerate(net.conductances()):
                if G > 0:
                    u.append(int(pos[i]))
                    v.append(net.n)
                    q.append(float(G))
        return (np.array(u, dtype=np.int64), np.array(v, dtype=np.int64),
                np.array(q, dtype=float))

    # ------------------------------------------------------------------ segments
    def segments(self, schedules: Mapping[int, StrainSchedule]
                 ) -> tuple[np.ndarray, np.ndarray]:
        """The merged slot boundaries of every held gel's schedule and the strain of each
        gel in each merged segment, ``(times, strain[segment, gel])``. A held gel without
        a schedule is held at E = 0; the run ends with the longest schedule (the others
        hold their last level)."""
        net = self.scene
        for i in schedules:
            if not (0 <= i < net.n) or not net.gels[i].held:
                raise InputError("schedules", i, "only a held gel (sender, relay) has a "
                                 "strain schedule")
        if not schedules:
            raise InputError("schedules", {}, "no held gel has a schedule")
        times = np.unique(np.concatenate([np.asarray(s.switch_times, dtype=float)
                                          for s in schedules.values()]))
        end = max(s.duration for s in schedules.values())
        times = times[times <= end]
        mids = 0.5 * (times[:-1] + times[1:])
        strain = np.zeros((mids.size, net.n))
        for i, s in schedules.items():
            strain[:, i] = s.strain_at(mids)
        return times, strain

    def tables(self, strain: np.ndarray, pos: np.ndarray) -> tuple:
        """Per segment, node and mode: reaction multiplier, 1/capacity, Phi; strain."""
        net, s = self.scene, self.scene.physics
        nseg = strain.shape[0]
        nn = self.n_nodes
        seg_r = np.zeros((nseg, nn, 2))
        seg_w = np.zeros((nseg, nn, 2))
        seg_phi = np.ones((nseg, nn, 2))
        seg_E = np.zeros((nseg, nn))
        cache: dict[float, tuple[float, float]] = {}
        for i, gel in enumerate(net.gels):
            k = int(pos[i])
            for sgi in range(nseg):
                E = float(strain[sgi, i])
                if gel.held:
                    if E not in cache:
                        cache[E] = (compressed_polymer_fraction(E, 1.0, s.m),
                                    compressed_polymer_fraction(E, s.Phi_inf, s.m))
                    phis = cache[E]
                else:
                    phis = (1.0, s.Phi_inf)
                for m in range(2):
                    phi = phis[m]
                    rho = phi if s.rate_law == "linear" else 1.0
                    seg_phi[sgi, k, m] = phi
                    seg_r[sgi, k, m] = gel.kappa * rho
                    seg_w[sgi, k, m] = (1.0 - E) * phi  # 1/a_i with a0 = 1
                seg_E[sgi, k] = E
        if self.has_pool_node:
            seg_w[:, net.n, :] = 1.0 / net.pool.volume
        return seg_r, seg_w, seg_phi, seg_E

    # ------------------------------------------------------------------ running
    def transmit(self, schedules: Mapping[int, StrainSchedule] | StrainSchedule
                 ) -> ChannelTrace:
        """Simulate the network driven by the held gels' schedules (gel index -> schedule;
        a single schedule drives the first sender)."""
        from hgchan.transmitter import StrainSchedule as _Schedule

        if isinstance(schedules, _Schedule):
            schedules = {self.scene.senders[0]: schedules}
        if self.kernel == "two-gel" and not self.is_two_gel_link():
            raise InputError("kernel", "two-gel", "this network is not a two-gel link")
        if self.kernel in ("auto", "two-gel") and self.is_two_gel_link():
            return self._two_gel(schedules)
        return self._network(schedules)

    def _network(self, schedules: Mapping[int, StrainSchedule]) -> ChannelTrace:
        from hgchan.channel.integrator import FAILURES, ChunkedRun, preparing

        net, s = self.scene, self.scene.physics
        times, strain = self.segments(schedules)
        what = f"scene {net.name!r}, network model ({net.n} gels)"
        nn = self.n_nodes
        from hgchan.budget import rows_per_tau, scene_speed

        # the rows per tau grow with N and as the weakest link unlocks its gels
        self.check_budget(float(times[-1] - times[0]), 1 + 2 * nn + 2 * net.n + 2 * net.n,
                          rtol=self.rtol, record=self.record, gels=net.n,
                          per_tau=rows_per_tau(self.rtol, net.n, net.weakest_coupling(),
                                               noise=s.chemical_noise,
                                               speed=scene_speed(net)))
        with preparing(float(times[-1]), what):
            from hgchan.channel import _network_kernel as k
        pos = self.node_order()
        eu, ev, eq = self.edges(pos)
        kl = max(1, 2 * int(np.max(np.abs(eu - ev))) if eu.size else 1)
        tables = self.tables(strain, pos)
        nn = self.n_nodes
        # the state in kernel order
        y0 = np.empty(2 * nn)
        for i in range(net.n):
            y0[2 * pos[i]:2 * pos[i] + 2] = self.initial_state[2 * i:2 * i + 2]
        if self.has_pool_node:
            y0[2 * net.n:] = self.initial_state[2 * net.n:]
        modes = np.zeros(net.n, dtype=np.int64)
        for i in range(net.n):
            modes[pos[i]] = 1 if self.initial_state[2 * i + 1] > s.Y_star else 0
        p = np.array([s.A, s.B, s.Y_star, s.chemical_noise])
        ws = k.workspace(net.n, nn, kl, (eu, ev, eq), tables)
        nseg = strain.shape[0]
        segments = (times, np.arange(nseg, dtype=float), np.zeros(nseg), np.zeros(nseg))
        slot = float(np.min(np.diff(times)))
        run = ChunkedRun(k.advance, y0, p, modes, ws, segments, rec_width=1 + 2 * nn + 2 * net.n,
                         h0=min(1e-3, 1e-3 * slot), rtol=self.rtol, atol=self.atol,
                         merge_tol=self.merge_tol, record=self.record, jumps=True,
                         noisy=s.chemical_noise > 0, seed=s.seed, noise_dt=self.noise_dt,
                         max_steps=self.max_steps, chunk_steps=self.chunk_steps,
                         kernel_name=f"the network kernel ({net.n} gels)", what=what)
        from hgchan.channel._ahead import compiling_ahead

        # on a first run, a helper process compiles the step and the event location
        with compiling_ahead(k, run.advance):
            ok = run.run(progress=self.progress, what=what)
        if not ok:
            var = run.fail_variable
            inv = np.argsort(pos)
            if 0 <= var < 2 * net.n:
                gel = net.gels[int(inv[var // 2])].name
                variable = f"{'XY'[var % 2]} of gel {gel!r}"
            elif var >= 2 * net.n:
                variable = f"{'XY'[var % 2]} of the pool"
            else:
                variable = "state"
            raise NumericalError(net.name, run.fail_time, variable, FAILURES[run.status])
        return self._trace(run, pos, times, strain)

    def _trace(self, run: Any, pos: np.ndarray, times: np.ndarray,
               strain: np.ndarray) -> ChannelTrace:
        net = self.scene
        N, nn = net.n, self.n_nodes
        rows = run.trace_rows()
        t = rows[:, 0]
        y = rows[:, 1:1 + 2 * nn]
        cols = np.asarray(pos)
        X = y[:, 0:2 * N:2][:, cols]
        Y = y[:, 1:2 * N:2][:, cols]
        phi = rows[:, 1 + 2 * nn:1 + 2 * nn + N][:, cols]
        E = rows[:, 1 + 2 * nn + N:1 + 2 * nn + 2 * N][:, cols]
        width = 1.0 / ((1.0 - E) * phi)
        inv = np.argsort(pos)
        ev_t, ev_i = run.events()
        gel = inv[ev_i[:, 0]] if ev_i.size else np.empty(0, dtype=np.int64)
        kinds = {0: "reswell", 1: "deswell"}
        # strain steps: where a held gel's strain changes between merged segments
        st_t, st_g = [], []
        for sgi in range(1, strain.shape[0]):
            for i in np.flatnonzero(strain[sgi] != strain[sgi - 1]):
                st_t.append(times[sgi])
                st_g.append(int(i))
        all_t = np.r_[ev_t, st_t]
        all_g = np.r_[gel, st_g].astype(np.int64)
        all_k = np.array([kinds[int(c)] for c in ev_i[:, 1]] + ["strain"] * len(st_t),
                         dtype=object)
        all_m = np.r_[ev_i[:, 2].astype(bool), np.zeros(len(st_t), dtype=bool)]
        order = np.argsort(all_t, kind="stable")
        events = EventLog(t=all_t[order], gel=all_g[order], kind=all_k[order],
                          merged=all_m[order])
        stats = {**run.counters, "wall_time": run.wall, "rtol": self.rtol, "atol": self.atol,
                 "kernel": "network", "bandwidth": int(self._kl(pos))}
        extra: dict[str, Any] = {"names": net.names, "kernel": "network"}
        if self.has_pool_node:
            extra["pool"] = {"X": y[:, 2 * N].copy(), "Y": y[:, 2 * N + 1].copy()}
        # X, Y, phi, E are new arrays already (indexed by the gel order): no second copy
        return ChannelTrace(scene=net.name, model=self.name, t=t.copy(), X=X, Y=Y, Phi=phi,
                            width=width, strain=E, events=events, stats=stats, extra=extra)

    def _kl(self, pos: np.ndarray) -> int:
        eu, ev, _ = self.edges(pos)
        return max(1, 2 * int(np.max(np.abs(eu - ev))) if eu.size else 1)

    def two_gel_scene(self) -> Any:
        """The two-gel :class:`~hgchan.scenes.Scene` of a two-gel link: gel 1 the free
        gel, gel 2 the held one, ``Q`` the edge's coupling, kappas per gel."""
        net = self.scene
        free = next(i for i, g in enumerate(net.gels) if not g.held)
        held = 1 - free
        q = float(net.coupling_matrix()[0, 1])
        return net.physics.replace(Q=q, kappa1=net.gels[free].kappa,
                                   kappa2=net.gels[held].kappa, E=0.0), free, held

    def _two_gel(self, schedules: Mapping[int, StrainSchedule]) -> ChannelTrace:
        from hgchan.channel.reduced import ReducedChannel

        scene, free, held = self.two_gel_scene()
        if held not in schedules:
            raise InputError("schedules", sorted(schedules), "the held gel has no schedule")
        y0 = self.initial_state
        init = (y0[2 * free], y0[2 * free + 1], y0[2 * held], y0[2 * held + 1])
        ch = ReducedChannel(scene, rtol=self.rtol, atol=self.atol, record=self.record,
                            merge_tol=self.merge_tol, initial_state=init,
                            progress=self.progress, max_steps=self.max_steps)
        tr = ch.transmit(schedules[held])
        cols = [0, 1] if free == 0 else [1, 0]  # two-gel column 0 is the free gel
        gel = np.where(np.asarray(tr.events.gel) == 0, free, held).astype(np.int64)
        events = EventLog(t=tr.events.t, gel=gel, kind=tr.events.kind, merged=tr.events.merged)
        strain = np.zeros_like(tr.width)
        strain[:, held] = tr.strain
        stats = {**tr.stats, "kernel": "two-gel"}
        return ChannelTrace(scene=self.scene.name, model=self.name, t=tr.t,
                            X=tr.X[:, cols], Y=tr.Y[:, cols], Phi=tr.Phi[:, cols],
                            width=tr.width[:, cols], strain=strain, events=events,
                            stats=stats, extra={"names": self.scene.names,
                                                "kernel": "two-gel"})
