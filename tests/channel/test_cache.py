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
    """The control: without the stamp the edit goes unnoticed (the defect _cache fixes).
    It shows that the test above exercises the defect: with the numba this project runs
    on, the same edit without the stamp runs the old code. Should a numba release track
    a callee's source itself, this fails: the stamp may then be unneeded, and the test
    above would no longer show that it does anything."""
    pkg = _package(tmp_path, stamped=False)
    assert _run(tmp_path) == 1
    (pkg / "b.py").write_text(textwrap.dedent(B).format(value=2))
    assert _run(tmp_path) == 1, "numba now recompiles an edited callee itself"


def test_every_kernel_entry_point_carries_the_digest_of_all_kernel_sources():
    from hgchan.channel import _full_kernel, _linalg, _reduced_kernel, _rodas
    from hgchan.fastlink import _batch  # outside the package, the core called from it

    digest = _cache.sources_digest()
    for fn in (_reduced_kernel.advance, _full_kernel.advance, _batch.run_messages,
               _batch._tally, _linalg.lu_factor, _rodas.reject_factor,
               _reduced_kernel.rhs_pure):
        assert fn._cache._cache_file._source_stamp[-1] == digest, fn
    names = {p.name for p in _cache.KERNEL_SOURCES}
    assert {"_rodas.py", "_linalg.py", "_borrow.py", "_reduced_kernel.py",
            "kinetics.py"} <= names


def _compiled(path: Path) -> bool:
    text = path.read_text()
    return "@njit" in text or "@intrinsic" in text


def test_every_module_with_compiled_code_is_in_the_digest():
    """A new kernel module of the channel must join ``KERNEL_SOURCES`` (``_pde_model`` is
    Python around the full kernel: its one compiled helper calls nothing of another file);
    a compiled module elsewhere in hgchan that calls the channel's core (through
    :mod:`hgchan.channel.kernels`) must stamp its dispatchers with the digest."""
    here = Path(_cache.__file__).parent
    for path in here.glob("_*.py"):
        if _compiled(path) and path.name != "_pde_model.py":
            assert path in _cache.KERNEL_SOURCES, path.name
    outside = [p for p in here.parent.rglob("*.py") if here not in p.parents and _compiled(p)]
    assert outside, "expected compiled modules outside the channel (hgchan.fastlink)"
    for path in outside:
        text = path.read_text()
        if "hgchan.channel.kernels" in text:
            assert "stamp_cached(globals())" in text, path


# a cached function whose source changes, and a process killed between the two file writes
# of the new cache entry (numba writes an index and a data file per entry)
ONE = """
from numba import njit

@njit(cache=True)
def f():
    return {value}
"""
KILLED_IN_THE_GAP = """
import os
{fix}
from numba.core import caching
writes = []

def wrapped(name):
    original = getattr(caching.IndexDataCacheFile, name)

    def write(self, *args):
        writes.append(name)
        if len(writes) == 2:  # the second file of the entry: the process dies first
            os._exit(0)
        return original(self, *args)
    setattr(caching.IndexDataCacheFile, name, write)

wrapped("_save_index")
wrapped("_save_data")
from pkgy import one
one.f()
"""


def _edited_cache(tmp_path: Path, fixed: bool) -> int:
    """f's cache entry written for ``return 1``; the source edited to ``return 2``; a
    process compiles the new f and dies between its two writes; what a fresh process
    then gets from f."""
    pkg = tmp_path / "pkgy"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "one.py").write_text(textwrap.dedent(ONE).format(value=1))
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"),
               PYTHONPATH=os.pathsep.join([str(tmp_path), *sys.path]))

    def python(code: str) -> subprocess.CompletedProcess:
        return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                              env=env, timeout=120)

    assert python("from pkgy import one; print(one.f())").stdout.split() == ["1"]
    path = pkg / "one.py"
    path.write_text(textwrap.dedent(ONE).format(value=2))
    stat = path.stat()
    os.utime(path, (stat.st_atime, stat.st_mtime + 10))  # a stamp numba sees as changed
    fix = "import hgchan.channel._cache" if fixed else ""
    killed = python(KILLED_IN_THE_GAP.format(fix=fix))
    assert killed.returncode == 0, killed.stderr
    out = python("from pkgy import one; print(one.f())")
    assert out.returncode == 0, out.stderr
    return int(out.stdout.split()[-1])


