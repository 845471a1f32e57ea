"""Helper processes that end with the process that started them.

A sweep's workers and a first run's compile-ahead helper are child processes. When the
main process ends in an orderly way it stops them itself. :func:`exit_with_parent` covers
the other case, a main process killed outright (SIGKILL, out of memory).
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import time
from typing import Any

#: seconds between a worker's looks at whether its main process still lives
PARENT_POLL_S = 1.0


def exit_with_parent(parent: int) -> None:
    """Exit this process when process ``parent`` dies: the kernel sends SIGKILL on Linux
    (``prctl(PR_SET_PDEATHSIG)``); elsewhere, and as a fallback, a daemon thread polls
    ``os.getppid()`` (which changes when the parent dies) every :data:`PARENT_POLL_S`."""
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            pr_set_pdeathsig = 1
            ctypes.CDLL(None, use_errno=True).prctl(pr_set_pdeathsig, int(signal.SIGKILL),
                                                    0, 0, 0)
        except (OSError, AttributeError):
            pass
    if os.getppid() != parent:  # it died before the line above
        os._exit(1)

    def watch() -> None:
        while True:
            time.sleep(PARENT_POLL_S)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=watch, name="hgchan-parent-watch", daemon=True).start()


def usable_cores() -> int:
    """Cores this process may run on: its CPU affinity, and the cgroup's CPU quota
    (``cpu.max``, as under ``docker --cpus``) where there is one."""
    try:
        cores = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        cores = os.cpu_count() or 1
    try:
        with open("/sys/fs/cgroup/cpu.max") as f:
            quota, period = f.read().split()[:2]
        if quota != "max":
            cores = min(cores, max(1, int(int(quota) // int(period))))
    except (OSError, ValueError):
        pass
    return cores


def worker_init(parent: int) -> None:
    """A worker process's start: it ignores Ctrl-C (the main process handles it and stops
    the workers) and exits when the main process dies, even by SIGKILL."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    exit_with_parent(parent)


def stop_pool(pool: Any, finished: bool) -> None:
    """Shut a :class:`concurrent.futures.ProcessPoolExecutor` of workers down. After a
    finished run, wait for it. Else (a signal, an error) kill its worker processes first
    and do not wait: ``shutdown(wait=True)`` alone lets every cell in flight run to its
    end, and a network sweep's ``-j 2`` took 6-12 s to act on Ctrl-C or SIGTERM (found by
    review; tests/faults/test_signals.py). SIGKILL, not SIGTERM: inside an integration a
    worker's :func:`~hgchan.channel.integrator.interrupt_flag` turns SIGTERM into an
    :class:`~hgchan.errors.Interrupted` result, and the worker goes on to the next call
    already queued, which the main process's exit then waits for (measured: a hang past
    15 s). A worker holds nothing to save: the main process stores every result, and what
    it stored stays."""
    if not finished:
        for proc in list((getattr(pool, "_processes", None) or {}).values()):
            proc.kill()
    pool.shutdown(wait=finished, cancel_futures=True)
