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
print(json.dumps({{"overloads": [[s in d.overloads, len(d.overloads)] for d, s in m.ahead_plan()],
                   "advance_cached": _ahead.has_cached_code(m.advance)}}))
"""

MODELS = {
    "hgchan.channel._full_kernel": "from hgchan.channel.full import FullChannel\n"
                                   "ch = FullChannel(load_scene('short-gap-full'), cells=8)",
    "hgchan.channel._reduced_kernel": "from hgchan.channel.reduced import ReducedChannel\n"
                                      "ch = ReducedChannel(load_scene())",
}


def _python(args: list[str], cache: str, **env: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, *args], capture_output=True, text=True,
                          timeout=600, env=dict(os.environ, NUMBA_CACHE_DIR=cache, **env))


@pytest.fixture(scope="module", params=sorted(MODELS))
def helper_cache(request, tmp_path_factory):
    """A model module's name, and a cache directory its helper alone has filled."""
    cache = str(tmp_path_factory.mktemp("numba-cache"))
    out = _python(["-m", "hgchan.channel._ahead", request.param], cache)
    assert out.returncode == 0, out.stderr
    return request.param, cache


def test_the_helper_caches_the_plan_and_nothing_else(helper_cache):
    module, cache = helper_cache
    out = _python(["-c", PLAN_STATE.format(module=module)], cache)
    assert out.returncode == 0, out.stderr
    state = json.loads(out.stdout)
    assert state["cached"] and all(state["cached"])
    assert state["advance_cached"] is False  # the entry point is the main process's


def test_the_plan_has_the_signatures_a_run_compiles(helper_cache):
    # the run compiles advance (not cached) and, through it, asks each planned function for
    # the signature of its call: it must be the planned one, and the only one
    module, cache = helper_cache
    code = RUN_THEN_OVERLOADS.format(module=module, channel=MODELS[module])
    out = _python(["-c", code], cache, HGCHAN_COMPILE_AHEAD="0")
    assert out.returncode == 0, out.stderr
    state = json.loads(out.stdout)
    assert state["overloads"] and state["overloads"] == [[True, 1]] * len(state["overloads"])
    assert state["advance_cached"] is True  # and the next run would start no helper


def test_the_helper_refuses_a_bad_command_line():
    assert _ahead.main([]) == 2
    assert _ahead.main(["hgchan.no_such_module"]) == 3


def test_no_helper_when_switched_off_or_cached(monkeypatch):
    monkeypatch.setenv(_ahead.ENV, "0")
    assert not _ahead.wanted(fk.advance)
    monkeypatch.setenv(_ahead.ENV, "1")
    monkeypatch.setattr(_ahead, "has_cached_code", lambda entry: True)
    assert not _ahead.wanted(fk.advance)
    monkeypatch.setattr(_ahead, "has_cached_code", lambda entry: False)
    monkeypatch.setattr(_ahead, "usable_cores", lambda: 1)
    assert not _ahead.wanted(fk.advance)
    monkeypatch.setattr(_ahead, "usable_cores", lambda: 2)
    assert _ahead.wanted(fk.advance)


def test_the_helper_is_stopped_with_the_run(monkeypatch):
    monkeypatch.setattr(_ahead, "wanted", lambda entry: True)
    monkeypatch.setattr(_ahead, "start", lambda module: subprocess.Popen(
        [sys.executable, "-c", "import time; time.sleep(60)"]))
    with pytest.raises(RuntimeError):
        with _ahead.compiling_ahead(fk.__name__, fk.advance) as proc:
            assert proc.poll() is None
            raise RuntimeError("the run failed")
    assert proc.poll() is not None  # terminated, and waited for
