"""Executors: where the cells are computed. Serially in this process (``workers = 1``), on
local cores (:class:`concurrent.futures.ProcessPoolExecutor`, spawned workers) or on a Dask
cluster (``scheduler = "tcp://host:port"``, or a ``distributed.Client``); :class:`Executor`
picks one. Each yields ``(task, result or exception)`` as cells finish; workers only
compute (:func:`~hgchan.analysis.sweep.cells.run_cell`, looked up here), and the caller
stores.
"""

from __future__ import annotations

import hashlib
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Callable, Iterator

from hgchan.analysis.sweep.cells import run_cell
from hgchan.analysis.sweep.claims import CLAIM_POLL_S, WAIT, Claims
from hgchan.errors import InputError

if TYPE_CHECKING:
    from hgchan.analysis.sweep.tasks import CellTask

__all__ = ["DASK_CONNECT_TIMEOUT", "Executor", "Signals"]


#: how long to wait for a Dask scheduler to answer
DASK_CONNECT_TIMEOUT = "20s"


class Signals:
    """While a sweep runs: SIGTERM (and SIGINT, unless something else handles it) raise
    :class:`KeyboardInterrupt` in the main thread, and the signal is remembered."""

    def __init__(self) -> None:
        self.received: int | None = None
        self._old: dict[int, Any] = {}

    def __enter__(self) -> Signals:
        import signal
        import threading

        if threading.current_thread() is not threading.main_thread():
            return self
        for sig, default in ((signal.SIGINT, signal.default_int_handler),
                             (signal.SIGTERM, signal.SIG_DFL)):
            if signal.getsignal(sig) is default:
                self._old[sig] = signal.signal(sig, self._handle)
        return self

    def _handle(self, signum: int, frame: Any) -> None:
        self.received = signum
        raise KeyboardInterrupt

    def __exit__(self, *exc: Any) -> None:
        import signal

        for sig, old in self._old.items():
            signal.signal(sig, old)

    def interrupted(self, done: str) -> Any:
        """The :class:`~hgchan.errors.Interrupted` to raise, ``done`` saying what was done."""
        import signal

        from hgchan.errors import Interrupted

        from hgchan import signals

        number = self.received or signals.last() or signal.SIGINT
        return Interrupted(f"interrupted ({signal.Signals(number).name}) after {done}",
                           128 + int(number))


def _serial(source: Claims, signals: Signals) -> Iterator[tuple[CellTask, Any]]:
    while (task := source.next()) is not None:
        if task is WAIT:
            time.sleep(CLAIM_POLL_S)
            continue
        try:
            result = run_cell(task)
        except Exception as exc:  # noqa: BLE001 - a failed cell is recorded, not fatal
            if signals.received is not None:
                # a signal arrived inside compiled code, which turned the interrupt
                # into another error: the cell did not fail, the user stopped it
                raise KeyboardInterrupt from exc
            result = exc
        yield task, result


def _fill(source: Claims, submit: Callable[[CellTask], Any], inflight: dict[Any, CellTask],
          limit: int) -> bool:
    """Submit claimed cells until ``limit`` are in flight; whether cells held by other
    sweeps remain to look at later."""
    while len(inflight) < limit:
        task = source.next()
        if task is None:
            return False
        if task is WAIT:
            return True
        inflight[submit(task)] = task
    return False


def _process_pool(source: Claims, workers: int) -> Iterator[tuple[CellTask, Any]]:
    import multiprocessing
    import os
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    from concurrent.futures.process import BrokenProcessPool

    # spawn, not fork: this process may run threads (rich's progress refresh)
    from hgchan.processes import stop_pool, worker_init

    pool = ProcessPoolExecutor(max_workers=workers, initializer=worker_init,
                               initargs=(os.getpid(),),
                               mp_context=multiprocessing.get_context("spawn"))
    inflight: dict[Any, CellTask] = {}
    finished = False
    try:
        while True:
            # a bounded window: cells are claimed as workers free up, not all at once
            waiting = _fill(source, lambda t: pool.submit(run_cell, t), inflight,
                            2 * workers)
            if not inflight:
                if not waiting:
                    break
                time.sleep(CLAIM_POLL_S)
                continue
            done, _ = wait(list(inflight), timeout=CLAIM_POLL_S if waiting else None,
                           return_when=FIRST_COMPLETED)
            for fut in done:
                task = inflight.pop(fut)
                exc = fut.exception()
                if isinstance(exc, BrokenProcessPool):
                    # a worker died (killed, out of memory, or a script without a
                    # ``__main__`` guard): no cell can finish; the stored ones stay
                    raise exc
                yield task, exc if exc is not None else fut.result()
        finished = True
    finally:  # interrupted or failed: the cells in flight stop too (processes.stop_pool)
        stop_pool(pool, finished)


def _dask(source: Claims, scheduler: Any) -> Iterator[tuple[CellTask, Any]]:
    try:
        import distributed
    except ImportError:
        raise InputError("scheduler", scheduler, "needs dask.distributed: "
                         "pip install 'dask[distributed]'") from None
    own = not isinstance(scheduler, distributed.Client)
    if own:
        try:
            client = distributed.Client(scheduler, timeout=DASK_CONNECT_TIMEOUT)
        except (OSError, TimeoutError, ValueError) as err:
            raise InputError("scheduler", scheduler, f"cannot connect: {err}") from None
    else:
        client = scheduler
    inflight: dict[Any, CellTask] = {}
    ready = distributed.as_completed()

    def submit(t: CellTask) -> Any:
        fut = client.submit(run_cell, t, pure=False,
                            key=f"hgchan-cell-{hashlib.sha1(t.cell_key.encode()).hexdigest()}"
                                f"-{time.monotonic_ns()}")
        ready.add(fut)
        return fut

    try:
        while True:
            threads = sum(client.nthreads().values())
            waiting = _fill(source, submit, inflight, max(2, 2 * threads))
            if not inflight:
                if not waiting:
                    break
                time.sleep(CLAIM_POLL_S)
                continue
            fut = next(ready)
            task = inflight.pop(fut)
            yield task, fut.exception() if fut.status == "error" else fut.result()
    finally:
        for fut in inflight:
            fut.cancel()
        if own:
            client.close()


@dataclass(frozen=True)
class Executor:
    """Where a sweep's cells run: a Dask cluster if ``scheduler`` is given (an address or
    a ``distributed.Client``), local processes if more than one worker and one cell,
    else this process.

    >>> Executor(None, workers=4, cells=1).name
    'serial'
    >>> Executor(None, workers=4, cells=9).name
    'processes 4'
    """

    scheduler: Any
    #: local processes asked for
    workers: int
    #: cells (and whole cells of chunks) left to compute
    cells: int

    @property
    def name(self) -> str:
        """As the results file records it (``invocations.executor``)."""
        if self.scheduler is not None:
            return f"dask {self.scheduler if isinstance(self.scheduler, str) else 'client'}"
        if self.workers > 1 and self.cells > 1:
            return f"processes {self.workers}"
        return "serial"

    def results(self, source: Claims, signals: Signals) -> Iterator[tuple[CellTask, Any]]:
        """``(task, record or exception)`` of each cell ``source`` hands out, as they
        finish; ``signals`` tells a stopped cell from a failed one in this process."""
        if self.scheduler is not None:
            return _dask(source, self.scheduler)
        if self.name != "serial":
            return _process_pool(source, min(self.workers, self.cells))
        return _serial(source, signals)
