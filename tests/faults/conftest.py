"""Helpers of the fault suite: real ``hgchan`` subprocesses and looks into a results file.

Every case runs ``python -m hgchan ...`` with this tree's ``src`` first on PYTHONPATH, so
what is tested is what a user's shell runs: exit codes, stderr lines, signals, files.
"""

from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from _tree import SRC

ENV = {**os.environ, "PYTHONPATH": str(SRC), "COLUMNS": "200", "NO_COLOR": "1",
       "TERM": "dumb"}
ENV.pop("HGCHAN_DEBUG", None)


#: runs many ``hgchan`` command lines, each in its own process forked from one that has
#: imported the CLI already (a real process per case, without paying the imports each time):
#: reads a JSON list of argument lists on stdin, writes a JSON list of
#: ``[exit code, stdout, stderr]`` on stdout (exit -9: killed after the timeout)
FORK_DRIVER = r"""
import json, os, runpy, signal, sys, tempfile, time
cases, timeout, warm = json.load(sys.stdin)
try:
    import hgchan.cli  # noqa: F401 - shared by the forked cases
except Exception:
    pass
if warm:  # run once here (output dropped): imports and compiled kernels are then shared
    saved = os.dup(1), os.dup(2)
    null = os.open(os.devnull, os.O_WRONLY)
    os.dup2(null, 1)
    os.dup2(null, 2)
    sys.argv = ["hgchan", *warm]
    try:  # the CLI without the entry point (whose last step ends the process)
        from hgchan.cli import run
        run()
    except BaseException:
        pass
    sys.stdout.flush()
    sys.stderr.flush()
    os.dup2(saved[0], 1)
    os.dup2(saved[1], 2)
results = []
for args in cases:
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        pid = os.fork()
        if pid == 0:
            os.dup2(out.fileno(), 1)
            os.dup2(err.fileno(), 2)
            sys.argv = ["hgchan", *args]
            code = 0
            try:
                runpy.run_module("hgchan", run_name="__main__")
            except SystemExit as exc:
                code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
            except BaseException:
                import traceback
                traceback.print_exc()
                code = 1
            sys.stdout.flush()
            sys.stderr.flush()
            os._exit(code)
        deadline = time.monotonic() + timeout
        while True:
            done, status = os.waitpid(pid, os.WNOHANG)
            if done:
                break
            if time.monotonic() > deadline:
                os.kill(pid, signal.SIGKILL)
                os.waitpid(pid, 0)
                status = -9
                break
            time.sleep(0.01)
        code = os.waitstatus_to_exitcode(status) if status != -9 else -9
        texts = []
        for f in (out, err):
            f.seek(0)
            texts.append(f.read().decode("utf-8", "replace"))
        results.append([code, *texts])
json.dump(results, sys.stdout)
"""


