"""hgchan.channel._jit: functions compiled without numba's CPython and C wrappers."""

from __future__ import annotations

import re

import numpy as np
import pytest
from numba import njit

from hgchan.channel import _jit
from hgchan.channel._jit import InternalDispatcher, internal

#: the tests of calls that are not linked run where the numba release is one it was
#: tested against (_jit.TESTED_NUMBA); elsewhere unlinked() is internal() (tested below)
needs_unlinking = pytest.mark.skipif(not _jit.UNLINKING,
                                     reason="numba release outside _jit.TESTED_NUMBA")


def _defined(dispatcher, sig) -> list[str]:
    return re.findall(r"^define [^@]*@\"?([^\"(]+)", dispatcher.inspect_llvm(sig), re.M)


def test_an_internal_function_has_no_wrappers_and_answers_python_through_a_twin():
    @internal(cache=False)
    def twice(a, i):
        return 2.0 * a[i]

    @njit(cache=False)
    def caller(a):
        return twice(a, 1) + 1.0

    a = np.array([1.0, 3.0])
    assert caller(a) == 7.0
    (sig,) = twice.overloads  # compiled once, for the compiled caller, without wrappers
    names = _defined(twice, sig)
    assert names and not any(n.startswith(("_ZN7cpython", "cfunc.")) for n in names), names
    assert any(n.startswith("_ZN7cpython") for n in _defined(caller, caller.signatures[0]))
    assert twice(a, 0) == 2.0  # from Python: the twin, with its wrapper
    assert twice.__dict__["_python_twin"].py_func is twice.py_func


def test_the_network_kernel_compiles_its_model_and_the_core_without_wrappers():
    from hgchan.channel import _network_kernel as k

    g = k.advance.py_func.__globals__
    for fn in (k.rhs, k.jacobian, k.factor, k.solve, k.event, k.switch, k.begin_segment,
               k.kick, k.record, k.step, g["model_locate"], g["hermite_root"]):
        assert isinstance(fn, InternalDispatcher), fn
    for entry in (k.advance, k.advance_noisy):  # called from Python: a CPython wrapper
        assert not isinstance(entry, InternalDispatcher)
        assert entry.targetoptions.get("no_cfunc_wrapper") is True
        assert not entry.targetoptions.get("no_cpython_wrapper", False)


def test_a_plain_njit_of_an_internal_function_never_loads_its_cache_entry(tmp_path):
    """numba keys a cache entry on the function, not on its wrappers. Process A compiles
    the core's ``hermite_root`` through ``internal`` into a fresh cache; process B compiles
    the same Python function with plain ``njit(cache=True)``, stamped with the kernel
    digest as the kernels are, and calls it from Python. Without the "no-wrappers" mark in
    the stamp B loads A's entry and dies on its null Python entry point (rc -11, found by
    review); with it B recompiles and returns the root of the Hermite cubic through
    (0, -1) and (1, 1) with slopes 2 and 2 (the line 2θ - 1: root 1/2, slope 2; the
    function's own doctest), found to 1e-9."""
    import os
    import subprocess
    import sys

    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    a = ("from numba import float64\nfrom hgchan.channel import _rodas as core\n"
         "core.hermite_root.compile((float64,) * 4)\nprint('compiled')")
    b = ("from numba import njit\nfrom hgchan.channel import _rodas as core\n"
         "from hgchan.channel._cache import stamp\n"
         "d = njit(cache=True)(core.hermite_root.py_func)\nstamp(d)\n"
         "print(*d(-1.0, 1.0, 2.0, 2.0))")
    for code in (a, b):
        out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                             text=True, timeout=300)
        assert out.returncode == 0, (out.returncode, out.stderr[-500:])
    theta, slope = (float(x) for x in out.stdout.split()[-2:])
    assert abs(theta - 0.5) < 1e-8 and abs(slope - 2.0) < 1e-8, out.stdout


