"""Signals sent to real ``hgchan sweep`` processes: SIGINT (Ctrl-C), SIGTERM and SIGKILL.

What must hold (issue 10, items 2, 3 and 6):

- SIGINT and SIGTERM stop a sweep with exit 128 + the signal number (130 for SIGINT, 143
  for SIGTERM) and one ``interrupted (SIGNAME) ...`` line; the cells committed before stay, the file passes
  ``PRAGMA integrity_check``, the invocation is recorded ``interrupted`` (not ``running``),
  and the same command resumes: it skips exactly the kept cells and computes the rest;
- after SIGKILL of a ``-j 2`` sweep's main process its workers are gone within a few
  seconds, and the next run on the file says in one line that the earlier one (its pid)
  died, and records it as ``died``.
"""

from __future__ import annotations

import json
import os
import signal
import sqlite3
import time

import pytest

GRID = ["--grid", "Q=logspace(-1,2,8)", "--grid", "dtau=120,150"]
CELLS = 16
SMALL = ["-n", "160", "--batch", "20", "--no-progress"]  # long enough to interrupt


def sweep_args(db, workers):
    return ["sweep", *GRID, *SMALL, "-j", str(workers), "--results", str(db)]


def invocations(db):
    with sqlite3.connect(db) as conn:
        conn.row_factory = sqlite3.Row
        return [dict(r) for r in conn.execute("SELECT * FROM invocations ORDER BY id")]


def resume_completes(hgchan, db, kept):
    """The same command, run again, skips the kept cells and computes the others."""
    rerun = hgchan.run(*sweep_args(db, 1), "--json")
    assert rerun.returncode == 0, rerun.stderr
    data = json.loads(rerun.stdout)
    assert (data["cells_skipped"], data["cells_computed"]) == (kept, CELLS - kept)
    assert len(data["cells"]) == CELLS == hgchan.cell_count(db)
    assert hgchan.integrity(db) == "ok"


# ~10 s each: two in the default run (each executor, each signal once), all four with -m slow
CASES = [pytest.param(signal.SIGINT, 1, id="SIGINT-j1", marks=pytest.mark.slow),
         pytest.param(signal.SIGTERM, 1, id="SIGTERM-j1"),
         pytest.param(signal.SIGINT, 2, id="SIGINT-j2"),
         pytest.param(signal.SIGTERM, 2, id="SIGTERM-j2", marks=pytest.mark.slow)]


@pytest.mark.parametrize(("sig", "workers"), CASES)
def test_interrupt_keeps_cells_and_resumes(hgchan, tmp_path, sig, workers):
    db = tmp_path / "s.sqlite"
    proc = hgchan.start(*sweep_args(db, workers))
    try:
        hgchan.wait_for_cells(proc, db, 2)
        pool = hgchan.children(proc.pid)
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 128 + sig, err   # 143 for SIGTERM, never reported as SIGINT
    assert signal.Signals(sig).name in err, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "interrupted" in lines[0], err
    deadline = time.monotonic() + 5
    while any(map(hgchan.alive, pool)) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not any(map(hgchan.alive, pool)), "workers outlived the sweep"
    assert hgchan.integrity(db) == "ok"
    kept = hgchan.cell_count(db)
    assert 2 <= kept < CELLS, "the sweep finished before the signal"
    (inv,) = invocations(db)
    assert inv["status"] == "interrupted" and inv["cells_computed"] == kept
    resume_completes(hgchan, db, kept)


def test_sigkill_of_a_pool_sweep_takes_its_workers_and_is_reported(hgchan, tmp_path):
    db = tmp_path / "k.sqlite"
    proc = hgchan.start(*sweep_args(db, 2))
    pool: list[int] = []
    try:
        hgchan.wait_for_cells(proc, db, 1)
        pool = hgchan.children(proc.pid)
        assert len(pool) >= 2, "no worker processes found"
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(10)
        deadline = time.monotonic() + 5
        while any(map(hgchan.alive, pool)) and time.monotonic() < deadline:
            time.sleep(0.1)
        left = [p for p in pool if hgchan.alive(p)]
        assert not left, f"workers {left} still run 5 s after the main process was killed"
    finally:
        hgchan.kill_all([proc.pid, *pool])
    assert hgchan.integrity(db) == "ok"
    (inv,) = invocations(db)
    assert inv["status"] == "running" and inv["pid"] == proc.pid   # nobody could end it
    kept = hgchan.cell_count(db)
    rerun = hgchan.run(*sweep_args(db, 1), "--json")
    assert rerun.returncode == 0, rerun.stderr
    notes = [line for line in rerun.stderr.splitlines() if "died" in line]
    assert len(notes) == 1 and f"pid {proc.pid}" in notes[0], rerun.stderr
    first, second = invocations(db)
    assert first["status"] == "died" and second["status"] == "finished"
    data = json.loads(rerun.stdout)
    assert (data["cells_skipped"], data["cells_computed"]) == (kept, CELLS - kept)
    again = hgchan.run(*sweep_args(db, 1), "--json")       # said once, not every run
    assert again.returncode == 0 and "died" not in again.stderr, again.stderr


