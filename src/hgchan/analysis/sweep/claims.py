"""Claims: each cell (and chunk) is claimed in the results file before it is computed, so
sweeps sharing a file split the cells between them and never compute one twice
(:class:`Claims`, the source the executors draw their work from)."""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Any, Iterable

from hgchan.analysis.sweep.chunks import Splits

if TYPE_CHECKING:
    from hgchan.analysis.store import ResultStore
    from hgchan.analysis.sweep.run import SweepSummary
    from hgchan.analysis.sweep.tasks import CellTask

__all__ = ["CLAIM_POLL_S", "WAIT", "Claims"]


#: seconds between looks at the cells another sweep on the same file is computing
CLAIM_POLL_S = 0.5
#: :meth:`Claims.next`: no cell can be claimed now (others are computing them)
WAIT: Any = object()


class Claims:
    """Hands out the cells (and chunks) to compute, each claimed in the store first
    (:meth:`~hgchan.analysis.store.ResultStore.claim_cell`), so two sweeps on one file never
    compute one twice. Those another sweep holds are looked at again later: taken over if
    it drops them (it died, or they failed), counted as skipped once it stores the cell."""

    def __init__(self, store: ResultStore, key: str, invocation: int,
                 tasks: Iterable[CellTask], summary: SweepSummary,
                 splits: Splits | None = None):
        self.store, self.key, self.invocation, self.summary = store, key, invocation, summary
        self.splits = splits or Splits(summary)
        self._fresh = iter(self.splits.units(tasks))
        self._held: list[CellTask] = []
        self._next_look = 0.0

    def _claim(self, task: CellTask) -> CellTask | None:
        state = self.store.claim_cell(self.key, task.cell_key, self.invocation, task.chunk)
        if task.chunk is not None:
            split = self.splits.cells[task.cell_key]
            if split.outcome is not None or split.failure is not None or \
                    task.chunk > split.limit:  # not needed any more
                if state == "claimed":
                    self.store.release_claim(self.key, task.cell_key, task.chunk)
                return None
            if state == "claimed":
                split.inflight.add(task.chunk)
                return task
            if state == "finished":
                self.splits.conclude(task.cell_key, "skipped")
            elif state == "busy":
                self._held.append(task)
            return None  # "stored": computed before, resumed without it
        if state == "claimed":
            return task
        if state == "finished":
            self.summary.skipped += 1
        else:
            self._held.append(task)
        return None

    def next(self) -> Any:
        """The next claimed task; :data:`WAIT` if only cells held by others remain and it
        is too early to look again; ``None`` when no cell is left."""
        for task in self._fresh:
            if self._claim(task) is not None:
                return task
        if not self._held:
            return None
        if time.monotonic() < self._next_look:
            return WAIT
        self._next_look = time.monotonic() + CLAIM_POLL_S
        held, self._held = self._held, []
        for i, task in enumerate(held):
            if self._claim(task) is not None:
                self._held.extend(held[i + 1:])
                return task
        return WAIT if self._held else None
