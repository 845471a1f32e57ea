"""Faults inside the library: a failing cell in a process pool, claims of concurrent
sweeps, dead invocations, read-only files, huge grids (issue 10, items 3, 6, 7, 8, 9, 11).
Errors crossing process boundaries are in tests/test_errors.py, seeds out of range in
tests/analysis/sweep/test_seeding.py."""

from __future__ import annotations

import os
import socket
import sqlite3
import sys
import time

import pytest
from _faults import FAULTY_CELLS  # tests/helpers/_faults.py

from hgchan.analysis import sweep as sweep_mod
from hgchan.analysis.sweep import executors  # where the executors look run_cell up
from hgchan.analysis.store import ResultStore
from hgchan.analysis.sweep import (MAX_GRID_CELLS, SweepSettings, cell_tasks, parse_grid,
                                   run_sweep)
from hgchan.errors import InputError, Interrupted
from hgchan.protocols import load_protocol
from hgchan.scenes import load_scene

SCENE = load_scene("paper-send-signal")
PROTOCOL = load_protocol("paper-ternary")
SETTINGS = SweepSettings(max_symbols=10, batch=10)



@pytest.mark.parametrize("workers", [1, 2])
def test_a_failing_cell_does_not_stop_a_pool_sweep(tmp_path, monkeypatch, workers):
    (tmp_path / "faulty_cells.py").write_text(FAULTY_CELLS)
    monkeypatch.syspath_prepend(str(tmp_path))
    import faulty_cells

    monkeypatch.setattr(executors, "run_cell", faulty_cells.run_cell)
    axes = parse_grid(["Q=10,20,40", "dtau=120"])
    with ResultStore(tmp_path / "f.sqlite") as store:
        summary = run_sweep(store, SCENE, PROTOCOL, axes, SETTINGS, workers=workers)
        bad = '{"Q":20.0,"dtau":120.0}'
        assert summary.computed == 2 and [k for k, _ in summary.failed] == [bad]
        assert "NumericalError" in summary.failed[0][1]
        assert "injected failure in Y1 at tau = 42" in summary.failed[0][1]
        assert [f["cell_key"] for f in store.failures()] == [bad]
        assert [i["status"] for i in store.invocations()] == ["failed"]
        assert store._conn.execute("SELECT COUNT(*) FROM claims").fetchone()[0] == 0


# --------------------------------------------------------------------------- claims

def test_a_cell_claimed_by_a_live_sweep_is_not_computed_again(tmp_path):
    """A sweep that finds a cell claimed by a running invocation (here: this very
    process, under another invocation id) waits for it and counts it as skipped once
    the other one stores it; the counts add up to the grid."""
    axes = parse_grid(["Q=10,40", "dtau=120"])
    db = tmp_path / "c.sqlite"
    tasks = list(cell_tasks(SCENE, PROTOCOL, axes, SETTINGS))
    key = sweep_mod.run_key(SCENE, PROTOCOL, SETTINGS)
    with ResultStore(db) as other:
        other.register_run(key, {"hgchan_version": "t", "scene_name": "s",
                                 "protocol_name": "p", "scene_toml": "", "scene": {},
                                 "protocol_toml": "", "protocol": {}, "settings": {},
                                 "grid": [], "command": ""})
        inv = other.start_invocation(key, "other", [], "serial", 2, 0)
        assert other.claim_cell(key, tasks[0].cell_key, inv) == "claimed"
        record = sweep_mod.run_cell(tasks[0])
        seen = []

        def finish_the_other_one(task, result):   # the other sweep stores its cell
            seen.append(task.cell_key)
            other.write_cell(key, tasks[0].cell_key, tasks[0].params, record)

        with ResultStore(db) as store:
            summary = run_sweep(store, SCENE, PROTOCOL, axes, SETTINGS,
                                on_result=finish_the_other_one)
        assert seen == [tasks[1].cell_key]                 # only the unclaimed cell
        assert (summary.computed, summary.skipped, summary.duplicate) == (1, 1, 0)
        assert summary.total == summary.computed + summary.skipped + len(summary.failed)


def test_claims_of_a_dead_process_are_taken_over_and_it_is_marked_died(tmp_path):
    proc = __import__("subprocess").Popen([sys.executable, "-c", "pass"])
    proc.wait()
    dead_pid = proc.pid                                    # a pid that no longer runs
    db = tmp_path / "d.sqlite"
    axes = parse_grid(["dtau=120"])
    (task,) = cell_tasks(SCENE, PROTOCOL, axes, SETTINGS)
    key = sweep_mod.run_key(SCENE, PROTOCOL, SETTINGS)
    with ResultStore(db) as store:
        store.register_run(key, {"hgchan_version": "t", "scene_name": "s",
                                 "protocol_name": "p", "scene_toml": "", "scene": {},
                                 "protocol_toml": "", "protocol": {}, "settings": {},
                                 "grid": [], "command": ""})
        inv = store.start_invocation(key, "dead", [], "serial", 1, 0)
        store.claim_cell(key, task.cell_key, inv)
        store._conn.execute("UPDATE invocations SET pid = ? WHERE id = ?", (dead_pid, inv))
        notes = []
        summary = run_sweep(store, SCENE, PROTOCOL, axes, SETTINGS, on_note=notes.append)
        assert summary.computed == 1 and summary.died == [dead_pid]
        assert len(notes) == 1 and f"pid {dead_pid}" in notes[0] and "died" in notes[0]
        first, second = store.invocations()
        assert (first["status"], second["status"]) == ("died", "finished")


