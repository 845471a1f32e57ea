"""Where the ``hgchan`` under test lives, for the tests that start ``hgchan`` subprocesses.

``SRC`` is the folder that holds the imported package: ``src/`` in a checkout or an
editable install, ``site-packages`` under a plain ``pip install .`` (as in CI). A subprocess
started with it first on ``PYTHONPATH`` runs the same code as the test process, and shares
its numba cache (``__pycache__`` next to the kernel sources): with ``src/`` there instead, a
plain install compiled every kernel twice, once per copy (docs/testing.md, "The default run
on both cores").
"""

from __future__ import annotations

import os
from pathlib import Path

import hgchan

SRC = Path(hgchan.__file__).resolve().parents[1]


def env(**extra: str) -> dict[str, str]:
    """``os.environ`` with :data:`SRC` first on ``PYTHONPATH``, and ``extra``."""
    path = os.pathsep.join(p for p in (str(SRC), os.environ.get("PYTHONPATH")) if p)
    return {**os.environ, "PYTHONPATH": path, **extra}
