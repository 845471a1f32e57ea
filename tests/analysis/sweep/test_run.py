"""Sweeps: the default grid, stopping, resume after crashes, concurrent writers, and
the same table from two sweeps on one file. The grid grammar is in test_grid.py, seeds in
test_seeding.py, run keys in test_settings.py, the executors in test_executors.py, the
commands in tests/cli/test_sweep.py.

Grids are tiny (2 x 2 cells of 20 symbols at dtau 60/120): what is tested is bookkeeping,
not the channel.
"""

from __future__ import annotations

import json
import os
import signal
import sqlite3
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest
from _sweeps import PROTOCOL, SCENE, SETTINGS, TINY, VOLATILE, table  # tests/helpers
from typer.testing import CliRunner

from hgchan.analysis import sweep as sweep_mod
from hgchan.analysis.sweep import executors  # where the executors look run_cell up
from hgchan.analysis.store import ResultStore
from hgchan.analysis.sweep import (DEFAULT_GRID, SweepSettings, cell_tasks,
                                   parse_grid, run_cell, run_key, run_sweep)
from hgchan.cli import app

from _tree import SRC

ENV = {**os.environ, "PYTHONPATH": str(SRC)}
#: how long a sweep subprocess may take: its first run in a fresh tree compiles the batch
#: and the reduced-model kernels (a cold tiny sweep: 56-65 s of CPU, 74-77 s wall on a
#: quiet 2-core machine, 2026-12-24), and more than 120 s while the other test worker
#: compiles too (CI, 2026-12-24: both sweeps below timed out at 120 s there)
COLD_S = 600
runner = CliRunner()


# --------------------------------------------------------------------------- default grid


def test_default_grid_corners_show_the_transition(tmp_path):
    """Errors concentrate at weak coupling and short dtau (corners of DEFAULT_GRID)."""
    settings = SweepSettings(max_symbols=100, batch=50)
    with ResultStore(tmp_path / "corners.sqlite") as store:
        s = run_sweep(store, SCENE, PROTOCOL, parse_grid(["Q=0.001,40", "dtau=50,250"]),
                      settings)
        ser = {(c["params"]["Q"], c["params"]["dtau"]): c["errors"] / c["symbols"]
               for c in store.cells(s.run_key)}
    assert ser[(40.0, 250.0)] == 0
    assert ser[(40.0, 50.0)] > 0.5            # under one period per window: erasures
    assert ser[(0.001, 250.0)] > 0.2          # gels not locked
    assert ser[(0.001, 50.0)] > 0.5


@pytest.mark.slow
def test_default_grid_full(tmp_path):
    with ResultStore(tmp_path / "default.sqlite") as store:
        s = run_sweep(store, SCENE, PROTOCOL, parse_grid(DEFAULT_GRID), SweepSettings(),
                      workers=os.cpu_count() or 1)
        cells = store.cells(s.run_key)
    assert len(cells) == 65
    ser = {(c["params"]["Q"], c["params"]["dtau"]): c["errors"] / c["symbols"] for c in cells}
    strong = [q for q, _ in ser if q >= 0.03]
    assert all(ser[(q, 250.0)] == 0 and ser[(q, 150.0)] == 0 for q in strong)
    assert all(ser[(q, 50.0)] > 0.5 for q, _ in ser)
    assert all(ser[(q, 250.0)] > 0.2 for q, _ in ser if q <= 0.01)


# --------------------------------------------------------------------------- order

def test_cells_do_not_depend_on_execution_order():
    tasks = cell_tasks(SCENE, PROTOCOL, parse_grid(TINY), SETTINGS)
    forward = {t.cell_key: run_cell(t) for t in tasks}
    backward = {t.cell_key: run_cell(t) for t in reversed(tasks)}
    for key in forward:
        for field in VOLATILE:
            forward[key].pop(field, None)
            backward[key].pop(field, None)
    assert forward == backward


# --------------------------------------------------------------------------- stopping rule

def test_cell_stops_at_target_errors():
    # dtau = 25 is under one period (56.6 tau): every window is erased
    (task,) = cell_tasks(SCENE, PROTOCOL, parse_grid(["dtau=25"]),
                         SweepSettings(max_symbols=500, batch=10, target_errors=15))
    rec = run_cell(task)
    assert (rec["symbols"], rec["errors"], rec["messages"]) == (20, 20, 2)


def test_cell_stops_at_max_symbols_with_a_short_last_message():
    (task,) = cell_tasks(SCENE, PROTOCOL, parse_grid(["dtau=250"]),
                         SweepSettings(max_symbols=30, batch=20, target_errors=5))
    rec = run_cell(task)
    assert (rec["symbols"], rec["errors"], rec["messages"]) == (30, 0, 2)
    assert np.sum(rec["confusion"]) == 30 and rec["noise_seeds"] == 0