def test_an_invocation_of_a_live_process_is_left_running(tmp_path):
    with ResultStore(tmp_path / "l.sqlite") as store:
        store.register_run("k", {"hgchan_version": "t", "scene_name": "s",
                                 "protocol_name": "p", "scene_toml": "", "scene": {},
                                 "protocol_toml": "", "protocol": {}, "settings": {},
                                 "grid": [], "command": ""})
        store.start_invocation("k", "me", [], "serial", 1, 0)    # this process: alive
        assert store.reap_dead_invocations() == []
        # the same pid, but a different start time: the pid was reused, the owner died
        store._conn.execute("UPDATE invocations SET proc_start = '1'")
        assert [r["pid"] for r in store.reap_dead_invocations()] == [os.getpid()]
        # another host: cannot be told, left alone
        store.start_invocation("k", "there", [], "serial", 1, 0)
        store._conn.execute("UPDATE invocations SET host = ? WHERE status = 'running'",
                            (socket.gethostname() + "-elsewhere",))
        assert store.reap_dead_invocations() == []


# --------------------------------------------------------------------------- files

def test_reading_in_a_directory_without_write_access_opens_immutable(tmp_path,
                                                                       monkeypatch):
    """As root, chmod cannot take write access away, so the directory's answer is
    simulated: no -wal or -shm file may appear beside the results file."""
    db = tmp_path / "r.sqlite"
    with ResultStore(db) as store:
        store.register_run("k", {"hgchan_version": "t", "scene_name": "s",
                                 "protocol_name": "p", "scene_toml": "", "scene": {},
                                 "protocol_toml": "", "protocol": {}, "settings": {},
                                 "grid": [], "command": ""})
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.sqlite"]
    real_access = os.access
    monkeypatch.setattr(os, "access", lambda path, mode, **kw: False if mode == os.W_OK
                        else real_access(path, mode, **kw))
    with ResultStore(db, create=False) as store:
        assert [r["run_key"] for r in store.runs()] == ["k"]
        with pytest.raises(sqlite3.OperationalError, match="readonly"):
            store._conn.execute("DELETE FROM runs")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.sqlite"]


def test_an_old_results_file_gains_the_new_columns(tmp_path):
    db = tmp_path / "old.sqlite"
    with ResultStore(db):
        pass
    with sqlite3.connect(db) as conn:                       # back to schema 1
        conn.execute("DROP TABLE claims")
        conn.execute("ALTER TABLE invocations DROP COLUMN proc_start")
    with ResultStore(db, create=False) as store:            # reading needs neither
        assert store.runs() == []
    with ResultStore(db) as store:
        assert "proc_start" in store._columns()["invocations"]
        assert "claims" in store._columns()


# --------------------------------------------------------------------------- grids, seeds

def test_a_grid_above_the_limit_is_refused_in_one_line_at_once():
    t0 = time.perf_counter()
    with pytest.raises(InputError, match=f"1000000 cells, more than the limit of "
                                         f"{MAX_GRID_CELLS}") as info:
        parse_grid(["Q=logspace(-3,3,1000)", "dtau=linspace(50,250,1000)"])
    with pytest.raises(InputError, match="has 1000000000000 values"):
        parse_grid(["Q=linspace(0,1,1000000000000)"])   # no array of 10^12 is made
    # no array of 10^12 values was built (that would take hours, not seconds): a guard of
    # orders of magnitude, not a speed target
    assert time.perf_counter() - t0 < 5.0
    assert "\n" not in str(info.value)


def test_a_big_grid_starts_at_once_and_validates_cells_as_they_come(tmp_path):
    """50 000 cells (over EAGER_GRID_CELLS): the grid is ready in about the time of
    validating its 550 axis values, not its 50 000 combinations, and the first cell
    is committed without computing the others."""
    axes = parse_grid(["Q=linspace(1,100,500)", "dtau=linspace(100,200,100)"])
    grid = cell_tasks(SCENE, PROTOCOL, axes, SETTINGS)
    assert len(grid) == 50_000 and not grid.eager  # cells are built as they are asked for
    assert grid[-1].params == {"Q": 100.0, "dtau": 200.0}
    assert grid.key(1) == grid[1].cell_key
    stop = []

    def one_cell(task, result):
        stop.append(task.cell_key)
        raise KeyboardInterrupt

    with ResultStore(tmp_path / "big.sqlite") as store, pytest.raises(Interrupted):
        run_sweep(store, SCENE, PROTOCOL, axes, SETTINGS, on_result=one_cell)
    with ResultStore(tmp_path / "big.sqlite") as store:
        assert [c["cell_key"] for c in store.cells()] == stop == [grid.key(0)]
        assert store.invocations()[0]["status"] == "interrupted"


