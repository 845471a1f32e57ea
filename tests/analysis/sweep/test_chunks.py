"""Chunked cells: a cell with more than ``chunk_symbols`` symbols is split into seeded
chunks that any worker computes, stored one transaction each and merged in chunk order.

What is checked, and against what:

- a chunk's generator is the ``i``-th child of the cell's seed sequence, compared with
  ``numpy.random.SeedSequence.spawn`` called directly;
- the cell's counts are the sums of its chunks ``0..k``, with ``k`` the first chunk at
  which the running error count reaches the target (recomputed here by a plain loop over
  chunks computed one by one, in reverse order);
- the SER table is the same bit for bit for ``-j 1``, ``-j 2`` and a Dask
  ``LocalCluster`` of 2 worker processes;
- an interrupted sweep resumes without recomputing a stored chunk;
- a failing chunk fails its cell only, and the rerun computes only what is missing.

Cells are small (100-symbol chunks at dtau 75 and 250): the bookkeeping is under test,
not the channel.
"""

from __future__ import annotations

import hashlib
import struct
from dataclasses import replace

import numpy as np
import pytest

from hgchan.analysis import sweep as sweep_mod
from hgchan.analysis.sweep import executors  # where the executors look run_cell up
from hgchan.analysis.statistics import SymbolTally
from hgchan.analysis.store import ResultStore
from hgchan.analysis.sweep import (SweepSettings, cell_tasks, chunk_rng, parse_grid,
                                   run_cell, run_key, run_sweep)
from hgchan.protocols import load_protocol
from hgchan.scenes import load_scene

SCENE = load_scene("paper-send-signal")
PROTOCOL = load_protocol("paper-ternary")
#: dtau = 75: about a third of the windows are erased or wrong (sweep.DEFAULT_GRID's
#: notes: SER 0.24-0.35 at Q >= 0.03), so 100-symbol chunks hold ~30 errors each and a
#: target of 50 is reached in the second chunk, not in the first; dtau = 250: no errors,
#: the cell runs to max_symbols
GRID = ["Q=40", "dtau=75,250"]
SETTINGS = SweepSettings(max_symbols=400, batch=20, chunk_symbols=100, target_errors=50)
VOLATILE = ("wall_time", "worker", "finished")


def table(store: ResultStore, key: str) -> dict[str, dict]:
    return {c["cell_key"]: {k: v for k, v in c.items() if k not in VOLATILE}
            for c in store.cells(key)}


def serial_table(path, axes) -> tuple[str, dict[str, dict]]:
    """(run key, table) of the sweep run serially into a new file."""
    with ResultStore(path) as store:
        key = run_sweep(store, SCENE, PROTOCOL, axes, SETTINGS).run_key
        return key, table(store, key)


def test_settings_split_cells_into_whole_messages():
    st = SweepSettings(max_symbols=1000, batch=30, chunk_symbols=100)
    assert (st.chunk_size, st.chunks) == (90, 12)               # 3 messages; 11 x 90 < 1000
    assert SweepSettings(max_symbols=100, chunk_symbols=100).chunks == 1
    # a cell of one chunk keeps its run key (earlier results stay valid); chunked ones not
    assert "chunk_symbols" not in SweepSettings(max_symbols=200).to_dict()
    assert SETTINGS.to_dict()["chunk_symbols"] == 100


def test_chunk_rng_is_the_spawned_child_of_the_cell_seed():
    key = '{"Q":40.0}'
    words = struct.unpack("<4I", hashlib.sha256(key.encode()).digest()[:16])
    children = np.random.SeedSequence([7, *words]).spawn(4)
    for i in (0, 3):
        expect = np.random.default_rng(children[i]).integers(0, 2**32, 5)
        assert np.array_equal(chunk_rng(7, key, i).integers(0, 2**32, 5), expect)
    assert not np.array_equal(chunk_rng(7, key, 0).integers(0, 2**32, 5),
                              chunk_rng(7, key, 1).integers(0, 2**32, 5))


def test_cell_is_its_chunks_up_to_the_first_that_meets_the_target(tmp_path):
    tasks = {t.params["dtau"]: t for t in cell_tasks(SCENE, PROTOCOL, parse_grid(GRID),
                                                     SETTINGS)}
    with ResultStore(tmp_path / "r.sqlite") as store:
        key = run_sweep(store, SCENE, PROTOCOL, parse_grid(GRID), SETTINGS).run_key
        cells = {c["params"]["dtau"]: c for c in store.cells(key)}
    for dtau, task in tasks.items():
        # every chunk alone, last first: a chunk depends on nothing but its index
        chunks = {i: run_cell(replace(task, chunk=i)) for i in reversed(range(4))}
        total, last = 0, 3
        for i in range(4):
            total += chunks[i]["errors"]
            if total >= SETTINGS.target_errors:
                last = i
                break
        tally = SymbolTally(3)
        for i in range(last + 1):
            tally.add_partial({k: v for k, v in chunks[i]["partial"].items()
                               if k != "noise_seeds"})
        cell = cells[dtau]
        assert cell["confusion"] == tally.confusion.tolist()
        assert (cell["symbols"], cell["errors"], cell["bit_errors"], cell["messages"]) == (
            tally.symbols, tally.errors, tally.bit_errors, tally.messages)
        assert cell["strain_err_mean"] == tally.strain_error_mean
        if dtau == 75.0:
            assert last == 1 and chunks[0]["errors"] < 50 <= tally.errors  # across chunks
        else:
            assert (last, cell["symbols"], cell["errors"]) == (3, 400, 0)