def test_calibration_failure_counts_as_erasures_not_a_failed_cell():
    # dtau = 25: the preamble windows hold no period, the calibrated decoder cannot learn
    (task,) = cell_tasks(SCENE, PROTOCOL, parse_grid(["dtau=25"]),
                         SweepSettings(max_symbols=10, batch=10, decoder="calibrated"))
    rec = run_cell(task)
    assert (rec["symbols"], rec["errors"], rec["erasures"]) == (10, 10, 10)


def test_noisy_cells_use_fresh_noise_seeds_reproducibly():
    noisy = SCENE.replace(measurement_noise=0.02)
    settings = SweepSettings(max_symbols=20, batch=10, noise_seeds=2)
    (task,) = cell_tasks(noisy, PROTOCOL, parse_grid(["dtau=120"]), settings)
    a, b = run_cell(task), run_cell(task)
    assert a["noise_seeds"] == 2 == a["messages"]     # 10 symbols x 2 seeds = 20 symbols
    assert a["symbols"] == 20
    assert {k: v for k, v in a.items() if k not in VOLATILE} == \
           {k: v for k, v in b.items() if k not in VOLATILE}


# --------------------------------------------------------------------------- resume

def test_failed_cell_is_recorded_and_retried(tmp_path, monkeypatch):
    real = sweep_mod.run_cell
    bad_key = '{"Q":40.0,"dtau":60.0}'

    def flaky(task):
        if task.cell_key == bad_key:
            raise RuntimeError("boom")
        return real(task)

    monkeypatch.setattr(executors, "run_cell", flaky)
    axes = parse_grid(TINY)
    with ResultStore(tmp_path / "r.sqlite") as store:
        first = run_sweep(store, SCENE, PROTOCOL, axes, SETTINGS)
        assert first.computed == 3 and [k for k, _ in first.failed] == [bad_key]
        assert "boom" in store.failures(first.run_key)[0]["error"]
        kept = table(store, first.run_key)
        monkeypatch.setattr(executors, "run_cell", real)
        second = run_sweep(store, SCENE, PROTOCOL, axes, SETTINGS)
        assert (second.skipped, second.computed, second.failed) == (3, 1, [])
        assert second.computed_keys == [bad_key]
        after = table(store, first.run_key)
        assert {k: after[k] for k in kept} == kept       # nothing recomputed or changed
        statuses = [i["status"] for i in store.invocations(first.run_key)]
        assert statuses == ["failed", "finished"]


def test_interrupt_keeps_finished_cells_and_resume_computes_the_rest(tmp_path):
    axes = parse_grid(TINY)
    seen = []

    def stop_after_two(task, result):
        seen.append(task.cell_key)
        if len(seen) == 2:
            raise KeyboardInterrupt

    path = tmp_path / "r.sqlite"
    with ResultStore(path) as store:
        with pytest.raises(KeyboardInterrupt):
            run_sweep(store, SCENE, PROTOCOL, axes, SETTINGS, on_result=stop_after_two)
    with ResultStore(path) as store:
        key = run_key(SCENE, PROTOCOL, SETTINGS)
        assert store.finished_cells(key) == set(seen)
        assert store.invocations(key)[0]["status"] == "interrupted"
        rerun = run_sweep(store, SCENE, PROTOCOL, axes, SETTINGS)
        assert (rerun.skipped, rerun.computed) == (2, 2)
        assert not set(rerun.computed_keys) & set(seen)
        assert len(store.cells(key)) == 4