# ----------------------------------------------------------------- every signal, any moment
# (issue 21 item 4) ``send`` of a message that takes a few CPU seconds, stopped at points of
# its CPU time: during the imports (0.15 s), while the inputs load and kernels load (0.6 s),
# inside the integration (1.2 s); each signal its own code and name, one line, no traceback
MOMENTS = [0.15, 0.6, 1.2]
SEND = ["send", "SOFT MATTER IS FUN TO SIMULATE", "--set", "dtau=250"]


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM, signal.SIGHUP],
                         ids=["SIGINT", "SIGTERM", "SIGHUP"])
@pytest.mark.parametrize("cpu", MOMENTS)
def test_every_stop_signal_at_any_moment_has_its_code_and_one_line(hgchan, sig, cpu):
    proc = hgchan.start(*SEND)
    try:
        hgchan.wait_cpu(proc, cpu)
        if proc.poll() is not None:
            pytest.skip("the run ended before the signal")
        proc.send_signal(sig)
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 128 + sig, (proc.returncode, err)
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1, err
    assert lines[0].startswith(f"interrupted ({signal.Signals(sig).name})"), err
    assert "Traceback" not in err
    # how far it got: the simulated time, or the stage it was in, and the time taken
    assert ("at tau = " in lines[0]) or ("while starting" in lines[0]) or (
        "before its first result" in lines[0]), lines[0]


def test_a_second_ctrl_c_while_stopping_keeps_the_code_and_the_line(hgchan):
    proc = hgchan.start(*SEND)
    try:
        hgchan.wait_cpu(proc, 1.2)
        proc.send_signal(signal.SIGINT)
        time.sleep(0.01)
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    if proc.returncode == 0:
        pytest.skip("the run ended before the signals")
    assert proc.returncode == 130, err
    assert "Traceback" not in err and err.count("interrupted") == 1, err


def test_a_signal_after_the_output_was_written_still_has_its_code(hgchan):
    """The moment after a command has finished (its output written) and before the process
    ends: the entry point's last step, driven directly (a signal cannot be timed to land
    there from outside)."""
    import subprocess
    import sys

    code = ("from hgchan import _start, signals; signals.install(); print('output'); "
            "signals.received(15); _start._finish(0)")
    done = subprocess.run([sys.executable, "-c", code], env=hgchan.env, capture_output=True,
                          text=True, timeout=60)
    assert done.returncode == 143 and done.stdout == "output\n", done
    assert "after the command finished" in done.stderr and "SIGTERM" in done.stderr


# ----------------------------------------------------------------- Ctrl-C in the first ms
# (issue 21) SIGINT at increasing delays after the spawn, 0 to 300 ms: the interrupt must
# never land uncaught in hgchan's own code (before hgchan._early, a Ctrl-C during the
# package import was a KeyboardInterrupt traceback through hgchan/__init__.py or
# hgchan/signals.py, rc -2). What comes before hgchan's first line is the interpreter's and
# is only classified: killed before Python runs (rc -2, nothing printed: a shell shows 130)
# or a traceback in Python's own start (site, runpy, the console script's ``import re``).
EARLY_STEP, EARLY_CLEAN, EARLY_UNTIL = 0.005, 12, 3.0


def _first_moments(hgchan, command):
    from tests.faults.conftest import ENV, SRC, _default_sigint
    import subprocess

    ours = str(SRC / "hgchan")
    outcomes = []
    delay = 0.0
    # 5 ms steps until 12 runs reached hgchan's own handling (how long the interpreter's
    # start takes depends on the machine's load: 20 ms idle, 250 ms seen on 2 busy cores)
    while sum(o[1] == "clean" for o in outcomes) < EARLY_CLEAN and delay < EARLY_UNTIL:
        delay += EARLY_STEP
        proc = subprocess.Popen(command, env=ENV, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True, errors="replace",
                                preexec_fn=_default_sigint)
        time.sleep(delay)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=120)
        lines = [line for line in err.splitlines() if line.strip()]
        frames = [line for line in lines if line.lstrip().startswith("File ")]
        if proc.returncode == 130 and len(lines) == 1 and "Traceback" not in err:
            kind = "clean"
        elif proc.returncode == -signal.SIGINT and not lines:
            kind = "before python"
        elif (proc.returncode in (1, -signal.SIGINT)
              and ("KeyboardInterrupt" in err or "Fatal Python error" in err)
              and not any(ours in f for f in frames)
              and not any(line.startswith("interrupted") for line in lines)):
            # Python's own start: a traceback in site, runpy or the launcher's import re,
            # site's bare "KeyboardInterrupt" (rc 1), or "Fatal Python error:
            # init_sys_streams" when the signal lands in the interpreter's io set-up
            kind = "python's start"
        else:  # uncaught in hgchan's code, hgchan's line but not alone, or not stopped
            kind = "hgchan"
        outcomes.append((delay, kind, proc.returncode, err))
    return outcomes


