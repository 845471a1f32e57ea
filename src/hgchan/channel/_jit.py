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

Calls that numba does not link (:func:`unlinked`)
-------------------------------------------------

numba gives every compiled function a code library, and a caller's library *links in* the
optimised code of every function it calls (``CPUCodeLibrary.add_linking_library``; at
``finalize`` the callee's module is copied in as ``linkonce_odr`` functions), so that LLVM
may inline it. The caller then optimises and compiles all of that code again. A callee's
code is therefore compiled once for itself and once more for every compiled function
above it: for the core's call tree (``advance`` -> ``locate`` -> ``rodas_step`` ->
``factor_blocks`` -> ...) that was 78 % of LLVM's time in the full row kernel's first
compile (docs/performance.md, "Cold compile of the full row kernel").

:func:`unlinked` compiles a function (as :func:`internal`) whose library a caller does not
link in: :class:`UnlinkedLibrary` gives a caller an empty module to link, so the caller
keeps the declaration of the callee's symbol that numba emits for every call, and
calls it. The callee's machine code is made once, in its own library. MCJIT resolves the
symbol when it loads the caller's object: the callee's library is already in the JIT
engine, since numba compiles a callee (typing the caller compiles it) before its caller.
LLVM cannot inline such a call, so it is for functions whose body costs far more than a
call (a Jacobian, a factorisation, the step); small helpers in hot loops stay linked.

A caller loaded from the disk cache in a fresh process needs its callees' symbols before
its object is loaded. Each unlinked library carries a :class:`LoadCallee` in its
``_reload_init``, the set numba copies into every library that links it (transitively) and
stores with each cache entry, and runs (``CompileResult._rebuild``) before the cached
library is loaded. :class:`LoadCallee` imports the callee's module, finds the dispatcher by
name (:data:`_UNLINKED`), compiles the signature (from its own cache entry, or anew) and,
if the symbol it now has differs from the one the caller was compiled against (numba's
mangled names hold a per-process counter: the callee was compiled again, or by another
process), adds the caller's name for its address (``llvmlite.binding.add_symbol``). A
caller thus always calls the callee compiled from the current sources, never a stale copy.
Two changes to numba's loading keep this whole (installed on import, :func:`_rebuild`): a
library loaded from the cache keeps its entry's ``reload_init`` (numba drops it, and a
caller compiled later that links the loaded library would lose its callees' loaders), and
an entry whose callee cannot be found is a cache miss (compiled again), not a crash: an
unresolved symbol would abort the process in LLVM.

Importing this module also makes numba's hashing and comparison of its compiler flags
cheaper (the same results; the end of this file): typing looks them up for every call of
an overloaded function.
"""

from __future__ import annotations

import dataclasses
import importlib
from typing import Any, Callable

import llvmlite.binding as llvm
from numba import njit
from numba.core import compiler, targetconfig
from numba.core.codegen import JITCodeLibrary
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


#: the :func:`unlinked` dispatchers by ``"module:qualname"`` of their Python function
_UNLINKED: dict[str, "UnlinkedDispatcher"] = {}


class UnlinkedLibrary(JITCodeLibrary):
    """The code library of an :func:`unlinked` function: a caller links none of its code
    (module docstring); its cache entry keeps numba's own data."""

    def _get_module_for_linking(self) -> Any:
        return llvm.parse_assembly(str(self._codegen._create_empty_module(self.name)))

    def serialize_using_object_code(self) -> tuple:
        # numba's, with the module numba would link (stored with the entry, as numba
        # stores it: it names the functions the loaded object defines)
        self._ensure_finalized()
        shared = JITCodeLibrary._get_module_for_linking(self)
        return (self.name, "object", (self._get_compiled_object(), shared.as_bitcode()))


@dataclasses.dataclass(frozen=True)
class LoadCallee:
    """Make the unlinked function ``key`` (``"module:qualname"``, defined when ``home`` is
    imported), compiled for the argument types ``args``, callable as ``symbol``: what a
    caller compiled against it calls (module docstring). Stored in the caller's cache
    entry and called before the caller is loaded."""

    home: str
    key: str
    args: tuple
    symbol: str

    def __call__(self) -> bool:
        """True once ``symbol`` is defined in this process; False if the function cannot be
        found (renamed or removed: the caller's entry is then recompiled)."""
        try:
            importlib.import_module(self.home)
        except ImportError:
            return False
        disp = _UNLINKED.get(self.key)
        if disp is None:
            return False
        disp.compile(self.args)
        cres = disp.overloads[self.args]
        actual = cres.fndesc.mangled_name
        if actual != self.symbol and not llvm.address_of_symbol(self.symbol):
            engine = cres.library.codegen._engine
            llvm.add_symbol(self.symbol, engine.get_function_address(actual))
        return True


class UnlinkedDispatcher(InternalDispatcher):
    """An :class:`InternalDispatcher` whose compiled code callers call by its symbol
    (:func:`unlinked`)."""

    def add_overload(self, cres: Any) -> None:
        lib = cres.library
        if type(lib) is JITCodeLibrary:  # compiled here, or loaded from the cache
            lib.__class__ = UnlinkedLibrary
        lib._reload_init.add(LoadCallee(self.__dict__["_home"], self.__dict__["_key"],
                                        tuple(cres.signature.args),
                                        cres.fndesc.mangled_name))
        super().add_overload(cres)


