"""The kernels' disk cache follows edits of the files a kernel calls into (``_cache``).

A two-module package in a temporary directory: ``a.f`` (cached) calls ``b.g``. After an
edit of ``b.py`` only, a fresh process must run the new ``g``. numba alone keys the cache on
``a.py`` and runs the stale code (the control test shows it, on the numba installed here).
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from hgchan.channel import _cache

A = """
from numba import njit
from pkgx import b
{stamp}

@njit(cache=True)
def f():
    return b.g()

{call}
"""
B = """
from numba import njit

@njit
def g():
    return {value}
"""


def _package(tmp_path: Path, stamped: bool) -> Path:
    pkg = tmp_path / "pkgx"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    stamp = "from hgchan.channel._cache import stamp_cached" if stamped else ""
    call = ("from pathlib import Path\nhere = Path(__file__).parent\n"
            "stamp_cached(globals(), [here / 'a.py', here / 'b.py'])") if stamped else ""
    (pkg / "a.py").write_text(textwrap.dedent(A).format(stamp=stamp, call=call))
    (pkg / "b.py").write_text(textwrap.dedent(B).format(value=1))
    return pkg


def _run(tmp_path: Path) -> int:
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"),
               PYTHONPATH=os.pathsep.join([str(tmp_path), *sys.path]))
    out = subprocess.run([sys.executable, "-c", "from pkgx import a; print(a.f())"],
                         capture_output=True, text=True, env=env, timeout=120)
    assert out.returncode == 0, out.stderr
    return int(out.stdout.split()[-1])


def test_an_edit_of_a_called_module_recompiles_the_caller(tmp_path):
    pkg = _package(tmp_path, stamped=True)
    assert _run(tmp_path) == 1
    assert _run(tmp_path) == 1  # from the cache
    (pkg / "b.py").write_text(textwrap.dedent(B).format(value=2))
    assert _run(tmp_path) == 2


def test_numba_alone_would_run_the_stale_code(tmp_path):
    """The control: without the stamp the edit goes unnoticed (the defect _cache fixes)."""
    pkg = _package(tmp_path, stamped=False)
    assert _run(tmp_path) == 1
    (pkg / "b.py").write_text(textwrap.dedent(B).format(value=2))
    if _run(tmp_path) == 2:
        pytest.skip("this numba tracks the callee's source itself")


def test_every_kernel_entry_point_carries_the_digest_of_all_kernel_sources():
    from hgchan.channel import _batch, _full_kernel, _linalg, _reduced_kernel, _rodas

    digest = _cache.sources_digest()
    for fn in (_reduced_kernel.advance, _full_kernel.advance, _batch.run_messages,
               _linalg.lu_factor, _rodas.reject_factor, _reduced_kernel.rhs_pure):
        assert fn._cache._cache_file._source_stamp[-1] == digest, fn
    names = {p.name for p in _cache.KERNEL_SOURCES}
    assert {"_rodas.py", "_linalg.py", "_borrow.py", "_reduced_kernel.py", "_batch.py",
            "kinetics.py"} <= names


def test_every_module_with_compiled_code_is_in_the_digest():
    """A new kernel module must join ``KERNEL_SOURCES`` (``_pde_model`` is Python around
    the full kernel: its one compiled helper calls nothing of another file)."""
    for path in Path(_cache.__file__).parent.glob("_*.py"):
        text = path.read_text()
        if ("@njit" in text or "@intrinsic" in text) and path.name != "_pde_model.py":
            assert path in _cache.KERNEL_SOURCES, path.name
