"""Running a sweep (:func:`run_sweep`): the cells of a grid computed by an executor
(:mod:`~hgchan.analysis.sweep.executors`) and written to the results file as they finish.

Workers only compute; this process writes each cell to the
:class:`~hgchan.analysis.store.ResultStore` as soon as it completes, in its own transaction
(a chunk likewise, and the cell once its chunks decide it:
:mod:`~hgchan.analysis.sweep.chunks`). Cells already in the store for the same run key are
skipped, so rerunning an interrupted command resumes it; cells are claimed before they are
computed (:mod:`~hgchan.analysis.sweep.claims`), so sweeps sharing a file split them.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Callable, Iterable

from hgchan.analysis.sweep.chunks import ChunkResults
from hgchan.analysis.sweep.claims import Claims
from hgchan.analysis.sweep.executors import Executor, Signals
from hgchan.analysis.sweep.settings import model_record, run_key
from hgchan.analysis.sweep.tasks import CellGrid, CellTask, cell_tasks

if TYPE_CHECKING:
    from hgchan.analysis.store import ResultStore
    from hgchan.analysis.sweep.grid import GridAxis
    from hgchan.analysis.sweep.settings import SweepSettings
    from hgchan.protocols import Protocol
    from hgchan.scenes import Scene

__all__ = ["Callback", "SweepSummary", "run_sweep"]


@dataclass
class SweepSummary:
    """What one :func:`run_sweep` call did.

    Once a sweep has run to its end, ``total = skipped + computed + duplicate +
    len(failed)``: ``skipped`` counts the cells found in the store (at the start, or
    finished by another sweep on the same file before their turn came), ``duplicate`` the
    cells another sweep wrote first while this one computed them too (claims prevent
    that, so it stays 0 unless a claim was taken over from a process thought dead). A
    chunked cell counts once: ``computed`` if this sweep's chunk completed it, ``skipped``
    if another sweep's did, failed if a chunk it needs raised.
    """

    run_key: str
    total: int
    skipped: int
    computed: int = 0
    duplicate: int = 0
    failed: list[tuple[str, str]] = field(default_factory=list)
    wall_time: float = 0.0
    computed_keys: list[str] = field(default_factory=list)
    #: the earlier invocations on this file found dead (``kill -9``, a crash): their pids
    died: list[int] = field(default_factory=list)


Callback = Callable[[CellTask, "dict[str, Any] | BaseException"], None]


def _stderr_note(message: str) -> None:
    import sys

    sys.stderr.write(f"warning: {message}\n")
    sys.stderr.flush()


def run_sweep(store: ResultStore, scene: Scene, protocol: Protocol, axes: list[GridAxis],
              settings: SweepSettings, *, workers: int = 1, scheduler: Any = None,
              command: str = "", on_start: Callable[[int, int], None] | None = None,
              on_result: Callback | None = None,
              on_note: Callable[[str], None] | None = None,
              on_chunk: Callback | None = None,
              resume: str = "the same command resumes") -> SweepSummary:
    """Run (or resume) a sweep, writing each finished cell to ``store`` at once.

    Each cell is claimed in the store before it is computed, so sweeps sharing a file
    split the cells between them; at the end a sweep waits for the cells another one is
    still computing (and takes over those it drops).

    Args:
        workers: local processes; 1 runs the cells in this process.
        scheduler: a Dask scheduler address (``"tcp://host:7786"``) or a
            ``distributed.Client``; overrides ``workers``.
        command: the command line, recorded in the store.
        on_start: called with (cells to compute, cells skipped) before the first cell.
        on_result: called after each cell is stored, with its task and its record or the
            exception it raised. An exception raised by the callback (e.g.
            ``KeyboardInterrupt``) stops the sweep; the stored cells stay.
        on_chunk: called after each chunk of a chunked cell is stored (or failed), with
            its task (``task.chunk`` its index) and its record or exception; as
            ``on_result`` besides (which is called once per cell, chunked or not).
        on_note: called with one line for the user (an earlier sweep on the file died);
            default: ``warning: ...`` on stderr.
        resume: how to resume, for the interruption's message (``hgchan.sweep`` on a
            temporary store, which it removes, says instead that nothing was kept).

    Raises:
        hgchan.errors.Interrupted: on Ctrl-C (SIGINT) or SIGTERM, after the invocation is
            recorded as ``interrupted``; the stored cells stay, and the same call resumes.
    """
    t0 = time.perf_counter()
    grid = cell_tasks(scene, protocol, axes, settings)
    key = run_key(scene, protocol, settings)
    _register_run(store, key, scene, protocol, settings, axes, command)
    died = _reap_dead(store, on_note or _stderr_note)
    done = store.finished_cells(key)
    todo = [i for i, k in enumerate(grid.keys()) if k not in done]
    summary = SweepSummary(key, len(grid), len(grid) - len(todo), died=died)
    executor = Executor(scheduler, workers, len(todo))
    invocation = store.start_invocation(key, command, [a.to_dict() for a in axes],
                                        executor.name, len(grid), summary.skipped)
    source = Claims(store, key, invocation, _in_order(grid, todo), summary)
    chunked = ChunkResults(store, key, source.splits, summary, on_result)
    signals = Signals()
    results = executor.results(source, signals)
    if on_start is not None:
        on_start(len(todo), summary.skipped)
    status = "interrupted"
    try:
        with signals:
            for task, result in results:
                if task.chunk is None:
                    _store_cell(store, summary, task, result)
                    callback = on_result
                else:
                    chunked.add(task, result)
                    callback = on_chunk
                if callback is not None:
                    callback(task, result)
            chunked.finish()
        status = "failed" if summary.failed else "finished"
    except KeyboardInterrupt:
        raise signals.interrupted(
            f"{summary.computed} cells ({summary.skipped + summary.computed} of "
            f"{summary.total} in {store.path}; {resume})") from None
    except Exception:
        status = "failed"
        raise
    finally:
        close = getattr(results, "close", None)
        if close is not None:
            close()
        summary.wall_time = time.perf_counter() - t0
        store.end_invocation(invocation, summary.computed, len(summary.failed), status)
    return summary


def _register_run(store: ResultStore, key: str, scene: Scene, protocol: Protocol,
                  settings: SweepSettings, axes: list[GridAxis], command: str) -> None:
    """Record what fixes the run's cells in the store (once per run key)."""
    from hgchan import __version__
    from hgchan.protocols import protocol_to_toml
    from hgchan.scenes import scene_to_toml

    store.register_run(key, {
        "hgchan_version": __version__, "scene_name": scene.name,
        "protocol_name": protocol.name, "scene_toml": scene_to_toml(scene),
        "scene": model_record(scene), "protocol_toml": protocol_to_toml(protocol),
        "protocol": model_record(protocol), "settings": settings.to_dict(),
        "grid": [a.to_dict() for a in axes], "command": command})


