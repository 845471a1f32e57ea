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
