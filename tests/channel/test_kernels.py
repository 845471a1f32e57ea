"""The channel's compiled core as other compiled code sees it (hgchan.channel.kernels):
what it exports, that importing it compiles nothing, and that the cache stamp covers every
kernel source (the staleness itself is tested on a toy package in test_cache.py)."""

import ast
import os
import subprocess
import sys
from pathlib import Path

from hgchan.channel import kernels

from _tree import SRC

#: the channel package that is imported (site-packages under a plain install, as in CI):
#: KERNEL_SOURCES names its files
CHANNEL = Path(kernels.__file__).resolve().parent


def test_it_exports_the_core_the_reduced_kernel_and_the_stamp():
    assert set(kernels.__all__) == {"KERNEL_SOURCES", "core", "reduced_kernel",
                                    "stamp_cached"}
    core = kernels.core
    assert len({core.DONE, core.MORE, core.FAILED}) == 3              # distinct results
    assert [core.EV_RESWELL, core.EV_DESWELL, core.EV_SLIDE_IN, core.EV_SLIDE_OUT,
            core.EV_STRAIN] == [0, 1, 2, 3, 4]                    # channel.base.EVENT_KINDS
    for name in ("advance", "advance_noisy", "workspace"):
        assert callable(getattr(kernels.reduced_kernel, name))


def imported_kernels(path):
    """The private modules of hgchan.channel that ``path`` imports, as file paths."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module == "hgchan.channel":
            found |= {a.name for a in node.names if a.name.startswith("_")}
        elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith(
                "hgchan.channel._"):
            found.add(node.module.rpartition(".")[2])
    return {(CHANNEL / f"{name}.py").resolve() for name in found}


def test_the_stamp_covers_what_cached_kernels_call_into():
    """A module with disk-cached compiled code (``cache=True``) must be recompiled when a
    kernel module it calls into changes: each compiled private module it imports is in
    KERNEL_SOURCES, and so is physics/kinetics.py (the rate laws the kernels jit)."""
    sources = {p.resolve() for p in kernels.KERNEL_SOURCES}
    assert all(p.is_file() for p in sources)
    cached = [p for p in CHANNEL.glob("*.py") if "cache=True" in p.read_text()]
    assert len(cached) >= 3
    for path in cached:
        callees = {c for c in imported_kernels(path) if "njit" in c.read_text()}
        assert callees <= sources, (path.name, sorted(c.name for c in callees - sources))
    assert (CHANNEL.parent / "physics" / "kinetics.py").resolve() in sources


def test_importing_it_compiles_nothing():
    """In a fresh process: after the import no dispatcher of the reduced kernel holds a
    compiled signature (numba compiles, or loads from its cache, on the first call)."""
    code = ("import numba\nfrom hgchan.channel import kernels\n"
            "k = kernels.reduced_kernel\n"
            "kind = numba.core.registry.CPUDispatcher\n"
            "d = [v for v in vars(k).values() if isinstance(v, kind)]\n"
            "print(len(d), sum(len(x.signatures) for x in d))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120, env={**os.environ, "PYTHONPATH": str(SRC)})
    assert out.returncode == 0, out.stderr
    dispatchers, compiled = map(int, out.stdout.split())
    assert dispatchers > 0 and compiled == 0
