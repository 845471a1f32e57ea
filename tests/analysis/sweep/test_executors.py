"""The executors of a sweep (hgchan.analysis.sweep.executors): serial, local processes
and Dask give the same table, and a scheduler that cannot be reached is an InputError.

Grids are tiny (2 x 2 cells of 20 symbols at dtau 60/120): what is tested is bookkeeping,
not the channel.
"""

from __future__ import annotations

import pytest
from _sweeps import PROTOCOL, SCENE, SETTINGS, TINY, table  # tests/helpers/_sweeps.py

from hgchan.analysis.store import ResultStore
from hgchan.analysis.sweep import executors  # where the executors look run_cell up
from hgchan.analysis.sweep import parse_grid, run_sweep
from hgchan.analysis.sweep.executors import Executor
from hgchan.errors import InputError


def test_processes_and_dask_give_the_serial_table(tmp_path):
    distributed = pytest.importorskip("distributed")
    axes = parse_grid(TINY)
    with ResultStore(tmp_path / "serial.sqlite") as store:
        key = run_sweep(store, SCENE, PROTOCOL, axes, SETTINGS).run_key
        serial = table(store, key)
    with ResultStore(tmp_path / "pool.sqlite") as store:
        summary = run_sweep(store, SCENE, PROTOCOL, axes, SETTINGS, workers=2)
        assert summary.computed == 4
        assert table(store, key) == serial
        assert store.invocations(key)[0]["executor"] == "processes 2"
    with distributed.LocalCluster(n_workers=1, processes=False, threads_per_worker=1,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        with ResultStore(tmp_path / "dask.sqlite") as store:
            summary = run_sweep(store, SCENE, PROTOCOL, axes, SETTINGS, scheduler=client)
            assert summary.computed == 4 and not summary.failed
            assert table(store, key) == serial
        with ResultStore(tmp_path / "dask-addr.sqlite") as store:
            summary = run_sweep(store, SCENE, PROTOCOL, axes, SETTINGS,
                                scheduler=cluster.scheduler_address)
            assert table(store, key) == serial


def test_unreachable_scheduler_is_an_input_error(tmp_path, monkeypatch):
    pytest.importorskip("distributed")
    monkeypatch.setattr(executors, "DASK_CONNECT_TIMEOUT", "1s")
    with ResultStore(tmp_path / "x.sqlite") as store, pytest.raises(InputError,
                                                                     match="scheduler"):
        run_sweep(store, SCENE, PROTOCOL, parse_grid(["dtau=60"]), SETTINGS,
                  scheduler="tcp://127.0.0.1:9")


@pytest.mark.parametrize("scheduler,workers,cells,name", [
    (None, 1, 9, "serial"), (None, 4, 1, "serial"), (None, 4, 0, "serial"),
    (None, 2, 2, "processes 2"), ("tcp://h:8786", 1, 1, "dask tcp://h:8786"),
    (object(), 4, 9, "dask client"),
])
def test_the_executor_is_chosen_from_the_scheduler_workers_and_cells(scheduler, workers,
                                                                    cells, name):
    """A pool is worth starting only for more than one worker and more than one cell."""
    assert Executor(scheduler, workers=workers, cells=cells).name == name