def _numba_minor() -> tuple[int, int]:
    import numba

    try:
        major, minor = (int(x) for x in numba.__version__.split(".")[:2])
    except ValueError:
        return (0, 0)
    return (major, minor)


#: numba releases whose internals :func:`unlinked` was written and tested against
#: (``CompileResult._rebuild``, ``JITCodeLibrary._get_module_for_linking``,
#: ``_reload_init``); under any other, :func:`unlinked` is :func:`internal` (linked
#: calls: the same numbers, a slower first compile), so a numba upgrade cannot break
#: the kernels through these internals
TESTED_NUMBA = ((0, 68),)
UNLINKING = (_numba_minor() in TESTED_NUMBA
             and hasattr(compiler.CompileResult, "_rebuild")
             and hasattr(JITCodeLibrary, "_get_module_for_linking"))


def unlinked(fn: Callable | None = None, *, home: str | None = None, cache: bool = True,
             **options: Any) -> Any:
    """:func:`internal`, with calls from compiled code by symbol instead of linked code
    (module docstring). ``home`` is the module whose import defines the function (default
    its ``__module__``; a specialisation of a template names the model module). Use as
    ``@unlinked`` or ``unlinked(fn, ...)``. numba-level inlining (``inline="always"``)
    makes no sense here and is refused."""
    if fn is None:
        return lambda f: unlinked(f, home=home, cache=cache, **options)
    if options.get("inline", "never") != "never":
        raise ValueError("an unlinked function is called, never inlined")
    disp = internal(fn, cache=cache, **options)
    if not UNLINKING:  # an untested numba: linked calls (TESTED_NUMBA)
        return disp
    disp.__class__ = UnlinkedDispatcher
    key = f"{fn.__module__}:{fn.__qualname__}"
    disp.__dict__["_home"] = home or fn.__module__
    disp.__dict__["_key"] = key
    _UNLINKED[key] = disp
    return disp


_numba_rebuild = compiler.CompileResult._rebuild.__func__ if UNLINKING else None


def _rebuild(cls: Any, target_context: Any, libdata: Any, fndesc: Any, env: Any,
             signature: Any, objectmode: Any, lifted: Any, typeann: Any, reload_init: Any,
             referenced_envs: Any) -> Any:
    """numba's ``CompileResult._rebuild`` (a cache entry loaded) with two changes (module
    docstring): None, a cache miss, if an unlinked callee of the entry cannot be found,
    and the loaded library keeps the entry's ``reload_init``."""
    for fn in reload_init or ():
        if isinstance(fn, LoadCallee) and not fn():
            return None
    cres = _numba_rebuild(cls, target_context, libdata, fndesc, env, signature, objectmode,
                          lifted, typeann, reload_init, referenced_envs)
    if reload_init:
        cres.library._reload_init.update(reload_init)
    return cres


if UNLINKING:
    compiler.CompileResult._rebuild = classmethod(_rebuild)


# Faster comparisons of numba's compiler flags
# ---------------------------------------------
#
# numba keys its caches of overload implementations on the compiler flags in force
# (``templates._get_impl``: ``(context, args, kws, flags)``), so typing every call of an
# overloaded function (``min``, ``abs``, ``np.sqrt``, ``range`` ...) hashes a ``Flags`` and
# compares it with the key found. Both go through ``TargetConfig.values()``, a dict of all
# 22 options built through their properties: the hash sorts that dict's keys (the option
# names, the same for every instance of a class), and each comparison builds it twice.
# One cold ``chain-3-full`` made 25 182 hashes and 37 248 comparisons, 101 814 calls of
# ``values()`` (December 2026). The three below give the same results: the hash of the
# same sorted names, cached per class; ``values()`` without the properties (a property
# returns ``_values.get(name, option.default)``, as here); and two configurations of one
# class with equal explicit values are equal without building either dict.

_FLAG_HASHES: dict[type, int] = {}


def _flags_hash(self: Any) -> int:
    cls = type(self)
    h = _FLAG_HASHES.get(cls)
    if h is None:
        h = _FLAG_HASHES[cls] = hash(tuple(sorted(cls.options)))
    return h


def _flags_values(self: Any) -> dict:
    vals = self._values
    return {k: vals.get(k, o.default) for k, o in self.options.items()}


def _flags_eq(self: Any, other: Any) -> Any:
    if isinstance(other, targetconfig.TargetConfig):
        if type(self) is type(other) and self._values == other._values:
            return True
        return self.values() == other.values()
    return NotImplemented


#: numba's own, where :data:`FAST_FLAGS` is False (tests compare the two)
NUMBA_FLAGS = (targetconfig.TargetConfig.__hash__, targetconfig.TargetConfig.values,
               targetconfig.TargetConfig.__eq__)
#: only on the numba releases the three were checked against (:data:`TESTED_NUMBA`)
FAST_FLAGS = _numba_minor() in TESTED_NUMBA
if FAST_FLAGS:
    (targetconfig.TargetConfig.__hash__, targetconfig.TargetConfig.values,
     targetconfig.TargetConfig.__eq__) = (_flags_hash, _flags_values, _flags_eq)
