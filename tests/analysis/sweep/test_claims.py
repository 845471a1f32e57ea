"""Claims (hgchan.analysis.sweep.claims) on a real results file, without computing a cell:
what one sweep hands out when another holds some cells, finishes some, or lets go of them.
"Another sweep" is a second invocation of the same (live) process, which the store treats
as running."""

import pytest

from hgchan.analysis.store import ResultStore
from hgchan.analysis.sweep import SweepSettings, cell_tasks, parse_grid
from hgchan.analysis.sweep import claims as claims_mod
from hgchan.analysis.sweep.claims import WAIT, Claims
from hgchan.analysis.sweep.run import SweepSummary
from hgchan.protocols import load_protocol
from hgchan.scenes import load_scene

RUN = {"hgchan_version": "t", "scene_name": "s", "protocol_name": "p", "scene_toml": "",
       "scene": {}, "protocol_toml": "", "protocol": {}, "settings": {}, "grid": [],
       "command": ""}
COUNTS = dict(symbols=40, errors=3, erasures=1, bit_errors=4, bits=80, messages=2,
              noise_seeds=1, strain_n=40, strain_err_mean=0.0, strain_err_std=0.0,
              mean_period=48.5, confusion=[[1]], wall_time=0.5)
TASKS = cell_tasks(load_scene("paper-send-signal"), load_protocol("paper-ternary"),
                   parse_grid(["dtau=60,120,250"]), SweepSettings(max_symbols=20, batch=10))


@pytest.fixture
def store(tmp_path):
    with ResultStore(tmp_path / "c.sqlite") as s:
        s.register_run("k", RUN)
        yield s


def test_each_free_cell_is_handed_out_once_then_none(store):
    mine = store.start_invocation("k", "me", [], "serial", 3, 0)
    summary = SweepSummary("k", 3, 0)
    claims = Claims(store, "k", mine, TASKS, summary)
    got = [claims.next() for _ in range(3)]
    assert [t.cell_key for t in got] == [t.cell_key for t in TASKS]
    assert claims.next() is None and summary.skipped == 0


def test_a_cell_another_sweep_holds_is_looked_at_again_and_taken_when_let_go(store,
                                                                               monkeypatch):
    monkeypatch.setattr(claims_mod, "CLAIM_POLL_S", 0.0)      # look again at once
    other = store.start_invocation("k", "other", [], "serial", 1, 0)
    mine = store.start_invocation("k", "me", [], "serial", 3, 0)
    assert store.claim_cell("k", TASKS[1].cell_key, other) == "claimed"
    summary = SweepSummary("k", 3, 0)
    claims = Claims(store, "k", mine, TASKS, summary)
    first = [claims.next(), claims.next()]
    assert [t.cell_key for t in first] == [TASKS[0].cell_key, TASKS[2].cell_key]
    assert claims.next() is WAIT                              # only the held one is left
    store.end_invocation(other, 0, 0, "interrupted")          # the other lets go of it
    assert claims.next().cell_key == TASKS[1].cell_key
    assert claims.next() is None


def test_a_held_cell_the_other_sweep_finishes_counts_as_skipped(store, monkeypatch):
    monkeypatch.setattr(claims_mod, "CLAIM_POLL_S", 0.0)
    other = store.start_invocation("k", "other", [], "serial", 1, 0)
    mine = store.start_invocation("k", "me", [], "serial", 3, 0)
    store.claim_cell("k", TASKS[0].cell_key, other)
    store.write_cell("k", TASKS[2].cell_key, {}, COUNTS)      # finished before this sweep
    summary = SweepSummary("k", 3, 0)
    claims = Claims(store, "k", mine, TASKS, summary)
    assert claims.next().cell_key == TASKS[1].cell_key     # cells are looked at lazily
    assert summary.skipped == 0
    assert claims.next() is WAIT                              # cell 2 finished, 0 held
    assert summary.skipped == 1
    store.write_cell("k", TASKS[0].cell_key, {}, COUNTS)      # the other stores its cell
    assert claims.next() is None and summary.skipped == 2