def _reap_dead(store: ResultStore, note: Callable[[str], None]) -> list[int]:
    """Mark the earlier invocations on the file that died as such, each with a note; their
    pids."""
    died = store.reap_dead_invocations()
    for row in died:
        note(f"an earlier sweep on {store.path} (pid {row['pid']}, started "
             f"{row['started']}) died before it finished; marked it as died")
    return [int(r["pid"]) for r in died]


def _in_order(grid: CellGrid, todo: list[int]) -> Iterable[CellTask]:
    """The cells ``todo`` of ``grid`` in the order they are handed out."""
    if grid.eager:
        # longest cells first: the last cells to finish are short ones (results do not
        # depend on the order)
        return sorted((grid[i] for i in todo), key=lambda t: -t.cost)
    return (grid[i] for i in todo)  # validated one by one as they are claimed


def _store_cell(store: ResultStore, summary: SweepSummary, task: CellTask,
                result: Any) -> None:
    """Write a whole cell's record, or its failure, and count it."""
    if isinstance(result, BaseException):
        summary.failed.append((task.cell_key, f"{type(result).__name__}: {result}"))
        store.write_failure(summary.run_key, task.cell_key, task.params,
                            summary.failed[-1][1])
    elif store.write_cell(summary.run_key, task.cell_key, task.params, result):
        summary.computed += 1
        summary.computed_keys.append(task.cell_key)
    else:
        summary.duplicate += 1
