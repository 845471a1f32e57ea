"""Compile ahead: a helper process compiles part of a kernel while this one compiles the rest.

numba compiles one function at a time, under a process-wide lock, so the first run of a
model uses one core however many there are. A compiled caller needs its callees first, and
this process reaches them in its own order (for the full model: the Jacobian's pieces
after about 3 s, the linear solves after 6 s, the switch after 10 s; measured in December
2026). A model module can name, in ``ahead_plan()``, the functions its entry point reaches
*last*, each with the exact signature it is called with. While this process compiles the
entry point, :func:`compiling_ahead` runs ``python -m hgchan.channel._ahead <module>`` on
another core. The helper compiles the plan and writes it to numba's disk cache. When this
process gets to those functions, it loads them from the cache instead of compiling them.

It is only a cache, so nothing depends on the helper:

- A function the helper has not finished yet is compiled here as usual, and both
  processes write the same cache entry.
- numba writes cache files atomically, by a temporary file and a rename.
- The helper's output goes to ``/dev/null``, and any failure there only costs the time
  it would have saved.
- The helper is stopped when the run ends, and it dies with a Ctrl-C like its parent.

It starts only if the entry point has no cached code, the machine has a second core, this
is the main process (not a sweep's worker) and ``HGCHAN_COMPILE_AHEAD`` is not ``0``.
test_ahead checks that every planned signature is the one a run compiles, so a plan
cannot quietly go stale.
"""

from __future__ import annotations

import importlib
import os
import subprocess
import sys
from contextlib import contextmanager
from typing import Any, Iterator

ENV = "HGCHAN_COMPILE_AHEAD"


def usable_cores() -> int:
    """Cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def has_cached_code(entry: Any) -> bool:
    """Whether the numba dispatcher ``entry`` has machine code in memory or any entry in its
    disk cache that is fresh for the current sources. True when that cannot be told, so that
    no helper starts then."""
    try:
        if entry.overloads:
            return True
        return bool(entry._cache._cache_file._load_index())
    except Exception:  # numba internals differ, no cache, ...: no helper
        return True


def wanted(entry: Any) -> bool:
    """Whether a helper would shorten the first compilation of ``entry`` here."""
    if os.environ.get(ENV, "1").strip() == "0" or has_cached_code(entry):
        return False  # the usual case, after one small file read
    import multiprocessing

    from numba.core import config

    if config.DISABLE_JIT or usable_cores() < 2 or not sys.executable:
        return False
    # a sweep's worker processes (a process pool, dask) already use the other cores
    return multiprocessing.current_process().name == "MainProcess"


def start(module: str) -> subprocess.Popen | None:
    """Start the helper for the model module ``module`` (a dotted name). None if the
    process cannot be started."""
    try:
        return subprocess.Popen(
            [sys.executable, "-m", "hgchan.channel._ahead", module],
            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
            close_fds=True)
    except OSError:
        return None


def stop(proc: subprocess.Popen | None) -> None:
    """End the helper if it is still compiling (a cache write in progress is atomic)."""
    if proc is None:
        return
    if proc.poll() is None:
        proc.terminate()
    try:
        proc.wait(timeout=5)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()


@contextmanager
def compiling_ahead(module: str, entry: Any) -> Iterator[subprocess.Popen | None]:
    """While active, a helper compiles ``module.ahead_plan()`` if ``entry`` (the model's
    compiled entry point) is not cached yet (:func:`wanted`). Yields the helper process or
    None."""
    proc = start(module) if wanted(entry) else None
    try:
        yield proc
    finally:
        stop(proc)


def compile_plan(plan: list[tuple[Any, tuple]]) -> int:
    """Compile each ``(dispatcher, signature)`` of a plan (numba saves it to its disk
    cache). Returns how many."""
    for dispatcher, signature in plan:
        dispatcher.compile(signature)
    return len(plan)


def main(argv: list[str]) -> int:
    """The helper: ``python -m hgchan.channel._ahead hgchan.channel._full_kernel``."""
    if len(argv) != 1:
        sys.stderr.write("usage: python -m hgchan.channel._ahead MODULE\n")
        return 2
    try:
        module = importlib.import_module(argv[0])
        compile_plan(module.ahead_plan())
    except KeyboardInterrupt:
        return 130
    except Exception as exc:  # the main process compiles whatever is missing
        sys.stderr.write(f"compile ahead: {type(exc).__name__}: {exc}\n")
        return 3
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
