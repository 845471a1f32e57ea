"""Chunks: a cell with a large symbol budget, computed in pieces on any worker, decided the
same whoever computed them.

A cell whose ``max_symbols`` exceeds
:attr:`~hgchan.analysis.sweep.settings.SweepSettings.chunk_symbols` (default 10^4, rounded
down to whole messages) is split into chunks ``0..n-1`` of that many symbols. Chunk ``i``
draws from the ``i``-th child of the cell's seed sequence
(:func:`~hgchan.analysis.sweep.seeding.chunk_rng`, ``SeedSequence.spawn``), stops at its
budget or at ``target_errors`` errors of its own, and runs on any worker; the main process
stores each chunk in its own transaction and, in the same transaction, the cell once the
stored chunks decide it: the first chunk ``k`` at which the errors of chunks ``0..k`` reach
the target, or the last chunk (:func:`chunk_decision`), the counts of chunks ``0..k`` added
in chunk order (:func:`merge_chunks`). So the table is the same bit for bit whatever ran the
chunks and in which order they finished; chunks computed past ``k`` by idle workers are kept
in the store but left out of the cell; an interrupted sweep resumes without recomputing a
stored chunk. Memory stays bounded: a chunk keeps counts only (the batch path sends at most
:data:`~hgchan.analysis.sweep.cells.CALL_SYMBOLS` symbols per compiled call), whatever the
cell's budget, plus, for a whole cell or chunk 0, a sample of its first windows
(:class:`~hgchan.analysis.sweep.tallies.CellSample`,
:attr:`~hgchan.analysis.sweep.settings.SweepSettings.sample_windows`; stored with the cell
or chunk 0, for ``report``'s eye diagram and decision regions). A cell of one chunk is
computed as before (same generator, same run key).

:class:`Splits` and :class:`ChunkResults` are the running sweep's side: which chunks to
hand out, and what to do with each chunk's result.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any, Iterable, Iterator

from hgchan.analysis.sweep.tallies import cell_tally

if TYPE_CHECKING:
    from hgchan.analysis.store import ResultStore
    from hgchan.analysis.sweep.run import Callback, SweepSummary
    from hgchan.analysis.sweep.tasks import CellTask

__all__ = ["ChunkResults", "Split", "Splits", "chunk_decision", "merge_chunks"]


def chunk_decision(errors: Sequence[tuple[int, int]], chunks: int,
                   target_errors: int) -> int | None:
    """The last chunk of a cell's result, from its stored ``(chunk, errors)`` pairs in
    chunk order; ``None`` while undecided.

    The cell stops at the first chunk ``k`` at which the errors of chunks ``0..k`` reach
    ``target_errors``, or at the last chunk. Only a prefix without gaps counts, so the
    answer does not depend on which chunks finished first; chunks after ``k`` (computed
    ahead by idle workers) are left out.

    >>> chunk_decision([(0, 3), (1, 4), (3, 9)], chunks=5, target_errors=7)
    1
    >>> chunk_decision([(0, 3), (2, 9)], chunks=5, target_errors=7) is None
    True
    >>> chunk_decision([(0, 0), (1, 0)], chunks=2, target_errors=7)
    1
    """
    total = 0
    for expect, (index, count) in enumerate(errors):
        if index != expect:
            return None
        total += count
        if total >= target_errors or index == chunks - 1:
            return index
    return None


def merge_chunks(task: CellTask, chunks: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """The record of a cell from the records of its chunks ``0..k`` (in chunk order, as
    :meth:`~hgchan.analysis.store.ResultStore.write_chunk` passes them): the raw sums
    added in that order (:meth:`SymbolTally.add_partial`), so the record is the same
    bit for bit whoever computed the chunks."""
    from hgchan.protocols import Protocol as ProtocolModel
    from hgchan.scenes import Scene as SceneModel

    protocol = ProtocolModel.model_validate(task.protocol)
    tally = cell_tally(SceneModel.model_validate(task.scene), protocol)
    noise = 0
    for row in chunks:
        partial = dict(row["partial"])
        noise += int(partial.pop("noise_seeds"))
        tally.add_partial(partial)
    record = tally.to_record()
    record.update(noise_seeds=noise, wall_time=float(sum(r["wall_time"] for r in chunks)),
                  worker=",".join(sorted({str(r["worker"]) for r in chunks})))
    return record


@dataclass
class Split:
    """Where one chunked cell of this sweep stands."""

    task: CellTask
    #: chunks of it this sweep is computing
    inflight: set[int] = field(default_factory=set)
    #: no chunk after this one can be part of the cell (a chunk reached the target alone)
    limit: int = 2**62
    #: the first chunk that failed, and its message
    failure: tuple[int, str] | None = None
    #: how the cell ended for this sweep: "computed", "skipped", "failed"
    outcome: str | None = None


class Splits:
    """The chunked cells of a sweep: which chunks to hand out (:meth:`units`), and each
    cell's outcome exactly once (:meth:`conclude`), so the summary's counts add up."""

    def __init__(self, summary: SweepSummary):
        self.summary = summary
        self.cells: dict[str, Split] = {}

    def units(self, tasks: Iterable[CellTask]) -> Iterator[CellTask]:
        """The tasks, a chunked cell as its chunks in index order; a cell's chunks stop
        once it is decided (looked at lazily, as each unit is claimed)."""
        for task in tasks:
            n = task.settings.chunks
            if n == 1:
                yield task
                continue
            split = self.cells.setdefault(task.cell_key, Split(task))
            for i in range(n):
                if split.outcome is not None or split.failure is not None or i > split.limit:
                    break
                yield replace(task, chunk=i)

    def conclude(self, key: str, outcome: str) -> bool:
        """Record a cell's outcome unless it has one; whether this call recorded it."""
        split = self.cells[key]
        if split.outcome is not None:
            return False
        split.outcome = outcome
        if outcome == "skipped":
            self.summary.skipped += 1
        return True

    def open(self) -> list[Split]:
        return [c for c in self.cells.values() if c.outcome is None]


