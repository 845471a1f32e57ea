"""The sweep results file (hgchan.analysis.store) driven directly, without a sweep: the
claim protocol (claimed, busy, finished, released), cells written once and read back, the
paths it refuses, and how a process's liveness is told (a dead pid, a reused one)."""

import os
import subprocess
import sys

import pytest

from hgchan.analysis.store import (
    ResultStore,
    claim_key,
    process_alive,
    process_start,
)
from hgchan.errors import InputError

RUN = {"hgchan_version": "t", "scene_name": "s", "protocol_name": "p", "scene_toml": "",
       "scene": {}, "protocol_toml": "", "protocol": {}, "settings": {}, "grid": [],
       "command": ""}
COUNTS = dict(symbols=40, errors=3, erasures=1, bit_errors=4, bits=80, messages=2,
              noise_seeds=1, strain_n=40, strain_err_mean=0.001, strain_err_std=0.01,
              mean_period=48.5, confusion=[[10, 1], [2, 27]], wall_time=0.5)


def test_claim_keys():
    assert claim_key('{"Q":1.0}') == '{"Q":1.0}'
    assert claim_key('{"Q":1.0}', 0) == '{"Q":1.0}#0'


def test_a_cell_is_claimed_once_written_once_and_read_back(tmp_path):
    with ResultStore(tmp_path / "r.sqlite") as store:
        store.register_run("k", RUN)
        a = store.start_invocation("k", "a", [], "serial", 1, 0)
        b = store.start_invocation("k", "b", [], "serial", 1, 0)
        assert store.claim_cell("k", "c1", a) == "claimed"
        assert store.claim_cell("k", "c1", a) == "claimed"        # its own claim again
        assert store.claim_cell("k", "c1", b) == "busy"           # a runs (this process)
        assert store.write_cell("k", "c1", {"Q": 1.0}, COUNTS)
        assert not store.write_cell("k", "c1", {"Q": 1.0}, COUNTS)  # already there
        assert store.claim_cell("k", "c1", b) == "finished"
        assert store.finished_cells("k") == {"c1"}
        (cell,) = store.cells("k")
        assert cell["params"] == {"Q": 1.0} and cell["errors"] == 3
        assert cell["confusion"] == [[10, 1], [2, 27]]
        # ending an invocation releases its claims
        assert store.claim_cell("k", "c2", a) == "claimed"
        store.end_invocation(a, 1, 0, "done")
        assert store.claim_cell("k", "c2", b) == "claimed"
        store.release_claim("k", "c2")
        assert [i["status"] for i in store.invocations("k")] == ["done", "running"]


def test_a_file_reopened_keeps_its_cells(tmp_path):
    path = tmp_path / "r.sqlite"
    with ResultStore(path) as store:
        store.register_run("k", RUN)
        store.write_cell("k", "c1", {"Q": 1.0}, COUNTS)
    with ResultStore(path, create=False) as again:
        assert [c["cell_key"] for c in again.cells()] == ["c1"]
        assert again.run()["run_key"] == "k"


@pytest.mark.parametrize("make,create,why", [
    (lambda d: d / "missing.sqlite", False, "no such file"),
    (lambda d: d / "no" / "dir.sqlite", True, "directory does not exist"),
    (lambda d: d, True, "is a directory"),
])
def test_bad_paths_name_the_results_field(tmp_path, make, create, why):
    with pytest.raises(InputError) as info:
        ResultStore(make(tmp_path), create=create)
    assert info.value.field == "results" and why in info.value.message


def test_a_file_that_is_not_sqlite_is_refused(tmp_path):
    path = tmp_path / "notes.sqlite"
    path.write_text("not a database, just some text that is long enough " * 20)
    with pytest.raises(InputError) as info:
        ResultStore(path)
    assert info.value.field == "results"
    assert path.read_text().startswith("not a database")          # left alone


def test_liveness_of_this_process_a_dead_one_and_a_reused_pid():
    me = os.getpid()
    assert process_alive(me) and process_alive(me, process_start(me))
    assert not process_alive(me, "a start token of another process")
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    assert not process_alive(proc.pid)
