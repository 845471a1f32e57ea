import numpy as np
import pytest


@pytest.hookimpl(tryfirst=True)
def pytest_cmdline_main(config):
    """The default run on every usable core: ``-n auto --dist loadgroup`` (pytest-xdist)
    unless the command line chose otherwise (docs/testing.md, "Both cores").

    Not in ``addopts``, because ``-p no:xdist`` would then refuse the ``-n`` there. Left
    alone: pytest-xdist absent or disabled (``-p no:xdist``), ``-n``/``--dist``/``--tx``
    given, ``--pdb``, ``--collect-only``, and an xdist worker's own start (which calls this
    hook too). ``auto`` is :func:`pytest_xdist_auto_num_workers`: on one core, no worker
    at all (the tests run in this process, as before). ``loadgroup`` hands out single
    tests, except that tests marked ``xdist_group(name)`` go to one worker together."""
    option = config.option
    if (not config.pluginmanager.hasplugin("xdist") or hasattr(config, "workerinput")
            or option.numprocesses is not None or option.dist != "no" or option.tx
            or option.usepdb or option.collectonly):
        return
    option.numprocesses = "auto"
    option.dist = "loadgroup"


@pytest.hookimpl(optionalhook=True)  # pytest-xdist's hook: unknown without it
def pytest_xdist_auto_num_workers(config):
    """``-n auto``: the cores this process may use (affinity and cgroup quota,
    :func:`hgchan.processes.usable_cores`; xdist's own count sees neither a quota nor,
    without psutil, physical cores), and 0 (no workers, the run in this process) on one.
    ``PYTEST_XDIST_AUTO_NUM_WORKERS`` still overrides it."""
    import os

    from hgchan.processes import usable_cores

    if os.environ.get("PYTEST_XDIST_AUTO_NUM_WORKERS"):
        return None  # xdist's own provider reads it
    cores = usable_cores()
    return cores if cores > 1 else 0


#: the longest the warm-up may take before the tests start anyway (its slowest family
#: took 148 s of wall time at load 7.5 on 2 cores; the tests then compile what is left)
WARM_TIMEOUT_S = 900.0


def _whole_suite(config) -> bool:
    """Whether the command line runs the whole suite: no file or test named, no ``-k``,
    no ``--lf``/``--ff`` (``-m`` is allowed: ``-m slow`` is a bigger run still)."""
    from pathlib import Path

    option = config.option
    if getattr(option, "keyword", "") or getattr(option, "lf", False) or getattr(
            option, "failedfirst", False):
        return False
    root = Path(str(config.rootpath)).resolve()
    tests = {root, root / "tests"}
    return all(Path(a).resolve() in tests for a in config.args)


@pytest.hookimpl(tryfirst=True)
def pytest_sessionstart(session):
    """Before the whole suite starts (not in an xdist worker, not for a chosen file or test,
    not with ``--collect-only``), compile each kernel family that has no cache entry yet,
    once, in processes of its own on the usable cores (``tests/helpers/_warm.py``): then no
    worker, sweep or example process compiles it again. ``HGCHAN_TEST_WARM=0`` skips it."""
    import os
    import subprocess
    import sys
    import tempfile
    import time
    from pathlib import Path
    from typing import Any

    config = session.config
    if (hasattr(config, "workerinput") or config.option.collectonly
            or os.environ.get("HGCHAN_TEST_WARM", "1").strip().lower() in ("0", "no", "off")
            or os.environ.get("NUMBA_DISABLE_JIT", "0") not in ("", "0")
            or not _whole_suite(config)):
        return
    import _tree
    import _warm
    from hgchan.processes import usable_cores

    todo = _warm.cold()
    if not todo:
        return
    write = config.pluginmanager.get_plugin("terminalreporter")
    say = write.write_line if write is not None else print
    say(f"compiling the kernels the tests use (first run only): {', '.join(todo)} ...")
    start = time.monotonic()
    env = _tree.env(HGCHAN_COMPILE_AHEAD="0")
    script = str(Path(_warm.__file__).resolve())
    running: list[tuple[str, subprocess.Popen, Any]] = []
    failed = []
    try:
        while todo or running:
            if time.monotonic() - start > WARM_TIMEOUT_S:
                failed += [f"{f} (still compiling after {WARM_TIMEOUT_S:.0f} s)"
                           for f, _, _ in running] + todo
                break
            while todo and len(running) < max(1, usable_cores()):
                family = todo.pop(0)
                err = tempfile.TemporaryFile("w+")
                # --parent: the child dies with this process, whatever ends it (SIGTERM)
                running.append((family, subprocess.Popen(
                    [sys.executable, script, "--parent", str(os.getpid()), family], env=env,
                    stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=err), err))
            time.sleep(0.2)
            for item in [r for r in running if r[1].poll() is not None]:
                running.remove(item)
                family, proc, err = item
                if proc.returncode:
                    err.seek(0)
                    last = (err.read().strip().splitlines() or [f"exit {proc.returncode}"])
                    failed.append(f"{family} ({last[-1][:200]})")
                err.close()
    finally:
        for _, proc, err in running:
            proc.kill()
            proc.wait()
            err.close()
    note = f"; not warmed (the tests compile them): {', '.join(failed)}" if failed else ""
    say(f"compiled in {time.monotonic() - start:.0f} s{note}")


@pytest.fixture
def rng():
    return np.random.default_rng(0)


@pytest.fixture(scope="session")
def reference_period():
    """``reference_period(E, scene="paper-send-signal", **changes)``: the steady period of
    gel 1 (median spacing of its deswell switches after the first third of 600 tau) from
    the independent integration of the reduced model
    (:func:`hgchan.analysis.accuracy.hard_cases.reference_switches`: the paper's equations
    written out, scipy LSODA at rtol 1e-10), not from hgchan's kernel. Cached per call."""
    from functools import lru_cache

    from hgchan.analysis.accuracy.hard_cases import reference_switches
    from hgchan.scenes import load_scene

    @lru_cache(maxsize=None)
    def period(E, scene="paper-send-signal", duration=600.0, **changes):
        sc = load_scene(scene).replace(**changes) if changes else load_scene(scene)
        t = np.array([t for t, g, mode in reference_switches(sc, E, duration)
                      if g == 0 and mode == 0])
        return float(np.median(np.diff(t[t > duration / 3])))

    return period
