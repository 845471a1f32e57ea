"""Peak resident memory of a fresh process, for the tests of the memory estimates
(tests/test_budget.py, tests/faults/test_bounds.py)."""

from __future__ import annotations

import os
import subprocess
import sys


def peak_after(code: str, *, timeout: float = 600) -> tuple[float, list[float]]:
    """Run ``code`` (Python source, this tree's ``src`` first on the path) in a fresh
    process; ``code`` prints numbers on its last line. Returns the process's peak resident
    bytes and those numbers."""
    from hgchan import budget

    code += ("\nimport resource\n"
             "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024)\n")
    src = os.path.dirname(os.path.dirname(budget.__file__))
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env={**os.environ, "PYTHONPATH": src}, timeout=timeout)
    assert done.returncode == 0, done.stderr
    *_, values, peak = done.stdout.strip().splitlines()
    return float(peak), [float(v) for v in values.split()]
