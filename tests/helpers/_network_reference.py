r"""Independent reference integrator of the reduced N-gel network model (for the tests).

This module is the **independent reference** that the tests use to check hgchan's compiled
(numba) network kernel. It is written from the equations below with numpy and scipy only
(``scipy.integrate.solve_ivp`` with scipy's Radau IIA, analytic Jacobian, terminal events);
the only thing taken from hgchan is the compression law
:func:`hgchan.physics.compression.compressed_polymer_fraction`.

Tolerance. The intended tight setting is ``rtol=1e-10, atol=1e-12``, but scipy's Radau costs
~0.3 ms per step here and the Brusselator's X spike (X from 1 to 65 within ~1e-3 tau) needs
~70 steps per tau at rtol 1e-10: about 22-24 s per 1000 tau (N = 1..4), too slow for tests.
The **default is therefore** ``rtol=1e-7, atol=1e-9`` (about 4-5 s per 1000 tau at N <= 4),
whose switch times agree with an rtol 1e-12 run to ~2e-7 tau over 1000 tau and whose mean
period agrees to ~1e-8 (single free gel, A=1, B=15, Y*=5, Phi_inf=1.5: 45.824215025 vs
45.824215018; the exact value, from the unswitched Brusselator cycle with the Y > Y* arc
time-rescaled by 1/Phi_inf, is 45.8242150177). Pass ``rtol=1e-10, atol=1e-12`` for the tight
reference when the run time is acceptable.

Model (dimensionless time :math:`\tau`)
---------------------------------------

Nodes :math:`i = 0..N-1` are gels with state :math:`(X_i, Y_i)` and a mode
:math:`m_i \in \{0 \text{ (swollen)}, 1 \text{ (deswollen)}\}`. A gel in mode 0 switches to
mode 1 when :math:`Y_i` rises through :math:`Y^*`; in mode 1 it switches to 0 when
:math:`Y_i` falls through :math:`Y^*`. Initial mode: 1 if :math:`Y_i(0) > Y^*`, else 0.

Polymer fraction :math:`\Phi_i`:

* free gel (no strain, ``None``/``NaN``): :math:`\Phi_i = 1` in mode 0, :math:`\Phi_\infty`
  in mode 1;
* held gel at constant strain :math:`E_i` (any finite value, **including 0.0**):
  :math:`\Phi_i = \Phi_c(E_i, 1, m)` in mode 0 and :math:`\Phi_c(E_i, \Phi_\infty, m)` in
  mode 1, :math:`\Phi_c` = ``compressed_polymer_fraction`` (both :math:`(1+E_i)^3` for
  :math:`m = \infty`).

Width :math:`a_i = 1/((1 - E_i)\Phi_i)` (:math:`E_i = 0` for a free gel), reaction rate
multiplier :math:`r_i = \kappa_i \Phi_i`, Brusselator
:math:`R_X = A + X^2 Y - (1+B) X`, :math:`R_Y = B X - X^2 Y`, symmetric non-negative
coupling :math:`Q` (zero diagonal):

.. math::

    \frac{dc_i}{d\tau} = r_i R_c(X_i, Y_i) + \frac{1}{a_i}\sum_j Q_{ij}(c_j - c_i)
        \;\bigl[+ \tfrac{1}{a_i} G_i (c_w - c_i)\bigr], \qquad c \in \{X, Y\}.

Optional well-mixed water pool (``pool_G`` = conductances :math:`G_i`):

* ``pool_volume`` :math:`V > 0`: extra state :math:`(X_w, Y_w)` (initial ``pool0``),
  :math:`V\,dc_w/d\tau = \sum_j G_j (c_j - c_w)`, no reaction in the pool;
* ``pool_volume == 0``: quasi-static pool, :math:`c_w = \sum_j G_j c_j / \sum_j G_j`, which
  is the same as adding :math:`G_i G_j / \sum_k G_k` to :math:`Q_{ij}` (no extra state).

Exchange conserves :math:`\sum_i a_i c_i + V c_w` (every exchange term is antisymmetric).
Note that every term of gel *i*'s right side carries the factor :math:`\Phi_i`, so a switch
rescales :math:`dY_i/d\tau` by a positive factor and never reverses it (no chattering).

Switching
---------

The run is integrated piecewise between threshold crossings: one terminal event per gel,
``Y_i - Y*``, with ``direction`` +1 in mode 0 and -1 in mode 1. At each event the state is
taken from the event location, the gel's mode is flipped (which flips the watched direction,
so the same crossing cannot fire again after the restart), and every other gel whose
crossing, extrapolated linearly from the event state, lies within ``merge_tol`` (1e-9) of
the event time is switched at the same instant (coincident crossings are merged).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import Radau, solve_ivp
from scipy.linalg.lapack import dgetrf, dgetrs, zgetrf, zgetrs

from hgchan.physics.compression import compressed_polymer_fraction

__all__ = ["NetworkModel", "make_model", "simulate", "periods", "mean_period"]


@dataclass
class NetworkModel:
    """The reduced N-gel network: parameters and the right-hand side for given modes.

    State layout: ``X0, Y0, X1, Y1, ..., X_{N-1}, Y_{N-1}`` and, with a storing pool
    (``V > 0``), ``X_w, Y_w`` at the end.
    """

    N: int
    Q: np.ndarray  # effective coupling (incl. a quasi-static pool), zero diagonal
    A: float
    B: float
    Y_star: float
    kappa: np.ndarray
    E: np.ndarray  # strain, 0 for free gels
    phi_modes: np.ndarray  # (N, 2): Phi_i in mode 0 and mode 1
    pool_G: np.ndarray | None = None  # only for a storing pool (V > 0)
    pool_volume: float = 0.0
    _cache: dict = field(default_factory=dict, repr=False)

    @property
    def has_pool(self) -> bool:
        return self.pool_G is not None

    @property
    def n_state(self) -> int:
        return 2 * self.N + (2 if self.has_pool else 0)

    def phi(self, modes) -> np.ndarray:
        modes = np.asarray(modes, dtype=int)
        return self.phi_modes[np.arange(self.N), modes]

    def width(self, modes) -> np.ndarray:
        """a_i = 1 / ((1 - E_i) Phi_i)."""
        return 1.0 / ((1.0 - self.E) * self.phi(modes))

    def rate(self, modes) -> np.ndarray:
        """r_i = kappa_i Phi_i."""
        return self.kappa * self.phi(modes)

    def exchange_matrix(self, modes) -> np.ndarray:
        """The linear exchange operator L (n_state x n_state): exchange part = L @ y."""
        key = tuple(int(m) for m in modes)
        L = self._cache.get(key)
        if L is not None:
            return L
        N, n = self.N, self.n_state
        inv_a = 1.0 / self.width(modes)
        L = np.zeros((n, n))
        for c in range(2):  # species X (0) and Y (1)
            for i in range(N):
                row = 2 * i + c
                tot = 0.0
                for j in range(N):
                    if j != i and self.Q[i, j] != 0.0:
                        L[row, 2 * j + c] += inv_a[i] * self.Q[i, j]
                        tot += self.Q[i, j]
                if self.has_pool:
                    L[row, 2 * N + c] += inv_a[i] * self.pool_G[i]
                    tot += self.pool_G[i]
                L[row, row] -= inv_a[i] * tot
            if self.has_pool:
                V = self.pool_volume
                row = 2 * N + c
                for j in range(N):
                    L[row, 2 * j + c] += self.pool_G[j] / V
                L[row, row] -= self.pool_G.sum() / V
        self._cache[key] = L
        return L

    def reaction(self, y, modes) -> np.ndarray:
        """r_i R_c(X_i, Y_i) for the gels, 0 for the pool entries."""
        y = np.asarray(y, dtype=float)
        N = self.N
        X, Y = y[0:2 * N:2], y[1:2 * N:2]
        r = self.rate(modes)
        x2y = X * X * Y
        out = np.zeros(self.n_state)
        out[0:2 * N:2] = r * (self.A + x2y - (1.0 + self.B) * X)
        out[1:2 * N:2] = r * (self.B * X - x2y)
        return out

    def rhs(self, y, modes) -> np.ndarray:
        y = np.asarray(y, dtype=float)
        return self.reaction(y, modes) + self.exchange_matrix(modes) @ y

    def jacobian(self, y, modes) -> np.ndarray:
        y = np.asarray(y, dtype=float)
        J = self.exchange_matrix(modes).copy()
        r = self.rate(modes)
        for i in range(self.N):
            X, Y = y[2 * i], y[2 * i + 1]
            ix, iy = 2 * i, 2 * i + 1
            J[ix, ix] += r[i] * (2.0 * X * Y - (1.0 + self.B))
            J[ix, iy] += r[i] * (X * X)
            J[iy, ix] += r[i] * (self.B - 2.0 * X * Y)
            J[iy, iy] += r[i] * (-X * X)
        return J

    def segment_functions(self, modes):
        """Fast ``fun(t, y)`` and ``jac(t, y)`` for fixed modes (the same equations as
        :meth:`rhs` and :meth:`jacobian`, with the mode-dependent constants bound once)."""
        L = self.exchange_matrix(modes)
        r = self.rate(modes)
        A, B, B1 = self.A, self.B, 1.0 + self.B
        n2 = 2 * self.N
        ix = np.arange(0, n2, 2)
        iy = ix + 1
        # plain-float evaluation (numpy call overhead dominates at these sizes)
        rows = [[(int(c), float(L[k, c])) for c in np.nonzero(L[k])[0]]
                for k in range(L.shape[0])]
        gels = [(2 * i, float(r[i])) for i in range(self.N)]

        def fun(_t, y):
            v = y.tolist()
            out = [sum([w * v[c] for c, w in row]) for row in rows]
            for k, rk in gels:
                X = v[k]
                Y = v[k + 1]
                x2y = X * X * Y
                out[k] += rk * (A + x2y - B1 * X)
                out[k + 1] += rk * (B * X - x2y)
            return np.array(out)

        def jac(_t, y):
            J = L.copy()
            X = y[0:n2:2]
            Y = y[1:n2:2]
            xy2 = 2.0 * X * Y
            xx = X * X
            J[ix, ix] += r * (xy2 - B1)
            J[ix, iy] += r * xx
            J[iy, ix] += r * (B - xy2)
            J[iy, iy] -= r * xx
            return J

        return fun, jac

    def storage(self, modes) -> np.ndarray:
        """Weights w with sum(w * exchange) == 0: a_i for each species of each gel, V for
        the pool."""
        a = self.width(modes)
        w = np.repeat(a, 2)
        if self.has_pool:
            w = np.concatenate([w, [self.pool_volume, self.pool_volume]])
        return w


def _strain_array(strain, N: int) -> tuple[np.ndarray, np.ndarray]:
    """(E, held): E = 0 where free; held = True where a finite strain is given."""
    if strain is None:
        return np.zeros(N), np.zeros(N, dtype=bool)
    if np.isscalar(strain):
        strain = [strain] * N
    strain = list(strain)
    if len(strain) != N:
        raise ValueError(f"strain must have {N} entries, got {len(strain)}")
    E = np.zeros(N)
    held = np.zeros(N, dtype=bool)
    for i, s in enumerate(strain):
        if s is None:
            continue
        s = float(s)
        if math.isnan(s):
            continue
        if not 0.0 <= s < 1.0:
            raise ValueError(f"strain[{i}] = {s} outside [0, 1)")
        E[i] = s
        held[i] = True
    return E, held


def make_model(N: int, Qm, *, A: float, B: float, Y_star: float, Phi_inf: float,
               m: float = math.inf, kappa=None, strain=None, pool_G=None,
               pool_volume: float = 0.0) -> NetworkModel:
    """Build the :class:`NetworkModel` (same parameters as :func:`simulate`)."""
    N = int(N)
    Q = np.array(Qm, dtype=float).reshape(N, N)
    if not np.allclose(Q, Q.T, rtol=0, atol=1e-14 * max(1.0, np.abs(Q).max(initial=0))):
        raise ValueError("Qm must be symmetric")
    if np.any(Q < 0):
        raise ValueError("Qm must be non-negative")
    np.fill_diagonal(Q, 0.0)
    kappa = np.ones(N) if kappa is None else np.broadcast_to(
        np.asarray(kappa, dtype=float), (N,)).copy()
    E, held = _strain_array(strain, N)
    phi_modes = np.empty((N, 2))
    for i in range(N):
        if held[i]:
            phi_modes[i, 0] = compressed_polymer_fraction(float(E[i]), 1.0, m)
            phi_modes[i, 1] = compressed_polymer_fraction(float(E[i]), float(Phi_inf), m)
        else:
            phi_modes[i] = (1.0, float(Phi_inf))
    G = None
    V = float(pool_volume)
    if pool_G is not None:
        G = np.broadcast_to(np.asarray(pool_G, dtype=float), (N,)).copy()
        if np.any(G < 0):
            raise ValueError("pool_G must be non-negative")
        if V > 0:
            pass  # storing pool: extra state
        elif V == 0:
            Gt = G.sum()
            if Gt > 0:  # quasi-static pool == extra pairwise coupling G_i G_j / sum G
                Q = Q + np.outer(G, G) / Gt
                np.fill_diagonal(Q, 0.0)
            G = None
        else:
            raise ValueError("pool_volume must be >= 0")
    return NetworkModel(N=N, Q=Q, A=float(A), B=float(B), Y_star=float(Y_star),
                        kappa=kappa, E=E, phi_modes=phi_modes, pool_G=G,
                        pool_volume=V if G is not None else 0.0)


class _Radau(Radau):
    """scipy's Radau IIA (order 5), unchanged except that its dense LU factorisation and
    solve call LAPACK getrf/getrs directly instead of ``scipy.linalg.lu_factor/lu_solve``
    (same routines; the wrappers' finiteness checks and batching cost more than the
    factorisation at these sizes, 2N <= ~10)."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        if not hasattr(self.J, "tocsc"):  # dense Jacobian (always, here)
            def lu(a):
                self.nlu += 1
                if np.iscomplexobj(a):
                    lu_, piv, _info = zgetrf(a, overwrite_a=True)
                    return lu_, piv, zgetrs
                lu_, piv, _info = dgetrf(a, overwrite_a=True)
                return lu_, piv, dgetrs

            def solve_lu(factor, b):
                lu_, piv, getrs = factor
                x, _info = getrs(lu_, piv, b, overwrite_b=True)
                return x

            self.lu = lu
            self.solve_lu = solve_lu


