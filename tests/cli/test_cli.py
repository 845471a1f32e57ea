"""The ``hgchan`` app itself (hgchan.cli): its version, and a ``--help`` that imports none
of the heavy modules (one subprocess). Each command's tests are in tests/cli/test_<module>.py."""

from __future__ import annotations

import os
import subprocess
import sys

from typer.testing import CliRunner

from hgchan import __version__
from hgchan.cli import app

from _tree import SRC

runner = CliRunner()


def run(*args: str):
    return runner.invoke(app, list(args))


def test_version():
    result = run("--version")
    assert result.exit_code == 0
    assert result.stdout.strip() == f"hgchan {__version__}"


def test_help_is_light():
    code = ("import sys; sys.argv = ['hgchan', '--help']\n"
            "import hgchan.cli as c\n"
            "try:\n    c.run()\nexcept SystemExit:\n    pass\n"
            "print([m for m in ('numba', 'numpy', 'matplotlib', 'hgchan.link', "
            "'hgchan.channel') if m in sys.modules])")
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                         text=True, timeout=60, check=True)
    assert "Usage" in out.stdout
    assert out.stdout.strip().splitlines()[-1] == "[]"