def test_under_an_untested_numba_unlinked_calls_are_linked(monkeypatch):
    """A numba release outside TESTED_NUMBA: unlinked() gives a plain internal function
    (numba's own linking), whose caller holds the callee's code and computes the same."""
    monkeypatch.setattr(_jit, "UNLINKING", False)
    inner = _jit.unlinked(lambda x: 2.0 * x + 1.0, cache=False)
    assert type(inner) is InternalDispatcher

    @njit(cache=False)
    def outer(x):
        return inner(x) * 3.0

    assert outer(2.0) == 15.0  # (2 * 2 + 1) * 3
    sig = outer.signatures[0]
    assert len(_defined(outer, sig)) > 1  # the callee linked in, as numba does


def test_unlinked_refuses_inlining():
    from hgchan.channel._jit import unlinked

    with pytest.raises(ValueError, match="never inlined"):
        unlinked(lambda x: x, inline="always", cache=False)


# a package whose cached caller calls an unlinked callee of another module
TOP = """
from numba import njit
import numpy as np
from pkgu.callee import inner
from hgchan.channel._jit import unlinked

@unlinked(cache={cache})
def middle(a):
    s = 0.0
    for i in range(a.size):
        s += inner(a, i)
    return s

@njit(cache={cache})
def top(a):
    return middle(a) + inner(a, np.int64(0))
"""
CALLEE = """
from hgchan.channel._jit import unlinked

@unlinked(cache={cache})
def inner(a, i):
    return {k} * a[i] + 1.0
"""
RUN = """
import numpy as np
from numba import njit
for k in range({shift}):  # other compiles first: the callee gets another symbol
    njit(lambda x, k=k: x + k)(1.0)
from numba.core import event
compiled = []
class Seen(event.Listener):
    def on_start(self, e): compiled.append(e.data["dispatcher"].py_func.__name__)
    def on_end(self, e): pass
event.register("numba:compile", Seen())
from pkgu import top
from hgchan.channel import _jit
value = top.top(np.array([0.5, 1.0, 4.0]))
(cres,) = top.top.overloads.values()
loaders = [f for f in cres.library._reload_init if isinstance(f, _jit.LoadCallee)]
renamed = sum(_jit._UNLINKED[f.key].overloads[f.args].fndesc.mangled_name != f.symbol
              for f in loaders)
print(repr(value), ",".join(sorted(compiled)) or "-", len(loaders), renamed)
"""


def _pkgu(tmp_path, k, cache=True):
    pkg = tmp_path / "pkgu"
    pkg.mkdir(exist_ok=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "top.py").write_text(TOP.format(cache=cache))
    (pkg / "callee.py").write_text(CALLEE.format(k=k, cache=cache))


EXPECT = sum(2.0 * x + 1.0 for x in (0.5, 1.0, 4.0)) + 2.0 * 0.5 + 1.0  # in Python: 15


@needs_unlinking
def test_an_unlinked_callee_is_called_by_its_symbol_and_not_linked_in(tmp_path, monkeypatch):
    """``unlinked`` (the package above, not cached, in this process): the caller's code
    declares the callees and defines none of their code, so each callee's machine code
    is made once, in its own library; the number is the sum in Python (EXPECT)."""
    import sys

    from hgchan.channel._jit import UnlinkedLibrary

    _pkgu(tmp_path, 2.0, cache=False)
    monkeypatch.syspath_prepend(str(tmp_path))
    for name in ("pkgu", "pkgu.top", "pkgu.callee"):
        monkeypatch.delitem(sys.modules, name, raising=False)
    from pkgu import top as m

    top, middle, inner = m.top, m.middle, m.inner
    assert top(np.array([0.5, 1.0, 4.0])) == EXPECT
    declared = re.findall(r"^declare [^@]*@\"?([^\"(]+)", top.inspect_llvm(top.signatures[0]),
                          re.M)
    mid_sym = middle.overloads[middle.signatures[0]].fndesc.mangled_name
    inner_sym = inner.overloads[inner.signatures[0]].fndesc.mangled_name
    assert {mid_sym, inner_sym} <= set(declared)
    top_defs = _defined(top, top.signatures[0])
    assert mid_sym not in top_defs and inner_sym not in top_defs
    assert inner_sym not in _defined(middle, middle.signatures[0])
    assert all(type(c.library) is UnlinkedLibrary for c in middle.overloads.values())
    assert len(inner.overloads) == 1  # one compile, called from both


