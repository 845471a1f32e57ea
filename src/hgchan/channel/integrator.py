"""Python side of the integrator core: run a compiled model chunk by chunk.

:class:`ChunkedRun` holds the state arrays of :func:`hgchan.channel._rodas.advance`, calls a
model's compiled entry point until the schedule is integrated, and between chunks collects
the trace rows and events, reports progress, checks for Ctrl-C and SIGTERM, and prints the
one-time "compiling" status line when the kernel is not in numba's cache yet. A chunk is a
bounded amount of work (``chunk_steps`` steps, a full buffer, or a stop time), so a run of
any length returns to Python regularly and no global step cap is needed.

Both channels use it (:mod:`hgchan.channel.reduced`, :mod:`hgchan.channel.full`).
"""

from __future__ import annotations

import functools
import math
import signal
import sys
import threading
import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any, Callable, Iterator

import numpy as np

from hgchan.errors import InputError, Interrupted

#: a compacted record (``keep_columns``) keeps at least this many rows once the full one
#: would have had twice as many: the phase receivers' uniform grid has
#: ``min(2**18, 4 N)`` cells (:mod:`hgchan.receiver._signal`), so with at least 2**16
#: rows both records get the same grid (test_reduced checks the constant against it)
MIN_KEPT_ROWS = 2 ** 16

FAILURES = {
    1: "step limit reached (max_steps set by the caller)",
    2: "step size underflow",
    3: "non-finite value",
    4: "negative concentration",
    5: "chattering at the threshold (8 switches within 1e-6)",
    6: "gels touch or vanish (geometry)",
    7: "chemical noise asked of the kernel compiled without it (a bug in hgchan)",
}

_announced: set[str] = set()


def announce_compile(entry: Any, args: tuple, what: str) -> None:
    """One status line on stderr, once per process, when the compiled ``entry`` (a
    dispatcher, or a ``functools.partial`` of one) has neither compiled nor cached code for
    these arguments yet: the first run on a machine compiles the numba kernels."""
    if what in _announced:
        return
    _announced.add(what)
    if compiled_or_cached(entry, args):
        return
    sys.stderr.write(f"compiling {what} (first run only) ...\n")
    sys.stderr.flush()


def compiled_or_cached(entry: Any, args: tuple) -> bool:
    """Whether calling ``entry(*args)`` finds machine code in memory or numba's disk cache
    (it then loads it, so the call itself does not compile)."""
    if isinstance(entry, functools.partial):
        args = (*entry.args, *args)
        entry = entry.func
    try:
        sig = tuple(entry.typeof_pyval(a) for a in args)
        if sig in entry.overloads:
            return True
        cres = entry._cache.load_overload(sig, entry.targetctx)
        if cres is None:
            return False
        entry.add_overload(cres)
        return True
    except Exception:  # numba internals differ: say nothing rather than fail
        return True


@contextmanager
def interrupt_flag() -> Iterator[list[int]]:
    """While active, the stop signals (SIGINT, SIGTERM, SIGHUP, SIGQUIT) set a flag (the
    list gets the signal's number) instead of raising inside compiled code; a second
    Ctrl-C raises at once. Outside the main thread it does nothing, and a signal the
    process ignores stays ignored."""
    flag: list[int] = []
    if threading.current_thread() is not threading.main_thread():
        yield flag
        return

    from hgchan import signals

    def handler(signum: int, frame: Any) -> None:
        signals.received(signum)
        if flag and signum == signal.SIGINT:
            raise KeyboardInterrupt
        flag.append(signum)

    # a signal the process ignores stays ignored (a job started with ``nohup`` or ``&`` in
    # a script ignores SIGINT, and must not stop at Ctrl-C inside an integration only)
    old = {s: signal.getsignal(s) for s in signals.STOP_SIGNALS
           if signal.getsignal(s) is not signal.SIG_IGN}
    try:
        for s in old:
            signal.signal(s, handler)
    except (ValueError, OSError):  # not allowed here: keep the defaults
        yield flag
        return
    try:
        yield flag
    finally:
        for s, h in old.items():
            signal.signal(s, h)


def stopped_line(signum: int, t: float, t_end: float, what: str, wall: float) -> str:
    """The one line that says where a run stopped on a signal."""
    name = signal.Signals(signum).name
    what = f"{what}, " if what else ""
    return f"interrupted ({name}) at tau = {t:.6g} of {t_end:.6g} ({what}{wall:.1f} s)"