@pytest.mark.slow
@pytest.mark.parametrize("launcher", ["-m hgchan", "console script"])
def test_a_ctrl_c_in_the_first_moments_never_lands_in_hgchans_code(hgchan, launcher):
    import shutil
    import sys

    if launcher == "-m hgchan":
        command = hgchan.command("send", "PRR")
    else:
        script = os.path.join(os.path.dirname(sys.executable), "hgchan")
        if not shutil.which(script):
            pytest.skip("no hgchan console script next to this interpreter")
        command = [script, "send", "PRR"]
    outcomes = _first_moments(hgchan, command)
    wrong = [o for o in outcomes if o[1] == "hgchan"]
    assert not wrong, wrong[:3]
    clean = [o for o in outcomes if o[1] == "clean"]
    assert len(clean) >= EARLY_CLEAN, [o[:3] for o in outcomes]  # it reached hgchan's start
    for _, _, _, err in clean:
        assert err.startswith("interrupted (SIGINT)"), err


def test_a_library_import_keeps_its_own_handlers():
    """hgchan._early.adopt in a process that is not the command (a notebook, pytest):
    the handler the package's first lines set is undone and a signal noted meanwhile is
    delivered again to the handler that was there before."""
    from hgchan import _early

    seen = []
    old = signal.signal(signal.SIGINT, lambda signum, frame: seen.append(signum))
    try:
        before = {signal.SIGINT: signal.getsignal(signal.SIGINT)}
        signal.signal(signal.SIGINT, lambda signum, frame: None)  # the package's noting
        kept = _early.adopt(before, [signal.SIGINT],
                            argv=["python", "-m", "pytest", "tests/hgchan"])
        for _ in range(100):  # the handler runs at the next bytecode boundary
            if seen:
                break
            time.sleep(0.01)
        assert not kept
        assert signal.getsignal(signal.SIGINT) is before[signal.SIGINT]
        assert seen == [signal.SIGINT]
    finally:
        signal.signal(signal.SIGINT, old)
    assert _early.adopt({}, [], argv=["python", "-m", "hgchan", "send"])  # the command


BROKEN_IMPORT = """
import sys
def broken():  # what a Ctrl-C inside importlib's module lock leaves (Python 3.11)
    try:
        raise KeyboardInterrupt
    except KeyboardInterrupt:
        {}[140256458754944]
if sys.argv[1] == "main":  # in the CLI's imports, before any command
    import hgchan.cli
    hgchan.cli.run = broken
else:  # inside a command (its lazy imports)
    import hgchan.cli.common as common
    import typer
    @common.reported
    def send():
        broken()
    def run():
        try:
            send()
        except typer.Exit as done:
            raise SystemExit(done.exit_code)
    import hgchan.cli
    hgchan.cli.run = run
from hgchan._start import main
main()
"""


@pytest.mark.parametrize("where", ["main", "command"])
def test_an_import_broken_by_a_ctrl_c_is_the_ctrl_c(where):
    """A stop signal raised inside importlib's module lock made the import fail with a
    KeyError "during handling of" the interrupt (seen 1 in ~60 at 75 ms after spawn on
    this machine): rc 1 and a traceback. It is the interrupt: 130 and one line."""
    import subprocess
    import sys

    from tests.faults.conftest import ENV

    done = subprocess.run([sys.executable, "-c", BROKEN_IMPORT, where], env=ENV,
                          capture_output=True, text=True, timeout=120)
    lines = [line for line in done.stderr.splitlines() if line.strip()]
    assert done.returncode == 130, done.stderr
    assert len(lines) == 1 and lines[0].startswith("interrupted (SIGINT)"), done.stderr


@pytest.mark.slow  # ~15-20 s: two spawned workers import and compile before the first point
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_network_sweep_on_two_workers_stops_at_once_and_keeps_its_points(hgchan,
                                                                            tmp_path, sig):
    """``network sweep -j 2`` stopped by a signal exits within 2 s with its code, and its
    workers with it; the points stored stay. Before, the pool was shut down waiting for
    the points in flight: 5-6 s from the signal to the exit here (6-12 s in review), with
    -j 1 0.1 s (measured on this machine, load average ~12). The bound of 2 s is 7x the
    0.3 s measured now under that load, and a third of the old delay."""
    db = tmp_path / "net.sqlite"
    proc = hgchan.start("network", "sweep", "-o", str(db), "--grid", "Q=40,10,1,0.1",
                        "-n", "60", "--batch", "30", "-j", "2")
    try:
        hgchan.wait_for_cells(proc, db, 1, timeout=120)
        pool = hgchan.children(proc.pid)
        assert len(pool) >= 2, "no worker processes found"
        sent = time.monotonic()
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=60)
        took = time.monotonic() - sent
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 128 + sig, err
    assert took < 2.0, f"{took:.1f} s from the signal to the exit"
    deadline = time.monotonic() + 5     # as above: the kernel reaps them, not the sweep
    while any(map(hgchan.alive, pool)) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not any(map(hgchan.alive, pool)), "workers outlived the sweep"
    assert hgchan.integrity(db) == "ok"
    kept = hgchan.cell_count(db)
    assert kept >= 1 and kept % 2 == 0   # whole points: chain-3 stores g2 and rx of each
    (inv,) = invocations(db)
    assert inv["status"] == "interrupted"