def test_kill_9_mid_sweep_loses_only_cells_in_flight(tmp_path):
    db = tmp_path / "k.sqlite"
    cmd = [sys.executable, "-m", "hgchan", "sweep", "--grid", "Q=logspace(-1,2,10)",
           "--grid", "dtau=120,150,180", "-n", "40", "--batch", "20", "-j", "1",
           "--no-progress", "--results", str(db)]
    proc = subprocess.Popen(cmd, env=ENV, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + COLD_S
        count = 0
        while time.monotonic() < deadline and proc.poll() is None:
            if db.exists():
                try:
                    with sqlite3.connect(db, timeout=5) as conn:
                        count = conn.execute("SELECT COUNT(*) FROM cells").fetchone()[0]
                except sqlite3.OperationalError:
                    count = 0
                if count >= 2:
                    break
            time.sleep(0.02)
        assert proc.poll() is None, "sweep finished before it could be killed"
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        proc.wait(10)
    with sqlite3.connect(db) as conn:
        assert conn.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
        done = conn.execute("SELECT COUNT(*) FROM cells").fetchone()[0]
    assert 2 <= done < 30
    result = runner.invoke(app, cmd[3:-5] + ["-j", "1", "--json", "--results", str(db)])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert (data["cells_skipped"], data["cells_computed"]) == (done, 30 - done)
    assert len(data["cells"]) == 30


# --------------------------------------------------------------------------- concurrency

WRITER = textwrap.dedent("""
    import sys
    from hgchan.analysis.store import ResultStore
    path, start = sys.argv[1], int(sys.argv[2])
    info = dict(hgchan_version="t", scene_name="s", protocol_name="p", scene_toml="",
                scene={}, protocol_toml="", protocol={}, settings={}, grid=[], command="")
    record = dict(symbols=1, errors=0, erasures=0, bit_errors=0, bits=2, messages=1,
                  noise_seeds=0, strain_n=0, strain_err_mean=None, strain_err_std=None,
                  mean_period=None, confusion=[[1]], wall_time=0.0, worker="w")
    with ResultStore(path) as store:
        store.register_run("run", info)
        for i in range(start, start + 150):
            store.write_cell("run", f"cell-{i}", {"i": i}, record)
""")


def test_two_processes_writing_one_file(tmp_path):
    db = tmp_path / "c.sqlite"
    procs = [subprocess.Popen([sys.executable, "-c", WRITER, str(db), str(start)], env=ENV,
                              stderr=subprocess.PIPE) for start in (0, 100)]
    for p in procs:
        _, err = p.communicate(timeout=120)
        assert p.returncode == 0, err.decode()
    with ResultStore(db) as store:
        keys = [c["cell_key"] for c in store.cells("run")]
        assert len(keys) == len(set(keys)) == 250         # 0..249, the overlap once
    with sqlite3.connect(db) as conn:
        assert conn.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
        assert conn.execute("PRAGMA journal_mode").fetchone()[0] == "wal"


def test_two_sweeps_on_one_file_give_one_table(tmp_path):
    db = tmp_path / "two.sqlite"
    cmd = [sys.executable, "-m", "hgchan", "sweep", *sum((["--grid", g] for g in TINY), []),
           "-n", "20", "--batch", "10", "-j", "1", "--no-progress", "--json",
           "--results", str(db)]
    procs = [subprocess.Popen(cmd, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
             for _ in range(2)]
    outs = []
    for p in procs:
        out, err = p.communicate(timeout=COLD_S)
        assert p.returncode == 0, err.decode()
        outs.append(json.loads(out))
    assert sum(o["cells_computed"] for o in outs) >= 4
    with ResultStore(db) as store:
        key = outs[0]["run_key"]
        shared = table(store, key)
        assert len(shared) == 4
        ref_path = tmp_path / "ref.sqlite"
    with ResultStore(ref_path) as ref:
        run_sweep(ref, SCENE, PROTOCOL, parse_grid(TINY), SETTINGS)
        assert table(ref, key) == shared


# ------------------------------------------------------ flag counts and soft output per cell

def _soft_rows(rec: dict) -> list[int]:
    return np.asarray(rec["soft"]["counts"]).sum(axis=1).tolist()


def test_cells_store_flag_counts_and_the_soft_histogram():
    """Per-message path (crossing-times): every window judged; the flag counts agree with
    the error count of the confusion matrix (errors = wrong unflagged + wrong flagged,
    wrong flagged = flagged - flagged right), and the soft histogram holds one count per
    window in the row of its sent level. Batch path (zero-crossing/formula): no window
    status, so no flags, but the periods are counted all the same."""
    settings = SweepSettings(max_symbols=20, batch=10, receiver="crossing-times")
    (task,) = cell_tasks(SCENE, PROTOCOL, parse_grid(["dtau=60"]), settings)
    rec = run_cell(task)
    assert rec["flag_windows"] == rec["symbols"] == 20
    assert rec["errors"] == rec["unflagged_errors"] + rec["flagged"] - rec["flagged_right"]
    assert _soft_rows(rec) == np.asarray(rec["confusion"]).sum(axis=1).tolist()
    (task,) = cell_tasks(SCENE, PROTOCOL, parse_grid(["dtau=120"]), SETTINGS)
    batch = run_cell(task)
    assert batch["flag_windows"] is None and batch["flagged"] is None
    assert _soft_rows(batch) == np.asarray(batch["confusion"]).sum(axis=1).tolist()


def test_chunked_cell_adds_the_flag_and_soft_counts_of_its_chunks():
    from dataclasses import replace

    from hgchan.analysis.sweep import FLAG_FIELDS, merge_chunks

    settings = SweepSettings(max_symbols=20, batch=10, chunk_symbols=10,
                             receiver="crossing-times")
    (task,) = cell_tasks(SCENE, PROTOCOL, parse_grid(["dtau=60"]), settings)
    parts = [run_cell(replace(task, chunk=k)) for k in range(2)]
    merged = merge_chunks(task, parts)
    flags = np.sum([p["partial"]["flags"] for p in parts], axis=0)
    assert [merged[k] for k in FLAG_FIELDS] == flags.tolist() and flags[0] == 20
    total = sum(np.asarray(p["partial"]["soft"]["counts"]) for p in parts)
    assert np.array_equal(np.asarray(merged["soft"]["counts"]), total)
