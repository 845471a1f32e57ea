"""Compile ahead: a helper process compiles part of a kernel while this one compiles the rest.

numba compiles one function at a time, under a process-wide lock, so the first run of a
model uses one core however many there are. A compiled caller needs its callees first, and
this process reaches them in its own order. For the full model without a helper: the
Jacobian's cell blocks about 3 s into the compilation, the block factorisation and solve at
6 s, the switch at 10 s (measured in December 2026). A model module can name, in
``ahead_plan()``, functions its entry point reaches *late*, each with the exact signature it
is called with. While this process compiles the entry point, :func:`compiling_ahead` runs
``python -P -m hgchan.channel._ahead <module> <pid>`` on another core. The helper compiles
the plan, and whatever the plan calls that is not cached yet, into numba's disk cache. When
this process gets to those functions, it loads them from the cache instead of compiling
them.

It is only a cache, so nothing depends on the helper:

- A function the helper is compiling at the moment this process needs it is waited for
  (at most :data:`WAIT_S`); one the helper has not started yet is compiled here as usual,
  and both processes then write the same entry.
- A cache entry is two files, an index and a data file, each replaced atomically.
  :func:`hgchan.channel._cache.order_cache_writes` makes numba write the data file first,
  so a process that reads between the two writes, or a helper stopped between them,
  leaves a missing entry, never the old code under the new name.
- The helper's output goes to ``/dev/null``, and any failure there only costs the time
  it would have saved.
- The helper is stopped when the run ends. It dies with a Ctrl-C like its parent, and
  with its parent if that is killed (:func:`hgchan.processes.exit_with_parent`).

It starts only where a second core is likely free: the entry point and the plan are not
all cached yet, this process may use two cores (affinity and cgroup quota), it runs in the
main thread of a main process (not in a sweep's worker or a pytest-xdist worker), and
``HGCHAN_COMPILE_AHEAD`` is not ``0``, ``false``, ``no`` or ``off``. test_ahead checks that
every planned signature is the one a run compiles and loads, so a plan cannot quietly go
stale.
"""

from __future__ import annotations

import importlib
import os
import subprocess
import sys
from contextlib import contextmanager
from typing import Any, Iterator

from hgchan.processes import usable_cores  # used here (and patched in tests)

ENV = "HGCHAN_COMPILE_AHEAD"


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


def plan_cached(plan: list[tuple[Any, tuple]]) -> bool:
    """Whether every ``(dispatcher, signature)`` of a plan has a fresh disk cache entry
    (a run of another variant may have compiled them). True when that cannot be told."""
    try:
        return all(any(key[0] == sig for key in d._cache._cache_file._load_index())
                   for d, sig in plan)
    except Exception:
        return True


def wanted(module: Any, entry: Any) -> bool:
    """Whether a helper would shorten the first compilation of ``entry``, the entry point
    of the model module ``module``, here (module docstring)."""
    if os.environ.get(ENV, "1").strip().lower() in ("0", "false", "no", "off"):
        return False
    if has_cached_code(entry):
        return False  # the usual case, after one small file read
    import multiprocessing
    import threading

    from numba.core import config

    if config.DISABLE_JIT or not sys.executable or usable_cores() < 2:
        return False
    # a sweep's worker processes (a process pool, dask) and pytest-xdist's workers already
    # use the other cores, and so may the other threads of a process
    if (multiprocessing.current_process().name != "MainProcess"
            or threading.current_thread() is not threading.main_thread()
            or "PYTEST_XDIST_WORKER" in os.environ):
        return False
    try:
        plan = module.ahead_plan()
    except Exception:  # a plan that cannot be built: no helper, the run goes on
        return False
    return not plan_cached(plan)


def start(module: str) -> subprocess.Popen | None:
    """Start the helper for the model module ``module`` (a dotted name). None if the
    process cannot be started. ``-P``: no current directory on the helper's path. Its
    stdout carries its progress (:class:`Progress`)."""
    try:
        return subprocess.Popen(
            [sys.executable, "-P", "-m", "hgchan.channel._ahead", module, str(os.getpid())],
            stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
            close_fds=True)
    except OSError:
        return None


def stop(proc: subprocess.Popen | None) -> None:
    """End the helper if it is still compiling. Killed in the middle of a cache write, it
    leaves no entry that names wrong code (:func:`hgchan.channel._cache.order_cache_writes`)."""
    if proc is None:
        return
    if proc.poll() is None:
        proc.terminate()
    try:
        proc.wait(timeout=5)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
    if proc.stdout is not None:
        proc.stdout.close()