def test_serial_and_two_processes_give_the_same_table(tmp_path):
    axes = parse_grid(GRID)
    key, serial = serial_table(tmp_path / "serial.sqlite", axes)
    with ResultStore(tmp_path / "pool.sqlite") as store:
        summary = run_sweep(store, SCENE, PROTOCOL, axes, SETTINGS, workers=2)
        assert (summary.computed, summary.skipped, summary.failed) == (2, 0, [])
        assert table(store, key) == serial
        # the pool computed chunks ahead; those past the decision stay out of the cell
        assert len(store.chunks(key, '{"Q":40.0,"dtau":250.0}')) == 4


def test_a_dask_cluster_of_two_worker_processes_gives_the_serial_table(tmp_path):
    distributed = pytest.importorskip("distributed")
    axes = parse_grid(GRID)
    key, serial = serial_table(tmp_path / "serial.sqlite", axes)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        with ResultStore(tmp_path / "dask.sqlite") as store:
            summary = run_sweep(store, SCENE, PROTOCOL, axes, SETTINGS, scheduler=client)
            assert (summary.computed, summary.failed) == (2, [])
            assert table(store, key) == serial
            workers = {r["worker"] for c in store.cells(key)
                       for r in store.chunks(key, c["cell_key"])}
            assert len(workers) == 2                   # both workers computed chunks


def test_interrupted_sweep_resumes_without_recomputing_stored_chunks(tmp_path, monkeypatch):
    axes = parse_grid(["Q=40", "dtau=250"])
    key, reference = serial_table(tmp_path / "ref.sqlite", axes)
    real, ran = sweep_mod.run_cell, []

    def counting(task):
        ran.append(task.chunk)
        return real(task)

    monkeypatch.setattr(executors, "run_cell", counting)

    def stop_after_two(task, result):
        if len(ran) == 2:
            raise KeyboardInterrupt

    path = tmp_path / "r.sqlite"
    with ResultStore(path) as store, pytest.raises(KeyboardInterrupt):
        run_sweep(store, SCENE, PROTOCOL, axes, SETTINGS, on_chunk=stop_after_two)
    assert ran == [0, 1]
    with ResultStore(path) as store:
        assert [r["chunk"] for r in store.chunks(key, '{"Q":40.0,"dtau":250.0}')] == [0, 1]
        assert store.cells(key) == []
        ran.clear()
        summary = run_sweep(store, SCENE, PROTOCOL, axes, SETTINGS)
        assert ran == [2, 3] and summary.computed == 1
        assert table(store, key) == reference


def test_a_failing_chunk_fails_its_cell_and_the_rerun_computes_only_it(tmp_path,
                                                                        monkeypatch):
    axes = parse_grid(["Q=40", "dtau=250"])
    real, ran = sweep_mod.run_cell, []

    def flaky(task):
        ran.append(task.chunk)
        if task.chunk == 2:
            raise RuntimeError("boom")
        return real(task)

    monkeypatch.setattr(executors, "run_cell", flaky)
    with ResultStore(tmp_path / "r.sqlite") as store:
        first = run_sweep(store, SCENE, PROTOCOL, axes, SETTINGS)
        assert (first.computed, first.skipped) == (0, 0)
        assert [(k, "chunk 2" in e and "boom" in e) for k, e in first.failed] == [
            ('{"Q":40.0,"dtau":250.0}', True)]
        assert ran == [0, 1, 2]                 # no chunk after a failed one is started
        assert store._conn.execute("SELECT COUNT(*) FROM claims").fetchone()[0] == 0
        ran.clear()
        monkeypatch.setattr(executors, "run_cell", lambda t: ran.append(t.chunk) or real(t))
        second = run_sweep(store, SCENE, PROTOCOL, axes, SETTINGS)
        assert ran == [2, 3] and (second.computed, second.failed) == (1, [])
        assert second.total == second.computed + second.skipped + len(second.failed)
        assert store.cells(second.run_key)[0]["symbols"] == 400


def test_run_key_changes_with_the_chunk_size_only_for_chunked_cells():
    small = SweepSettings(max_symbols=200)
    assert run_key(SCENE, PROTOCOL, small) == run_key(
        SCENE, PROTOCOL, replace(small, chunk_symbols=50_000))
    assert run_key(SCENE, PROTOCOL, SETTINGS) != run_key(
        SCENE, PROTOCOL, replace(SETTINGS, chunk_symbols=200))