@contextmanager
def preparing(t_end: float, what: str) -> Iterator[None]:
    """Around the set-up of a run (imports, grids, loading compiled code): a Ctrl-C or
    SIGTERM there says the run stopped at its start, in the same words as
    :meth:`ChunkedRun.run` uses inside the integration."""
    start = time.perf_counter()
    try:
        yield
    except KeyboardInterrupt as exc:
        from hgchan import signals

        code = signals.code_of(exc)
        signum = code - 128 if code - 128 in signals.STOP_SIGNALS else signal.SIGINT
        line = stopped_line(signum, 0.0, t_end, f"{what}, preparing",
                            time.perf_counter() - start)
        raise Interrupted(line, code) from None


@dataclass
class ChunkedRun:
    """The state of one integration by the core, advanced chunk by chunk.

    Args:
        advance: a model's compiled entry point (``_reduced_kernel.advance``, ...); with
            ``noisy`` the run uses its variant with the noise code (``advance_noisy``).
        y0, p, modes: initial state, parameter vector and switching modes (copied).
        ws: the model's workspace tuple.
        segments: ``(switch_times, E, Phi2_minus, Phi2_plus)`` of the strain schedule.
        rec_width: columns of a trace row.
        h0: first trial step.
        rtol, atol, merge_tol, noise_dt, hmin, root_abs: the core's options.
        root_g: event location ends on the crossed side once g is within ``root_g`` times
            its change over the step (default ``1e-4 rtol``: a switch state lies far
            closer to the threshold than the integration's own error).
        record: keep every step (else only the final state); jumps: a row before each
            switch too (a jump in a width shows as two rows at one time).
        keep_columns: with ``record``, compact the record chunk by chunk to what these
            columns need (:meth:`_store`): a row is dropped where those columns equal
            both its neighbours', so their piecewise-linear record is unchanged while
            the other columns are kept at the remaining rows only.
        min_spacing: with ``record``, keep at most one ordinary row per ``min_spacing``
            tau (:meth:`_thin`: the first row in each bin ``[k, k + 1) min_spacing``), and
            every row at an event or a strain step, and the run's last row (0: every row).
            The full models set it when noisy (:data:`hgchan.channel.full.NOISY_SPACING`).
        noisy, seed: chemical noise on, and its seed.
        max_steps: an optional limit on attempted steps set by the caller (None: none).
        chunk_steps: steps per call of the compiled code.
        kernel_name: what to name in the one-time "compiling ..." line.
        max_bytes: with ``record``, the most bytes the kept rows may hold (default: the
            memory limit less the process's own, over :data:`hgchan.budget.COPIES`, the
            copies a trace makes of them). The estimate before a run can be low
            (:mod:`hgchan.budget`); a run that keeps more stops with an
            :class:`~hgchan.errors.InputError` on the duration that says how far it got.
            ``what`` names the run there.
        rhs_per_step, rhs_per_jacobian: right-hand-side evaluations of the model per
            attempted step and per Jacobian (for the ``rhs_evals`` counter).
    """

    advance: Any
    y0: np.ndarray
    p: np.ndarray
    modes: np.ndarray
    ws: tuple
    segments: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]
    rec_width: int
    h0: float
    rtol: float
    atol: float
    merge_tol: float = 1e-9
    noise_dt: float = 0.01
    hmin: float = 1e-14
    root_g: float | None = None
    root_abs: float = 0.0
    record: bool = True
    jumps: bool = True
    noisy: bool = False
    seed: int = 0
    max_steps: int | None = None
    chunk_steps: int = 20_000
    kernel_name: str = ""
    rhs_per_step: int = 6
    rhs_per_jacobian: int = 0
    rec_cap: int = 4096
    ev_cap: int = 1024
    keep_columns: tuple[int, ...] | None = None
    min_spacing: float = 0.0
    max_bytes: float | None = None
    what: str = "the run"
    rows: list[np.ndarray] = field(default_factory=list)
    ev_t: list[np.ndarray] = field(default_factory=list)
    ev_i: list[np.ndarray] = field(default_factory=list)
    wall: float = 0.0

    def __post_init__(self) -> None:
        from hgchan.channel import _rodas as core

        self._core = core
        if self.noisy:  # the model's variant compiled with the noise code (_rodas.specialise)
            self.advance = getattr(self.advance, "with_noise", self.advance)
            self.kernel_name += " with chemical noise" if self.kernel_name else ""
        self.y = np.array(self.y0, dtype=float)
        self.p = np.array(self.p, dtype=float)
        self.modes = np.array(self.modes, dtype=np.int64)
        self.ctl = np.zeros(core.N_CTL)
        self.ctl[core.C_T] = float(self.segments[0][0])
        self.ctl[core.C_H] = self.h0
        self.ctl[core.C_ERRACC] = 1.0
        self.ictl = np.zeros(core.N_ICTL, dtype=np.int64)
        self.opts = np.zeros(core.N_OPTS)
        o = self.opts
        o[core.O_RTOL], o[core.O_ATOL], o[core.O_MERGE] = self.rtol, self.atol, self.merge_tol
        o[core.O_NOISEDT], o[core.O_HMIN] = self.noise_dt, self.hmin
        o[core.O_ROOT_G] = 1e-4 * self.rtol if self.root_g is None else self.root_g
        o[core.O_ROOT_ABS] = self.root_abs
        gels = self.modes.shape[0]  # one chatter record per gel
        self.swt = np.full((gels, core.CHATTER_SWITCHES), -1e300)
        self.swn = np.zeros(gels, dtype=np.int64)
        self.segs = tuple(np.ascontiguousarray(a, dtype=float) for a in self.segments)
        # the core keeps BUFFER_MARGIN + 2 gels free (what one step may add, _rodas), so a
        # buffer holds at least 16 rows or events beyond that
        least = core.BUFFER_MARGIN + 2 * gels + 16
        self.rec_cap, self.ev_cap = max(self.rec_cap, least), max(self.ev_cap, least)
        self._rec = np.empty((self.rec_cap, self.rec_width))
        self._evt = np.empty(self.ev_cap)
        self._evi = np.empty((self.ev_cap, 3), dtype=np.int64)
        self.rows_seen = 0  # rows the core produced (all of them kept without keep_columns)
        self._index: list[np.ndarray] = []  # with keep_columns: each kept row's number
        self._needed: list[np.ndarray] = []  # and whether the columns need it
        self._stride, self._spare = 1, 0
        self._bin = -math.inf  # with min_spacing: the bin of the last row seen
        self._tail: np.ndarray | None = None  # and that row, when it was not kept
        if self.max_bytes is None and self.record:
            from hgchan import budget

            self.max_bytes = (budget.memory_limit() - budget.BASE_BYTES) / budget.COPIES
        self.flags = ((core.F_RECORD if self.record else 0) | (core.F_JUMPS if self.jumps else 0)
                      | (core.F_NOISY if self.noisy else 0))

    # ------------------------------------------------------------------ state
    @property
    def t(self) -> float:
        return float(self.ctl[self._core.C_T])

    @property
    def t_end(self) -> float:
        return float(self.segs[0][-1])

    @property
    def status(self) -> int:
        return int(self.ictl[self._core.I_STATUS])

    @property
    def fail_time(self) -> float:
        return float(self.ctl[self._core.C_INFO_T])

    @property
    def fail_variable(self) -> int:
        return int(self.ictl[self._core.I_VAR])

    @property
    def counters(self) -> dict[str, int]:
        c, i = self._core, self.ictl
        steps, rejected, root = int(i[c.I_STEPS]), int(i[c.I_REJECTED]), int(i[c.I_ROOT])
        return {"steps": steps, "rejected": rejected, "jac_evals": int(i[c.I_JAC]),
                "root_steps": root,
                "rhs_evals": self.rhs_per_step * (steps + rejected + root)
                + self.rhs_per_jacobian * int(i[c.I_JAC]) + int(i[c.I_RATES])}

    # ------------------------------------------------------------------ running
    def step_chunk(self, t_stop: float = math.inf) -> int:
        """One call of the compiled code; returns the core's DONE, MORE or FAILED."""
        c = self._core
        budget = self.chunk_steps
        if self.max_steps is not None:
            used = int(self.ictl[c.I_STEPS] + self.ictl[c.I_REJECTED])
            budget = min(budget, self.max_steps - used)
            if budget <= 0:
                self.ictl[c.I_STATUS] = c.FAIL_STEPS
                self.ctl[c.C_INFO_T] = self.t
                return c.FAILED
        self.ictl[c.I_NREC] = 0
        self.ictl[c.I_NEV] = 0
        start = time.perf_counter()
        args = (self.y, self.p, self.modes, self.ws, self.ctl, self.ictl, self.opts, self.swt,
                self.swn, *self.segs, float(t_stop), int(budget), self._rec, self._evt,
                self._evi, self.flags, int(self.seed))
        if self.kernel_name:
            announce_compile(self.advance, args, self.kernel_name)
            self.kernel_name = ""
        result = self.advance(*args)
        self.wall += time.perf_counter() - start
        nrec, nev = int(self.ictl[c.I_NREC]), int(self.ictl[c.I_NEV])
        if nrec:
            self._store(self._rec[:nrec], self._evt[:nev])
            self._check_kept()
        if nev:
            self.ev_t.append(self._evt[:nev].copy())
            self.ev_i.append(self._evi[:nev].copy())
        return int(result)

    def run(self, *, stops: np.ndarray | None = None,
            on_stop: Callable[[float], None] | None = None,
            progress: Callable[[float, float], None] | None = None,
            progress_every: float = 0.25, what: str = "run") -> bool:
        """Integrate to the end of the schedule. Returns False on a numerical failure (see
        :attr:`status`); raises :class:`~hgchan.errors.Interrupted` on Ctrl-C, SIGTERM or a
        ``KeyboardInterrupt`` from a callback, saying how far it got.

        Args:
            stops: increasing times where the run stops exactly (a step ends there) and
                calls ``on_stop(t)`` and ``progress`` (snapshots, progress chunks).
            progress: ``progress(t, t_end)`` at every stop and at least every
                ``progress_every`` seconds of wall time.
        """
        c = self._core
        last_report = time.perf_counter()
        stops = np.empty(0) if stops is None else np.asarray(stops, dtype=float)
        k = int(np.searchsorted(stops, self.t, side="right"))
        with interrupt_flag() as flag:
            try:
                while True:
                    t_stop = float(stops[k]) if k < stops.size else math.inf
                    result = self.step_chunk(t_stop)
                    if result == c.FAILED:
                        return False
                    if flag:
                        raise Interrupted(self._stopped_line(flag[0], what), 128 + flag[0])
                    done = result == c.DONE
                    at_stop = k < stops.size and self.t >= t_stop
                    if at_stop:
                        k += 1
                        if on_stop is not None:
                            on_stop(self.t)
                    now = time.perf_counter()
                    if progress is not None and (done or at_stop
                                                 or now - last_report >= progress_every):
                        last_report = now
                        progress(self.t, self.t_end)
                    if done:
                        return True
            except Interrupted:
                raise
            except KeyboardInterrupt:
                raise Interrupted(self._stopped_line(signal.SIGINT, what), 130) from None

    def _check_kept(self) -> None:
        """Raise :class:`InputError` on the duration once the kept rows exceed
        :attr:`max_bytes` (the class docstring)."""
        if self.max_bytes is None or 8.0 * self.rows_seen * self.rec_width <= self.max_bytes:
            return  # no more can be kept than was seen
        kept = sum(r.nbytes for r in self.rows)
        if kept <= self.max_bytes:
            return
        from hgchan import budget

        t0, t1 = float(self.segs[0][0]), self.t_end
        rate = self.rows_seen / max(self.t - t0, 1e-300)
        raise InputError(
            "duration", t1 - t0,
            f"{self.what} kept {budget.human(kept)} of rows by tau {self.t - t0:.4g} of "
            f"{t1 - t0:.4g} ({rate:.3g} rows per tau; {budget.COPIES} copies of them would "
            f"pass the limit of {budget.human(budget.COPIES * self.max_bytes)}); stopped "
            "there: send a shorter message, set HGCHAN_MEMORY_LIMIT, or slow the fastest "
            "gel (kappa, A, B)")

    def _stopped_line(self, signum: int, what: str = "") -> str:
        return stopped_line(signum, self.t, self.t_end, what, self.wall)

    def _store(self, rec: np.ndarray, event_t: np.ndarray | None = None) -> None:
        """Keep one chunk's rows: all of them, with ``min_spacing`` those :meth:`_thin`
        keeps (``event_t``: the chunk's event times), or with ``keep_columns`` the rows
        those columns need plus every ``stride``-th row.

        A row is needed unless its ``keep_columns`` equal exactly those of the rows before
        and after it; the first and last rows of a chunk are always needed. A dropped row
        lies on the straight line between its kept neighbours in those columns (they are
        all equal there), so their piecewise-linear record, jump pairs included, is the
        same function as the full record's. Every ``stride``-th row is kept too: all rows
        while there are at most ``2 MIN_KEPT_ROWS`` spare ones (the record is then the
        full record), and the stride doubles whenever the spare rows exceed that, so the
        record never has fewer than :data:`MIN_KEPT_ROWS` rows once it is compacted.
        """
        n = rec.shape[0]
        index = self.rows_seen + np.arange(n, dtype=np.int64)
        self.rows_seen += n
        if self.min_spacing > 0:
            self._thin(rec, np.empty(0) if event_t is None else event_t)
            return
        if self.keep_columns is None:
            self.rows.append(rec.copy())
            return
        cols = rec[:, list(self.keep_columns)]
        same = np.all(cols[1:] == cols[:-1], axis=1)
        needed = np.ones(n, dtype=bool)
        needed[1:-1] = ~(same[:-1] & same[1:])
        keep = needed | (index % self._stride == 0)
        self.rows.append(rec[keep])
        self._index.append(index[keep])
        self._needed.append(needed[keep])
        self._spare += int(np.count_nonzero(keep & ~needed))
        while self._spare > 2 * MIN_KEPT_ROWS:
            self._stride *= 2
            self._spare = 0
            for k, (idx, need) in enumerate(zip(self._index, self._needed)):
                sel = need | (idx % self._stride == 0)
                self.rows[k], self._index[k], self._needed[k] = (
                    self.rows[k][sel], idx[sel], need[sel])
                self._spare += int(np.count_nonzero(sel & ~need))

    def _thin(self, rec: np.ndarray, event_t: np.ndarray) -> None:
        """Keep the rows of one chunk (time in column 0) that a record of spacing
        ``min_spacing`` (Delta) needs: the first row in each bin ``[k Delta, (k + 1)
        Delta)``, every row at an event's time (``event_t``, the rows the core writes
        after a switch) or at a strain step (the segments' switch times), and, in
        :meth:`trace_rows`, the run's last row.

        A run then keeps at most ``span / Delta + 1`` ordinary rows, whatever its step
        count, plus one per event and strain step. Two kept ordinary rows are at most
        ``Delta + h`` apart (h the largest step, ``noise_dt`` when noisy), and the rows
        between them are dropped only where no event or step lies: the kept rows are a
        sampling of the same trajectory, the bins fixed in tau (so the record does not
        depend on how the run was chunked).
        """
        t = rec[:, 0]
        bins = np.floor(t / self.min_spacing)
        keep = np.empty(t.size, dtype=bool)
        keep[0] = bins[0] != self._bin
        keep[1:] = bins[1:] != bins[:-1]
        keep |= np.isin(t, event_t) | np.isin(t, self.segs[0])
        self._bin = float(bins[-1])
        self.rows.append(rec[keep])
        self._tail = None if keep[-1] else rec[-1].copy()

    # ------------------------------------------------------------------ results
    def trace_rows(self) -> np.ndarray:
        """The recorded rows, in one array (which then replaces the chunks: the record is
        not held twice)."""
        if self._tail is not None:  # min_spacing: the last row ends the record
            self.rows.append(self._tail[None, :])
            self._tail = None
        if not self.rows:
            return np.empty((0, self.rec_width))
        rows = np.concatenate(self.rows)
        self.rows[:] = [rows]
        for parts in (self._index, self._needed):
            if parts:
                parts[:] = [np.concatenate(parts)]
        return rows

    @property
    def compacted(self) -> bool:
        """Whether rows were dropped (``keep_columns``): the record is not every step."""
        return self.keep_columns is not None and self._stride > 1

    def events(self) -> tuple[np.ndarray, np.ndarray]:
        if not self.ev_t:
            return np.empty(0), np.empty((0, 3), dtype=np.int64)
        return np.concatenate(self.ev_t), np.concatenate(self.ev_i)