#: the longest the main process waits for the helper to finish the function it needs: about
#: what the longest of the plan takes the helper (the full model's cell blocks, 1.8-2.2 s).
#: Where the helper is that slow, compiling here instead would cost about as much.
WAIT_S = 2.0


class Progress:
    """What the helper has finished, read from its stdout (one line per plan item) by a
    daemon thread."""

    def __init__(self, proc: subprocess.Popen) -> None:
        import threading

        self.done = 0
        self.ended = False
        self._changed = threading.Condition()
        self._thread = threading.Thread(target=self._read, args=(proc.stdout,),
                                        name="hgchan-compile-ahead", daemon=True)
        self._thread.start()

    def _read(self, stream: Any) -> None:
        try:
            for line in stream:
                with self._changed:
                    if line.strip().isdigit():
                        self.done = int(line) + 1
                    self._changed.notify_all()
        except (OSError, ValueError):
            pass
        finally:
            with self._changed:
                self.ended = True
                self._changed.notify_all()

    def wait_for(self, item: int, timeout: float = WAIT_S) -> bool:
        """If the helper is compiling plan item ``item`` now, wait until it has finished it
        (at most ``timeout`` s). True if it did; False at once if the helper is elsewhere:
        behind (this process compiles the item itself) or gone."""
        with self._changed:
            if self.ended or self.done != item:
                return False
            return self._changed.wait_for(lambda: self.ended or self.done > item, timeout) \
                and self.done > item


def await_helper(plan: list[tuple[Any, tuple]], progress: Progress,
                 wait: float = WAIT_S) -> list[Any]:
    """Make each planned dispatcher's cache lookup of its planned signature wait for the
    helper (at most ``wait`` s) when the helper is compiling it right then (and look
    again), instead of compiling it a second time here. Returns the caches to restore."""
    caches = []
    for item, (dispatcher, signature) in enumerate(plan):
        cache = getattr(dispatcher, "_cache", None)
        original = getattr(cache, "load_overload", None)
        if original is None:
            continue

        def load_overload(sig: Any, target_context: Any, _original: Any = original,
                          _item: int = item, _planned: tuple = signature) -> Any:
            found = _original(sig, target_context)
            if found is None and tuple(sig) == _planned and progress.wait_for(_item, wait):
                found = _original(sig, target_context)
            return found

        cache.load_overload = load_overload
        caches.append(cache)
    return caches


@contextmanager
def compiling_ahead(module: Any, entry: Any) -> Iterator[subprocess.Popen | None]:
    """While active, a helper compiles ``module.ahead_plan()`` (``module``: the model's
    kernel module) if ``entry`` (the entry point this run calls) is not cached yet
    (:func:`wanted`), and this process waits for a planned function the helper is
    compiling at that moment: at most ``module.AHEAD_WAIT_S`` s if the module sets it (a
    plan of long items), else :data:`WAIT_S`. Yields the helper process or None."""
    proc = start(module.__name__) if wanted(module, entry) else None
    caches = []
    try:
        if proc is not None and proc.stdout is not None:
            try:
                caches = await_helper(module.ahead_plan(), Progress(proc),
                                      float(getattr(module, "AHEAD_WAIT_S", WAIT_S)))
            except Exception:  # no waiting then; the helper's cache entries still count
                caches = []
        yield proc
    finally:
        for cache in caches:
            cache.__dict__.pop("load_overload", None)
        stop(proc)


def compile_plan(plan: list[tuple[Any, tuple]], report: Any = None) -> int:
    """Compile each ``(dispatcher, signature)`` of a plan (numba saves it to its disk
    cache), writing each item's index to ``report`` (a text stream) when it is done.
    Returns how many."""
    for item, (dispatcher, signature) in enumerate(plan):
        dispatcher.compile(signature)
        if report is not None:
            report.write(f"{item}\n")
            report.flush()
    return len(plan)


def main(argv: list[str]) -> int:
    """The helper: ``python -P -m hgchan.channel._ahead MODULE [PARENT_PID]``."""
    if len(argv) not in (1, 2) or (len(argv) == 2 and not argv[1].isdigit()):
        sys.stderr.write("usage: python -m hgchan.channel._ahead MODULE [PARENT_PID]\n")
        return 2
    try:
        if len(argv) == 2:
            from hgchan.processes import exit_with_parent

            exit_with_parent(int(argv[1]))
        module = importlib.import_module(argv[0])
        compile_plan(module.ahead_plan(), sys.stdout)
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:  # the main process has gone
        return 0
    except Exception as exc:  # the main process compiles whatever is missing
        sys.stderr.write(f"compile ahead: {type(exc).__name__}: {exc}\n")
        return 3
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
