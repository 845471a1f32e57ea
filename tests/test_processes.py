"""Helper processes that end with their parent (hgchan.processes), with real processes:
a grandchild whose parent is killed outright (SIGKILL) exits, one whose parent is gone
already exits at once, and a worker ignores Ctrl-C. Each test starts its own processes and
ends only those."""

import os
import signal
import subprocess
import sys
import time

from hgchan.processes import usable_cores

from _tree import SRC

ENV = {**os.environ, "PYTHONPATH": str(SRC)}


def python(code):
    """Run ``code`` in a fresh interpreter with this tree's hgchan."""
    return subprocess.run([sys.executable, "-c", code], env=ENV, capture_output=True,
                          text=True, timeout=60)


def alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    with open(f"/proc/{pid}/stat") as fh:          # a zombie is dead
        return fh.read().rpartition(")")[2].split()[0] != "Z"


def test_usable_cores_are_the_affinity_at_most():
    n = usable_cores()
    assert 1 <= n <= len(os.sched_getaffinity(0)) <= (os.cpu_count() or n)


def test_a_helper_exits_when_its_parent_is_killed():
    """The middle process starts the helper (which calls exit_with_parent on it), prints
    the helper's pid and waits; it is killed with SIGKILL, and the helper must be gone
    within a few poll periods (Linux: at once, by PR_SET_PDEATHSIG)."""
    helper = ("import os, time\nfrom hgchan.processes import exit_with_parent\n"
              "exit_with_parent(os.getppid())\ntime.sleep(60)\n")
    middle = ("import subprocess, sys, time\n"
              f"p = subprocess.Popen([sys.executable, '-c', {helper!r}])\n"
              "print(p.pid, flush=True)\ntime.sleep(60)\n")
    mid = subprocess.Popen([sys.executable, "-c", middle], env=ENV, stdout=subprocess.PIPE,
                           text=True)
    try:
        pid = int(mid.stdout.readline())
        time.sleep(1.0)                               # the helper is past its set-up
        assert alive(pid)
        mid.kill()
        mid.wait(timeout=10)
        deadline = time.monotonic() + 10.0
        while alive(pid) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not alive(pid)
    finally:
        if mid.poll() is None:
            mid.kill()


def test_a_helper_whose_parent_is_already_gone_exits_at_once():
    """exit_with_parent(p) with p not the parent any more: exit code 1 before anything."""
    code = ("import os\nfrom hgchan.processes import exit_with_parent\n"
            "exit_with_parent(os.getppid() + 100000)\nprint('still here')\n")
    out = python(code)
    assert out.returncode == 1 and "still here" not in out.stdout


def test_a_worker_ignores_ctrl_c():
    code = ("import os, signal, time\nfrom hgchan.processes import worker_init\n"
            "worker_init(os.getppid())\nos.kill(os.getpid(), signal.SIGINT)\n"
            "time.sleep(0.2)\nprint('survived', signal.getsignal(signal.SIGINT) is "
            "signal.SIG_IGN)\n")
    out = python(code)
    assert out.returncode == 0 and out.stdout.split() == ["survived", "True"]
    assert signal.getsignal(signal.SIGINT) is not signal.SIG_IGN     # this process: as it was


def test_usable_cores_reads_a_cgroup_quota(monkeypatch, tmp_path):
    import builtins

    real_open = builtins.open
    quota = tmp_path / "cpu.max"

    def fake_open(path, *args, **kwargs):
        if path == "/sys/fs/cgroup/cpu.max":
            return real_open(quota, *args, **kwargs)
        return real_open(path, *args, **kwargs)

    monkeypatch.setattr(builtins, "open", fake_open)
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {0, 1, 2, 3})
    quota.write_text("max 100000\n")
    assert usable_cores() == 4
    quota.write_text("150000 100000\n")  # docker --cpus=1.5: no whole second core
    assert usable_cores() == 1
    quota.write_text("200000 100000\n")
    assert usable_cores() == 2