class Hgchan:
    """Runs ``hgchan`` as a subprocess (see the module docstring)."""

    env = ENV

    @staticmethod
    def command(*args: str) -> list[str]:
        return [sys.executable, "-m", "hgchan", *map(str, args)]

    def run(self, *args: str, timeout: float = 120, cwd: Path | None = None,
            env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
        return subprocess.run(self.command(*args), env=env or ENV, cwd=cwd, timeout=timeout,
                              capture_output=True, text=True, errors="replace")

    def run_many(self, cases: list[list[str]], timeout: float = 60,
                 cwd: Path | None = None,
                 warm: list[str] | None = None) -> list[tuple[int, str, str]]:
        """Each argument list as its own ``hgchan`` process (:data:`FORK_DRIVER`):
        ``(exit code, stdout, stderr)`` per case. ``warm``: a command line run once
        before (imports and compiled kernels loaded once, not per case)."""
        import json

        proc = subprocess.run([sys.executable, "-c", FORK_DRIVER], env=ENV, cwd=cwd,
                              input=json.dumps([[[str(a) for a in c] for c in cases],
                                                timeout, warm or []]),
                              capture_output=True, text=True,
                              timeout=timeout * len(cases) + 60)
        assert proc.returncode == 0, proc.stderr
        return [tuple(r) for r in json.loads(proc.stdout)]

    def start(self, *args: str, cwd: Path | None = None,
              ignore_sigint: bool = False) -> subprocess.Popen:
        """A background ``hgchan`` in its own session (a signal to its pid reaches it
        alone, as ``kill PID`` does; the workers get none), Ctrl-C at its default or
        ignored (as a job started with ``nohup`` has it)."""
        return subprocess.Popen(self.command(*args), env=ENV, cwd=cwd,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                errors="replace", start_new_session=True,
                                preexec_fn=_ignore_sigint if ignore_sigint else _default_sigint)


def _default_sigint() -> None:
    """In the child: Ctrl-C back to its default, even where the test run itself ignores
    it (pytest started in the background: a process there inherits SIGINT ignored, and
    hgchan rightly keeps ignoring it)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _ignore_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)


@pytest.fixture
def hgchan() -> Hgchan:
    return Hgchan()


def cell_count(db: Path) -> int:
    """Committed cells in a results file (0 while it has none or is being created)."""
    if not db.exists():
        return 0
    try:
        with sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=5) as conn:
            return int(conn.execute("SELECT COUNT(*) FROM cells").fetchone()[0])
    except sqlite3.OperationalError:
        return 0


def wait_for_cells(proc: subprocess.Popen, db: Path, n: int, timeout: float = 90) -> int:
    """Wait until ``db`` holds ``n`` cells while ``proc`` runs; the count reached."""
    deadline = time.monotonic() + timeout
    count = 0
    while time.monotonic() < deadline and proc.poll() is None:
        count = cell_count(db)
        if count >= n:
            return count
        time.sleep(0.05)
    out, err = proc.communicate(timeout=30) if proc.poll() is not None else ("", "")
    pytest.fail(f"{n} cells were not reached (got {count}; exit {proc.poll()}): {err}")


def integrity(db: Path) -> str:
    with sqlite3.connect(db) as conn:
        return conn.execute("PRAGMA integrity_check").fetchone()[0]


def cpu_seconds(pid: int) -> float | None:
    """CPU time (user + system) ``pid`` has used, from /proc (None where there is none)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rpartition(")")[2].split()
    except OSError:
        return None
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def wait_cpu(proc: subprocess.Popen, seconds: float, timeout: float = 120) -> None:
    """Wait until ``proc`` has used ``seconds`` of CPU (a load-independent point in its
    run: on a busy machine wall time says little), or ``seconds`` of wall time without
    /proc."""
    deadline = time.monotonic() + timeout
    start = time.monotonic()
    while proc.poll() is None and time.monotonic() < deadline:
        used = cpu_seconds(proc.pid)
        if used is None and time.monotonic() - start >= seconds:
            return
        if used is not None and used >= seconds:
            return
        time.sleep(0.02)


def children(pid: int) -> list[int]:
    """Child pids of ``pid``: from /proc on Linux, else ``pgrep -P``."""
    found: list[int] = []
    for path in Path(f"/proc/{pid}/task").glob("*/children"):
        try:
            found += [int(p) for p in path.read_text().split()]
        except OSError:
            pass
    if found or Path("/proc").is_dir():
        return found
    out = subprocess.run(["pgrep", "-P", str(pid)], capture_output=True, text=True)
    return [int(p) for p in out.stdout.split()]


def alive(pid: int) -> bool:
    """Whether ``pid`` runs (a zombie counts as gone)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rpartition(")")[2].split()[0]
        return state != "Z"
    except (OSError, IndexError):
        return True


def kill_all(pids: list[int]) -> None:
    """Clean-up of a failed test: the given processes (started by the test) are killed."""
    for pid in pids:
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass


# the tests reach the helpers through the fixture (conftest is not importable by name
# under --import-mode=importlib)
for _helper in (cell_count, wait_for_cells, wait_cpu, integrity, children, alive, kill_all):
    setattr(Hgchan, _helper.__name__, staticmethod(_helper))
