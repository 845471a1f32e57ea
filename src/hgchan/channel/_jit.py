"""Compiled functions that only compiled code calls: no CPython wrapper.

numba compiles, for every ``njit`` function, a wrapper that unboxes Python arguments and
boxes the result, and a C-callable wrapper too. A kernel's model functions and the core's
step and event location are called only from compiled code, where neither wrapper is used,
but both are generated, optimised and turned into machine code with every compilation. For
a function that takes a model's workspace tuple (14 arrays for the network kernel) the
wrapper unboxes each array: it was about 0.13 s of the 0.19 s that a three-line ``event``
took to compile (measured in December 2026), and the network kernel compiles a dozen such
functions on its first run.

:func:`internal` compiles a function without either wrapper (numba's ``no_cpython_wrapper``
and ``no_cfunc_wrapper``, as its own overloads are). Such a dispatcher has no entry point
for Python, and numba would call a null pointer. :class:`InternalDispatcher` therefore
answers a call from Python (tests do that) with a twin of the function compiled with its
wrappers, in memory only. Compiled callers call the function itself: the same code.

numba's disk cache keys an entry on the function's file, name, bytecode and signature, not
on the wrappers: a plain ``njit`` of the same function could load an entry without them,
and a Python call of it would crash. :func:`internal` therefore adds ``"no-wrappers"`` to
the cache file's source stamp (the stamp of :func:`hgchan.channel._cache.stamp`): an index
written by the other kind does not match and is recompiled, never loaded. This file is
among the kernel sources of the cache digest, so a change here recompiles every kernel.
Still, compile a function one way only (``kinetics.brusselator_rates`` is ``njit``-ed by
two kernels: it stays ``njit``), or the two kinds rewrite each other's index.
"""

from __future__ import annotations

from typing import Any, Callable

from numba import njit
from numba.core.registry import CPUDispatcher


#: the mark :func:`internal` adds to a cache stamp (module docstring)
NO_WRAPPERS = "no-wrappers"


class InternalDispatcher(CPUDispatcher):
    """A dispatcher compiled without wrappers (module docstring). Called from Python, it
    runs a twin compiled with them (not cached on disk: the twin's cache entries would
    share the function's name and signatures)."""

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        twin = self.__dict__.get("_python_twin")
        if twin is None:  # the same options (fastmath, error model, ...), with wrappers
            options = {k: v for k, v in self.targetoptions.items()
                       if k not in ("no_cpython_wrapper", "no_cfunc_wrapper", "cache", "nopython")}
            twin = self.__dict__["_python_twin"] = njit(**options)(self.py_func)
        return twin(*args, **kwargs)


def internal(fn: Callable | None = None, *, cache: bool = True,
             **options: Any) -> Any:
    """``njit(cache=cache, **options)`` without the CPython and C wrappers, as an
    :class:`InternalDispatcher`. Use as ``@internal`` or ``internal(fn, ...)``."""
    if fn is None:
        return lambda f: internal(f, cache=cache, **options)
    disp = njit(cache=cache, no_cpython_wrapper=True, no_cfunc_wrapper=True, **options)(fn)
    disp.__class__ = InternalDispatcher
    cache_file = getattr(getattr(disp, "_cache", None), "_cache_file", None)
    if getattr(cache_file, "_source_stamp", None) is not None:  # module docstring
        cache_file._source_stamp = (cache_file._source_stamp, NO_WRAPPERS)
    return disp