def test_a_process_killed_while_caching_leaves_no_stale_code(tmp_path):
    assert _edited_cache(tmp_path, fixed=True) == 2


def test_numba_alone_would_link_the_old_code_after_such_a_kill(tmp_path):
    """The control: with numba's order (index, then data) the new index names the old
    data file (the defect ``order_cache_writes`` fixes), so a fresh process runs the old
    ``return 1``. It shows the test above exercises the defect; should a numba release
    write the data first, this fails: ``order_cache_writes`` may then be unneeded."""
    assert _edited_cache(tmp_path, fixed=False) == 1, (
        "numba now writes a cache entry's data before its index")


def test_numba_still_has_the_methods_the_data_first_save_uses():
    assert _cache.order_cache_writes()


# the unlinked kernels (hgchan.channel._jit.unlinked) from the disk cache in a fresh process
KERNEL_RUN = """
import sys
from numba.core import event
compiled = []
class Seen(event.Listener):
    def on_start(self, e): compiled.append(e.data["dispatcher"].py_func.__qualname__)
    def on_end(self, e): pass
event.register("numba:compile", Seen())
import numpy as np
from hgchan.network import network_from_dict
from hgchan.scenes import load_scene
from hgchan.transmitter import transmit
if sys.argv[1] == "network":
    from hgchan.channel import channel_for
    gels = [{"name": f"g{i}", "role": r, "position": 26.0 * i}
            for i, r in enumerate(["sender", "passive", "receiver"])]
    net = network_from_dict({"A": 1.0, "B": 15.0, "Y_star": 5.0, "Phi_inf": 1.5,
                             "ell": 25.0, "Q": 40.0, "topology": "row", "gels": gels})
    sched = transmit([0, 2, 1], [0.0, 0.2, 0.4], 250.0)
    trace = channel_for(net, kernel="network").transmit({0: sched})
else:
    from hgchan.channel.full_row import FullRowChannel
    data = load_scene("short-gap-full").model_dump()
    data.update(name="row", topology="row", gels=[
        {"name": n, "role": r, "position": x}
        for n, r, x in [("tx", "sender", 0.0), ("g2", "passive", 3.0), ("rx", "receiver", 6.0)]])
    sched = transmit(np.array([1, 0]), np.array([0.0, 0.2]), 60.0)
    trace = FullRowChannel(network_from_dict(data), cells=8).transmit({0: sched})
print(len(compiled), trace.stats["steps"])
print(repr(trace.events.t.tolist()))
print(repr(trace.width[-1].tolist()), repr(trace.Y[-1].tolist()), repr(trace.t[-1]))
"""


@pytest.mark.slow
@pytest.mark.parametrize("kernel", ["network", "full-row"])
def test_a_fresh_process_runs_the_unlinked_kernels_from_the_cache(tmp_path, kernel):
    """The network and full row kernels call their heavy functions by symbol (``_jit``):
    a process with an empty cache compiles them (a short run of three gels) and a fresh
    process loads every one of them from the cache (it compiles nothing) and computes
    the same run to the last bit: the same steps, event times and final state as the
    first process."""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"), HGCHAN_COMPILE_AHEAD="0")

    def run() -> list[str]:
        out = subprocess.run([sys.executable, "-c", KERNEL_RUN, kernel], capture_output=True,
                             text=True, env=env, timeout=900)
        assert out.returncode == 0, (out.returncode, out.stderr[-800:])
        return out.stdout.split("\n")

    cold, warm = run(), run()
    assert int(cold[0].split()[0]) > 10  # the kernel and its callees, compiled
    assert int(warm[0].split()[0]) == 0, "the warm process compiled something"
    assert warm[0].split()[1] == cold[0].split()[1] and int(cold[0].split()[1]) > 50
    assert warm[1:] == cold[1:]