class ChunkResults:
    """What :func:`run_sweep` does with the result of a chunk: store it (and the cell,
    once its stored chunks decide it: :func:`chunk_decision`, :func:`merge_chunks`, in the
    store's transaction), and conclude the cell once: computed, skipped (another sweep
    wrote it) or failed (a chunk it needs raised)."""

    def __init__(self, store: ResultStore, key: str, splits: Splits,
                 summary: SweepSummary, on_result: Callback | None):
        self.store, self.key, self.splits = store, key, splits
        self.summary, self.on_result = summary, on_result

    def _rules(self, task: CellTask) -> tuple[Any, Any]:
        st = task.settings
        cell = replace(task, chunk=None)
        return ((lambda rows: chunk_decision(rows, st.chunks, st.target_errors)),
                (lambda rows: merge_chunks(cell, rows)))

    def add(self, task: CellTask, result: Any) -> None:
        split = self.splits.cells[task.cell_key]
        split.inflight.discard(task.chunk)
        if isinstance(result, BaseException):
            message = f"chunk {task.chunk}: {type(result).__name__}: {result}"
            self.store.write_failure(self.key, task.cell_key, task.params, message,
                                     chunk=task.chunk)
            if split.failure is None or task.chunk < split.failure[0]:
                split.failure = (int(task.chunk), message)
        else:
            if result["errors"] >= task.settings.target_errors:
                split.limit = min(split.limit, int(task.chunk))
            decide, merge = self._rules(task)
            state, record = self.store.write_chunk(self.key, task.cell_key, task.chunk,
                                                   task.params, result, decide, merge)
            self._ended(split, state, record)
        self._check_failed(split)

    def _ended(self, split: Split, state: str, record: Any) -> None:
        key = split.task.cell_key
        if state == "merged" and self.splits.conclude(key, "computed"):
            self.summary.computed += 1
            self.summary.computed_keys.append(key)
            if self.on_result is not None:
                self.on_result(split.task, record)
        elif state == "exists":
            self.splits.conclude(key, "skipped")

    def _check_failed(self, split: Split) -> None:
        """A failed chunk fails the cell once no chunk before it is still in flight here
        (one of those may still decide the cell before the failed chunk)."""
        if split.outcome is not None or split.failure is None:
            return
        index, message = split.failure
        if any(i < index for i in split.inflight):
            return
        decide, merge = self._rules(split.task)
        state, record = self.store.merge_chunks(self.key, split.task.cell_key,
                                                split.task.params, decide, merge)
        if state != "open":
            self._ended(split, state, record)
        elif self.splits.conclude(split.task.cell_key, "failed"):
            self.summary.failed.append((split.task.cell_key, message))
            if self.on_result is not None:
                self.on_result(split.task, RuntimeError(message))

    def finish(self) -> None:
        """At the end of the sweep: every chunked cell gets its outcome (one whose last
        chunks another sweep stored is found stored, or merged here)."""
        for split in self.splits.open():
            decide, merge = self._rules(split.task)
            state, record = self.store.merge_chunks(self.key, split.task.cell_key,
                                                    split.task.params, decide, merge)
            if state != "open":
                self._ended(split, state, record)
                continue
            if split.failure is None:
                split.failure = (-1, "undecided: chunks missing after the sweep ended")
            self._check_failed(split)
