"""Compile ahead (``_ahead``): the helper fills numba's cache with the plan, the plan's
signatures are the ones a run compiles, and the helper starts only where it helps.

For each model with a plan, the two process tests share one empty cache directory, in
order: the helper alone, then a short run of the model in a fresh process. The run loads
what the helper compiled; anything the run compiles for another signature would show up in
the dispatchers' overloads.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from hgchan.channel import _ahead
from hgchan.channel import _full_kernel as fk

PLAN_STATE = """
import json
from hgchan.channel import _ahead
import {module} as m
print(json.dumps({{
    "cached": [d._cache.load_overload(s, d.targetctx) is not None for d, s in m.ahead_plan()],
    "plan_cached": _ahead.plan_cached(m.ahead_plan()),
    "advance_cached": _ahead.has_cached_code(m.advance),
}}))
"""

RUN_THEN_OVERLOADS = """
import json
import numpy as np
from hgchan.channel import _ahead
import {module} as m
from hgchan.scenes import load_scene
from hgchan.transmitter import StrainSchedule
{channel}
ch.transmit(StrainSchedule(np.array([0.0, 2.0, 4.0]), np.array([0.0, 0.2]), np.array([0, 1])))
plan = m.ahead_plan()
print(json.dumps({{"overloads": [[s in d.overloads, len(d.overloads)] for d, s in plan],
                   "loaded": [d.stats.cache_hits[s] for d, s in plan],
                   "compiled": [sum(d.stats.cache_misses.values()) for d, s in plan],
                   "advance_cached": _ahead.has_cached_code(m.advance)}}))
"""

MODELS = {
    "hgchan.channel._full_kernel": "from hgchan.channel.full import FullChannel\n"
                                   "ch = FullChannel(load_scene('short-gap-full'), cells=8)",
    "hgchan.channel._reduced_kernel": "from hgchan.channel.reduced import ReducedChannel\n"
                                      "ch = ReducedChannel(load_scene())",
    "hgchan.channel._network_kernel": "from hgchan.channel.network import NetworkChannel\n"
                                      "from hgchan.network import load_network\n"
                                      "ch = NetworkChannel(load_network('chain-3'))",
    "hgchan.channel._full_row_kernel": "from hgchan.channel.full_row import FullRowChannel\n"
                                       "from hgchan.network import load_network\n"
                                       "ch = FullRowChannel(load_network('chain-3-full'), "
                                       "cells=8)",
}


def _python(args: list[str], cache: str, **env: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, *args], capture_output=True, text=True,
                          timeout=600, env=dict(os.environ, NUMBA_CACHE_DIR=cache, **env))


# the full and network kernels' plans compile for ~27 s and ~12 s: with -m slow; the
# reduced one runs by default
@pytest.fixture(scope="module", params=[
    pytest.param(m, marks=pytest.mark.slow) if "reduced" not in m else m
    for m in sorted(MODELS)])
def helper_cache(request, tmp_path_factory):
    """A model module's name, and a cache directory its helper alone has filled."""
    cache = str(tmp_path_factory.mktemp("numba-cache"))
    out = _python(["-m", "hgchan.channel._ahead", request.param], cache)
    assert out.returncode == 0, out.stderr
    return request.param, cache


def test_the_helper_caches_the_plan_but_not_the_entry_point(helper_cache):
    module, cache = helper_cache
    out = _python(["-c", PLAN_STATE.format(module=module)], cache)
    assert out.returncode == 0, out.stderr
    state = json.loads(out.stdout)
    assert state["cached"] and all(state["cached"]) and state["plan_cached"] is True
    assert state["advance_cached"] is False  # the entry point is the main process's