# --------------------------------------------------------------------------- chunk claims

#: one cell of four 20-symbol chunks at dtau = 250 (no errors: all four are needed)
CHUNKED = SweepSettings(max_symbols=80, batch=10, chunk_symbols=20)


def test_a_chunk_claimed_by_a_live_sweep_is_not_computed_again(tmp_path):
    """Another invocation (of this very process) holds chunk 1 of the only cell; the sweep
    computes chunks 0, 2 and 3 only, the other one stores chunk 1 meanwhile, and the cell
    is the one a sweep alone computes, counted once."""
    from dataclasses import replace

    axes = parse_grid(["Q=40", "dtau=250"])
    (task,) = cell_tasks(SCENE, PROTOCOL, axes, CHUNKED)
    key = sweep_mod.run_key(SCENE, PROTOCOL, CHUNKED)
    with ResultStore(tmp_path / "alone.sqlite") as store:
        run_sweep(store, SCENE, PROTOCOL, axes, CHUNKED)
        (alone,) = store.cells(key)
    with ResultStore(tmp_path / "c.sqlite") as other:
        other.register_run(key, {"hgchan_version": "t", "scene_name": "s",
                                 "protocol_name": "p", "scene_toml": "", "scene": {},
                                 "protocol_toml": "", "protocol": {}, "settings": {},
                                 "grid": [], "command": ""})
        inv = other.start_invocation(key, "other", [], "serial", 1, 0)
        assert other.claim_cell(key, task.cell_key, inv, chunk=1) == "claimed"
        held = sweep_mod.run_cell(replace(task, chunk=1))
        computed = []

        def other_stores_its_chunk(t, result):
            computed.append(t.chunk)
            if t.chunk == 0:
                state, _ = other.write_chunk(
                    key, task.cell_key, 1, task.params, held,
                    lambda rows: sweep_mod.chunk_decision(rows, 4, CHUNKED.target_errors),
                    lambda rows: sweep_mod.merge_chunks(task, rows))
                assert state == "open"                     # chunks 2 and 3 missing

        with ResultStore(tmp_path / "c.sqlite") as store:
            summary = run_sweep(store, SCENE, PROTOCOL, axes, CHUNKED,
                                on_chunk=other_stores_its_chunk)
            (cell,) = store.cells(key)
        assert computed == [0, 2, 3]
        assert (summary.computed, summary.skipped, summary.duplicate) == (1, 0, 0)
        assert summary.total == summary.computed + summary.skipped + len(summary.failed)
        for field in ("symbols", "errors", "confusion", "strain_err_mean", "messages"):
            assert cell[field] == alone[field]


def test_two_chunked_sweeps_on_one_file_add_up(tmp_path, hgchan):
    """Two processes sweep the same two chunked cells at once: each finishes, each one's
    counts add up to the grid, and the table is the one a single sweep writes."""
    import json

    db = tmp_path / "two.sqlite"
    procs = [hgchan.start("sweep", "--grid", "Q=10,40", "--grid", "dtau=250", "-n", "80",
                          "--batch", "10", "--chunk-symbols", "20", "-j", "1",
                          "--no-progress", "--json", "--results", db) for _ in range(2)]
    outs = [p.communicate(timeout=180) for p in procs]
    assert [p.returncode for p in procs] == [0, 0], [err for _, err in outs]
    outs = [json.loads(out) for out, _ in outs]
    for o in outs:
        assert o["cells_computed"] + o["cells_skipped"] + o["cells_failed"] == 2
    assert sum(o["cells_computed"] for o in outs) == 2     # each cell merged once
    with ResultStore(tmp_path / "ref.sqlite") as ref:
        summary = run_sweep(ref, SCENE, PROTOCOL, parse_grid(["Q=10,40", "dtau=250"]),
                            CHUNKED)
        expect = {c["cell_key"]: (c["symbols"], c["errors"], c["confusion"])
                  for c in ref.cells(summary.run_key)}
    with ResultStore(db) as store:
        got = {c["cell_key"]: (c["symbols"], c["errors"], c["confusion"])
               for c in store.cells(outs[0]["run_key"])}
        assert store._conn.execute("SELECT COUNT(*) FROM claims").fetchone()[0] == 0
    assert got == expect