def _event(i: int, Y_star: float, direction: int):
    def ev(t, y):
        return y[2 * i + 1] - Y_star
    ev.terminal = True
    ev.direction = direction
    return ev


def simulate(N: int, Qm, *, A: float, B: float, Y_star: float, Phi_inf: float,
             m: float = math.inf, kappa=None, strain=None, y0=None, t_end: float,
             rtol: float = 1e-7, atol: float = 1e-9, pool_G=None,
             pool_volume: float = 0.0, pool0=(0.0, 0.0), max_events: int = 100000,
             merge_tol: float = 1e-9, t0: float = 0.0, max_step: float = math.inf) -> dict:
    """Integrate the network from ``t0`` to ``t_end`` with scipy Radau and switching events.

    Args:
        N: number of gels; Qm: (N, N) symmetric non-negative coupling (diagonal ignored).
        A, B: Brusselator parameters; Y_star: switching threshold; Phi_inf: deswollen
            polymer fraction of a free gel; m: stiffness of the compression law.
        kappa: per-gel rate constants (default ones).
        strain: None (all free), a scalar (all held at it) or one entry per gel; ``None``
            or NaN entries are free, any finite value (also 0.0) is held.
        y0: initial gel state, shape (2N,), ordered X0, Y0, X1, Y1, ... (default zeros).
        rtol, atol: Radau tolerances (default 1e-7 / 1e-9 for speed, see the module
            docstring; 1e-10 / 1e-12 is the tight setting).
        pool_G, pool_volume, pool0: optional pool (see module docstring); pool0 is the
            initial (X_w, Y_w) of a storing pool (V > 0).
        max_events: RuntimeError when more switching events than this are needed.
        merge_tol: crossings of other gels within this time of an event switch with it.

    Returns:
        dict with ``switch_times`` (per gel, list of (t, new_mode)), ``deswell_times`` (per
        gel, times of 0 -> 1 switches), ``t`` and ``y`` (final time and full state, pool
        entries last), ``modes`` (final modes), ``n_events``, ``nfev``, ``model``.
    """
    model = make_model(N, Qm, A=A, B=B, Y_star=Y_star, Phi_inf=Phi_inf, m=m, kappa=kappa,
                       strain=strain, pool_G=pool_G, pool_volume=pool_volume)
    N = model.N
    y = np.zeros(2 * N) if y0 is None else np.asarray(y0, dtype=float).reshape(2 * N).copy()
    if model.has_pool:
        y = np.concatenate([y, np.asarray(pool0, dtype=float).reshape(2)])
    modes = np.array([1 if y[2 * i + 1] > model.Y_star else 0 for i in range(N)])
    switch_times: list[list[tuple[float, int]]] = [[] for _ in range(N)]
    deswell_times: list[list[float]] = [[] for _ in range(N)]
    t = float(t0)
    t_end = float(t_end)
    n_events = 0
    nfev = 0

    while t < t_end:
        mode_now = tuple(int(k) for k in modes)
        events = [_event(i, model.Y_star, +1 if mode_now[i] == 0 else -1) for i in range(N)]
        fun, jac = model.segment_functions(mode_now)
        sol = solve_ivp(fun, (t, t_end), y, method=_Radau, rtol=rtol, atol=atol,
                        events=events, jac=jac, max_step=max_step)
        nfev += sol.nfev
        if sol.status == -1:
            raise RuntimeError(f"solve_ivp failed at t = {sol.t[-1]}: {sol.message}")
        if sol.status == 0:
            t = float(sol.t[-1])
            y = sol.y[:, -1].copy()
            break
        # terminal event: the earliest of the reported ones (scipy stops at the first)
        fired = [(float(sol.t_events[i][-1]), i) for i in range(N) if len(sol.t_events[i])]
        t_ev, first = min(fired)
        y = np.asarray(sol.y_events[first][-1], dtype=float).copy()
        t = t_ev
        switching = {i for tt, i in fired if abs(tt - t_ev) <= merge_tol}
        # merge gels whose watched crossing lies within merge_tol of t_ev (linear extrapolation)
        dy = model.rhs(y, mode_now)
        for j in range(N):
            if j in switching:
                continue
            d = +1 if mode_now[j] == 0 else -1
            vj = dy[2 * j + 1]
            if d * vj <= 0:
                continue
            dt = (model.Y_star - y[2 * j + 1]) / vj
            if -merge_tol <= dt <= merge_tol:
                switching.add(j)
        for j in sorted(switching):
            modes[j] = 1 - modes[j]
            switch_times[j].append((t, int(modes[j])))
            if modes[j] == 1:
                deswell_times[j].append(t)
        n_events += 1
        if n_events > max_events:
            raise RuntimeError(f"more than max_events = {max_events} switching events "
                               f"(t = {t} of {t_end})")

    return {"switch_times": switch_times, "deswell_times": deswell_times, "t": t, "y": y,
            "modes": modes.copy(), "n_events": n_events, "nfev": nfev, "model": model}


def periods(result: dict, gel: int, skip: int = 2) -> np.ndarray:
    """Differences of successive deswell (0 -> 1) times of ``gel``, leaving out the first
    ``skip`` cycles (the first ``skip`` deswell times)."""
    times = np.asarray(result["deswell_times"][gel], dtype=float)[int(skip):]
    return np.diff(times)


def mean_period(result: dict, gel: int, skip: int = 2) -> float:
    """Mean of :func:`periods` (NaN when fewer than two deswell times remain)."""
    p = periods(result, gel, skip)
    return float(p.mean()) if p.size else math.nan