def test_the_plan_has_the_signatures_a_run_compiles(helper_cache):
    # the run compiles advance (not cached) and, through it, asks each planned function for
    # the signature of its call: it must be the planned one, and the only one
    module, cache = helper_cache
    code = RUN_THEN_OVERLOADS.format(module=module, channel=MODELS[module])
    out = _python(["-c", code], cache, HGCHAN_COMPILE_AHEAD="0")
    assert out.returncode == 0, out.stderr
    state = json.loads(out.stdout)
    n = len(state["overloads"])
    assert n and state["overloads"] == [[True, 1]] * n
    # ... loaded from what the helper compiled, none compiled again
    assert state["loaded"] == [1] * n and state["compiled"] == [0] * n
    assert state["advance_cached"] is True  # and the next run would start no helper


def test_the_helper_refuses_a_bad_command_line():
    assert _ahead.main([]) == 2
    assert _ahead.main([fk.__name__, "not-a-pid"]) == 2
    assert _ahead.main(["hgchan.no_such_module"]) == 3


def test_no_helper_where_no_second_core_is_free(monkeypatch):
    import threading

    monkeypatch.delenv("PYTEST_XDIST_WORKER", raising=False)
    monkeypatch.setattr(_ahead, "has_cached_code", lambda entry: False)
    monkeypatch.setattr(_ahead, "plan_cached", lambda plan: False)
    monkeypatch.setattr(_ahead, "usable_cores", lambda: 2)
    monkeypatch.setenv(_ahead.ENV, "1")
    assert _ahead.wanted(fk, fk.advance)  # the control: all conditions met
    for off in ("0", "off", "False"):
        monkeypatch.setenv(_ahead.ENV, off)
        assert not _ahead.wanted(fk, fk.advance), off
    monkeypatch.setenv(_ahead.ENV, "1")
    monkeypatch.setattr(_ahead, "usable_cores", lambda: 1)
    assert not _ahead.wanted(fk, fk.advance)
    monkeypatch.setattr(_ahead, "usable_cores", lambda: 2)
    monkeypatch.setenv("PYTEST_XDIST_WORKER", "gw0")
    assert not _ahead.wanted(fk, fk.advance)
    monkeypatch.delenv("PYTEST_XDIST_WORKER")
    seen = []
    worker = threading.Thread(target=lambda: seen.append(_ahead.wanted(fk, fk.advance)))
    worker.start()
    worker.join()
    assert seen == [False]  # not from another thread
    monkeypatch.setattr(_ahead, "plan_cached", lambda plan: True)
    assert not _ahead.wanted(fk, fk.advance)  # another variant compiled the plan already
    monkeypatch.setattr(_ahead, "plan_cached", lambda plan: False)
    monkeypatch.setattr(_ahead, "has_cached_code", lambda entry: True)
    assert not _ahead.wanted(fk, fk.advance)


def test_the_helper_is_stopped_with_the_run(monkeypatch):
    monkeypatch.setattr(_ahead, "wanted", lambda module, entry: True)
    monkeypatch.setattr(_ahead, "start", lambda module: subprocess.Popen(
        [sys.executable, "-c", "import time; time.sleep(60)"]))
    with pytest.raises(RuntimeError):
        with _ahead.compiling_ahead(fk, fk.advance) as proc:
            assert proc.poll() is None
            raise RuntimeError("the run failed")
    assert proc.poll() is not None  # terminated, and waited for


def test_the_helper_dies_with_its_parent(tmp_path):
    """A parent killed outright (no ``finally``): the helper must not compile on."""
    code = ("import subprocess, sys, time\n"
            "p = subprocess.Popen([sys.executable, '-P', '-m', 'hgchan.channel._ahead', "
            f"'{fk.__name__}', str(__import__('os').getpid())])\n"
            "print(p.pid, flush=True)\n"
            "time.sleep(60)\n")
    parent = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True,
                              env=dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path)))
    helper = int(parent.stdout.readline())
    parent.kill()
    parent.wait()
    import time

    for _ in range(100):  # PR_SET_PDEATHSIG: at once on Linux; else within PARENT_POLL_S
        try:
            os.kill(helper, 0)
        except ProcessLookupError:
            break
        try:  # a zombie of ours? (not here: the helper's parent was the killed process)
            if open(f"/proc/{helper}/stat").read().split()[2] == "Z":
                break
        except OSError:
            break
        time.sleep(0.05)
    else:
        os.kill(helper, 9)
        pytest.fail("the helper outlived its parent by 5 s")


