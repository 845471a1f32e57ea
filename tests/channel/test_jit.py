"""hgchan.channel._jit: functions compiled without numba's CPython and C wrappers."""

from __future__ import annotations

import re

import numpy as np
from numba import njit

from hgchan.channel._jit import InternalDispatcher, internal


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