def _run_pkgu(tmp_path, shift=0):
    import os
    import subprocess
    import sys

    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"),
               PYTHONPATH=os.pathsep.join([str(tmp_path), *sys.path]))
    out = subprocess.run([sys.executable, "-c", RUN.format(shift=shift)], env=env,
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, (out.returncode, out.stderr[-800:])
    value, compiled, loaders, renamed = out.stdout.split()
    return float(value), compiled, int(loaders), int(renamed)


@needs_unlinking
def test_a_fresh_process_loads_unlinked_callers_from_the_cache(tmp_path):
    """Process 1 compiles ``top -> middle -> inner`` (both callees unlinked, ``inner`` in
    another module) into an empty cache; process 2 loads all three from it (no compile)
    and gives the same number, the sum in Python (2 a_i + 1 over a, plus 2 a_0 + 1)."""
    _pkgu(tmp_path, 2.0)
    # top's code calls inner and middle: a loader for each (compiled here: names agree)
    assert _run_pkgu(tmp_path) == (EXPECT, "inner,middle,top", 2, 0)
    assert _run_pkgu(tmp_path) == (EXPECT, "-", 2, 0)


@pytest.mark.slow
@needs_unlinking
def test_cached_callers_reach_a_callee_compiled_again_or_edited(tmp_path):
    """After process 1 (as above): process 2 finds ``inner``'s entry deleted and compiles it
    again after other compiles, so under another symbol; the cached callers reach it by
    the name they were compiled against (``LoadCallee``: one renamed). Process 3:
    ``inner``'s module edited (3 a_i + 1) and nothing else: numba's own stamp recompiles
    ``inner`` only, and the cached callers run the new code (a linked copy would run the
    old one: test_cache's control)."""
    import os
    import time

    _pkgu(tmp_path, 2.0)
    assert _run_pkgu(tmp_path) == (EXPECT, "inner,middle,top", 2, 0)
    for f in (tmp_path / "cache").rglob("callee.inner-*"):
        f.unlink()
    assert _run_pkgu(tmp_path, shift=7) == (EXPECT, "inner", 2, 1)
    _pkgu(tmp_path, 3.0)
    path = tmp_path / "pkgu" / "callee.py"
    os.utime(path, (time.time() + 10, time.time() + 10))  # a stamp numba sees as changed
    edited = sum(3.0 * x + 1.0 for x in (0.5, 1.0, 4.0)) + 3.0 * 0.5 + 1.0
    assert _run_pkgu(tmp_path, shift=7) == (edited, "inner", 2, 1)


@pytest.mark.skipif(not _jit.FAST_FLAGS, reason="numba release outside _jit.TESTED_NUMBA")
def test_the_faster_flag_comparisons_agree_with_numbas_own():
    """_jit's hash, values() and == of numba's compiler flags against numba's own
    (``_jit.NUMBA_FLAGS``), on every pair of a set of flags: defaults, options set to other
    values, an option set explicitly to its default (equal to the default flags though
    its explicit values differ), and a copy."""
    import itertools

    from numba.core.compiler import Flags

    numba_hash, numba_values, numba_eq = _jit.NUMBA_FLAGS
    plain, nrt, numpy_errors, explicit_default = Flags(), Flags(), Flags(), Flags()
    nrt.nrt = True
    numpy_errors.nrt = True
    numpy_errors.error_model = "numpy"
    explicit_default.nrt = Flags().nrt
    cases = [plain, nrt, numpy_errors, explicit_default, Flags(numpy_errors)]
    for a, b in itertools.product(cases, cases):
        assert (a == b) == numba_eq(a, b)
        assert hash(a) == numba_hash(a)
        assert a.values() == numba_values(a)
    assert explicit_default == plain and explicit_default._values != plain._values
    assert nrt != numpy_errors