class _Cache:
    """A dispatcher's cache whose entry appears when a file does."""

    def __init__(self, path):
        self.path = path

    def load_overload(self, sig, target_context):
        return "machine code" if self.path.exists() else None


class _Dispatcher:
    def __init__(self, path):
        self._cache = _Cache(path)


def test_a_function_the_helper_is_compiling_is_waited_for(tmp_path):
    import time

    from numba import types

    first, second = tmp_path / "first", tmp_path / "second"
    plan = [(_Dispatcher(first), (types.float64,)), (_Dispatcher(second), (types.int64,))]
    # a fake helper: item 0 takes 0.6 s, then it stays on item 1 for good
    code = (f"import pathlib, time\ntime.sleep(0.6)\npathlib.Path({str(first)!r}).touch()\n"
            "print(0, flush=True)\ntime.sleep(30)\n")
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE)
    try:
        caches = _ahead.await_helper(plan, _ahead.Progress(proc))
        start = time.perf_counter()
        assert caches[0].load_overload((types.int32,), None) is None  # not the planned one
        assert time.perf_counter() - start < 0.3  # ... so no wait
        assert caches[1].load_overload((types.int64,), None) is None  # helper not there yet
        assert time.perf_counter() - start < 0.3
        assert caches[0].load_overload((types.float64,), None) == "machine code"
        waited = time.perf_counter() - start
        assert 0.3 < waited < 0.6 + _ahead.WAIT_S  # waited for the helper's item 0
        start = time.perf_counter()  # the helper is on item 1 now and never finishes it
        assert caches[1].load_overload((types.int64,), None) is None
        assert _ahead.WAIT_S - 0.1 < time.perf_counter() - start < _ahead.WAIT_S + 1.0
    finally:
        _ahead.stop(proc)
    start = time.perf_counter()  # the helper gone: no wait
    assert caches[1].load_overload((types.int64,), None) is None
    assert time.perf_counter() - start < 0.3


def test_a_plan_that_cannot_be_built_starts_no_helper(monkeypatch):
    class Broken:
        __name__ = "hgchan.channel._broken"

        @staticmethod
        def ahead_plan():
            raise AttributeError("numba moved typeof")

    monkeypatch.delenv("PYTEST_XDIST_WORKER", raising=False)
    monkeypatch.setenv(_ahead.ENV, "1")
    monkeypatch.setattr(_ahead, "has_cached_code", lambda entry: False)
    monkeypatch.setattr(_ahead, "usable_cores", lambda: 2)
    assert not _ahead.wanted(Broken, fk.advance)
    with _ahead.compiling_ahead(Broken, fk.advance) as proc:  # and the run goes on
        assert proc is None


def test_a_model_module_sets_how_long_to_wait_for_the_helper(monkeypatch):
    # the row kernel's plan items take the helper seconds each: it waits longer than WAIT_S
    from hgchan.channel import _full_row_kernel as rk

    assert rk.AHEAD_WAIT_S > _ahead.WAIT_S
    waits = {}

    def record(plan, progress, wait=_ahead.WAIT_S):
        waits[len(plan)] = wait
        return []

    monkeypatch.setattr(_ahead, "await_helper", record)
    monkeypatch.setattr(_ahead, "wanted", lambda module, entry: True)
    monkeypatch.setattr(_ahead, "start", lambda module: subprocess.Popen(
        [sys.executable, "-c", "import time; time.sleep(60)"], stdout=subprocess.PIPE))
    for module in (rk, fk):  # the two-gel kernel sets none: WAIT_S
        with _ahead.compiling_ahead(module, module.advance):
            pass
    assert waits == {len(rk.ahead_plan()): rk.AHEAD_WAIT_S, len(fk.ahead_plan()): _ahead.WAIT_S}
