"""Exit codes through real ``hgchan`` subprocesses (not a mocked function in-process).

- SIGINT (Ctrl-C) inside an integration: exit 130 and one line "interrupted (SIGINT) at
  tau = ... of ...", for ``simulate`` (reduced model), ``send`` of a long message and
  ``send`` on the full model; SIGTERM: exit 143 (128 + 15);
- ``sweep`` with a failing cell: exit 3 (a numerical failure), the cell recorded;
- ``check-stability`` with a failing case: exit 3, never 1.

The failing cell and the failing case are injected in the subprocess itself (the
command line runs from ``python -c``, which patches one function and then calls the CLI's
``main``): no input that the scenes accept makes the integrator fail any more.
"""

from __future__ import annotations

import re
import signal
import sqlite3
import subprocess
import sys
import textwrap
import time

import pytest
from _faults import FAULTY_CELLS  # tests/helpers/_faults.py

#: long enough that none of these runs ends its integration before the signal: measured
#: with the kernel of 2026-12, simulate 1e6 tau integrates for ~2.7 s of CPU, the long
#: message for ~2 s, the full model's 45000 tau for minutes
LONG_TEXT = "HELLO WORLD " * 50
#: the CLI imports and loads its compiled kernels in about a second of CPU: a signal after
#: WAIT seconds of the child's CPU time (not wall time: the machine may be busy) arrives
#: inside the integration (or, on a first run, during numba's compilation, which the
#: interrupt handler also covers: the run stops at its first chunk). The full model first
#: imports py-pde and loads 32 compiled units (about 2 s of CPU on a slow machine; a signal
#: there says "at tau = 0", see the preparing test in tests/channel/test_contract.py), so
#: it waits longer.
WAIT = 1.6
RUNS = [
    pytest.param(["simulate", "--duration", "1000000"], 1000000, WAIT, id="simulate"),
    pytest.param(["send", LONG_TEXT], None, WAIT, id="send-long"),
    pytest.param(["send", "PRR", "--scene", "short-gap-full", "--set", "dtau=5000"], 45000,
                 4.0, id="send-full"),
]


def _interrupt(hgchan, args, sig, wait=WAIT):
    proc = hgchan.start(*args)
    try:
        hgchan.wait_cpu(proc, wait)
        assert proc.poll() is None, f"ended before the signal: {proc.communicate()}"
        proc.send_signal(sig)
        out, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    return proc.returncode, out, err


@pytest.mark.parametrize(("args", "duration", "wait"), RUNS)
def test_ctrl_c_inside_an_integration_exits_130(hgchan, args, duration, wait):
    # a signal that still came during the set-up ("preparing", at tau = 0: a slow machine)
    # is tried again later, so that the interrupted integration itself is what is tested
    for attempt in range(3):
        code, out, err = _interrupt(hgchan, args, signal.SIGINT, wait * 2 ** attempt)
        assert code == 130, err
        assert "Traceback" not in err and "SystemError" not in err
        last = err.strip().splitlines()[-1]
        if "preparing" not in last:
            break
    m = re.match(r"interrupted \(SIGINT\) at tau = ([0-9.e+]+) of ([0-9.e+]+)", last)
    assert m, err
    tau, total = float(m.group(1)), float(m.group(2))
    assert 0 < tau < total and "preparing" not in last
    if duration is not None:
        assert total == pytest.approx(duration)


def test_an_ignored_sigint_stays_ignored(hgchan):
    """A job started with SIGINT ignored (``nohup``, ``&`` in a script) runs to the end when
    it gets one, inside the integration or after it: the integrator takes over only the
    signals the process handles."""
    proc = hgchan.start("simulate", "--duration", "200000", ignore_sigint=True)
    try:
        hgchan.wait_cpu(proc, WAIT)
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, err
    assert "steady state" in out and "interrupted" not in err


@pytest.mark.parametrize("args", [["simulate", "--duration", "1000000"],
                                  ["send", LONG_TEXT]], ids=["simulate", "send-long"])
def test_sigterm_inside_an_integration_exits_143(hgchan, args):
    code, _, err = _interrupt(hgchan, args, signal.SIGTERM)
    assert code == 143, err
    assert re.match(r"interrupted \(SIGTERM\) at tau = ", err.strip().splitlines()[-1]), err


def _patched_cli(setup: str, *args: str) -> list[str]:
    """A real ``hgchan`` process whose ``setup`` code runs before the CLI's ``main``."""
    code = textwrap.dedent(setup) + "\nimport sys\nfrom hgchan.cli import main\n" \
        f"sys.argv = ['hgchan', *{list(args)!r}]\nmain()\n"
    return [sys.executable, "-c", code]


@pytest.mark.parametrize("workers", ["1", "2"])
def test_sweep_with_a_failed_cell_exits_3(hgchan, tmp_path, workers):
    # installed where the executors look run_cell up (in the worker processes too)
    install = "\nfrom hgchan.analysis.sweep import executors\nexecutors.run_cell = run_cell\n"
    (tmp_path / "faulty_cells.py").write_text(FAULTY_CELLS + install)
    db = tmp_path / "f.sqlite"
    setup = f"import sys\nsys.path.insert(0, {str(tmp_path)!r})\nimport faulty_cells\n"
    proc = subprocess.run(
        _patched_cli(setup, "sweep", "--grid", "Q=10,20", "--grid", "dtau=120",
                     "--symbols", "3", "--batch", "3", "-j", workers, "-o", str(db)),
        env=hgchan.env, cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 3, proc.stderr
    assert "Traceback" not in proc.stderr
    assert "injected failure" in proc.stderr
    with sqlite3.connect(db) as conn:
        assert conn.execute("SELECT COUNT(*) FROM cells").fetchone()[0] == 1
        (status,) = conn.execute("SELECT status FROM invocations").fetchone()
    assert status == "failed"


def test_check_stability_exits_3_on_a_failed_case_and_0_otherwise(hgchan, tmp_path):
    # Q = 0 with a step budget of 1: its 'steps' check must fail
    setup = """
        import dataclasses
        from hgchan.analysis.accuracy import hard_cases as h
        h.CASES = tuple(dataclasses.replace(c, max_steps=1) if c.name == "Q=0" else c
                        for c in h.CASES)
    """
    bad = subprocess.run(_patched_cli(setup, "check-stability", "--case", "Q=0"),
                         env=hgchan.env, cwd=tmp_path, capture_output=True, text=True,
                         timeout=300)
    assert bad.returncode == 3, bad.stdout + bad.stderr
    assert "FAIL" in bad.stdout and "Traceback" not in bad.stderr
    good = hgchan.run("check-stability", "--case", "Q=0", timeout=300, cwd=tmp_path)
    assert good.returncode == 0, good.stdout + good.stderr
    help_ = hgchan.run("check-stability", "--help", cwd=tmp_path)
    assert "Exit code 3" in " ".join(help_.stdout.split())
