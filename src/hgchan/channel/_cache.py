"""numba's disk cache made aware of the kernels' dependencies.

numba keys a cached function on the modification time and size of the one file that
defines it. A compiled function contains the code of everything it calls, though, so
after an edit of :mod:`~hgchan.channel._rodas` (or :mod:`~hgchan.channel._linalg`, ...) the
cached batch kernel (now :mod:`hgchan.fastlink._batch`) still ran the old integrator: measured
in December 2026, 700 us per symbol instead of 176 after the core had been made faster,
with no message. Wrong code would have run just as quietly.

:func:`stamp_cached` adds a digest of all the kernel sources to the freshness stamp of every
cached dispatcher of a module, so that an edit of any kernel file recompiles every kernel
on first use. Each kernel module calls it at its end, and so does a kernel module outside
this package whose compiled code calls the core (:mod:`hgchan.channel.kernels`); numba's
own stamp covers such a module's own file. The stamp is numba's own
(``IndexDataCacheFile._source_stamp``, compared with the one stored in the index file); if
a numba version lacks it, the call does nothing and numba's own rule applies.

:func:`order_cache_writes` makes numba write a new cache entry's data file before the index
that names it. numba 0.68 writes the index first. Each file is replaced atomically (a
temporary file and a rename), but the pair is not. After a source change, the numbered
data files of the old code are still on disk, and a fresh index names data file 1 again.
So a process that reads in the gap between the two writes, or one killed in that gap, left
the new index naming the *old* code: a caller compiled then links it and caches it, and it
runs from then on. With the data written first, a reader in the gap, or the state after a
kill, finds no entry and compiles. Two processes share the cache on a first run (the
compile-ahead helper, :mod:`hgchan.channel._ahead`), and the helper can be stopped at any
moment, so the order matters here. Installed when this module is imported.
"""

from __future__ import annotations

import functools
import hashlib
import itertools
from pathlib import Path
from typing import Any, Iterable

#: the files whose code the compiled kernels contain: the core, its tableau, borrowing and
#: linear algebra, the models and the rate laws they wrap
#: (``_pde_model`` holds only Python around the full kernel, and numba's own stamp covers
#: its one compiled helper)
_HERE = Path(__file__).parent
KERNEL_SOURCES = tuple(_HERE / f"{name}.py" for name in (
    "_borrow", "_full_kernel", "_full_row_kernel", "_jit", "_linalg", "_network_kernel",
    "_reduced_kernel",
    "_rodas",
    "_rodas4")) + (_HERE.parent / "physics" / "kinetics.py",)


@functools.cache
def sources_digest(paths: tuple[Path, ...] = KERNEL_SOURCES) -> str:
    """SHA-256 (16 hex digits) of the contents of ``paths``, in order."""
    h = hashlib.sha256()
    for path in paths:
        h.update(path.name.encode())
        h.update(Path(path).read_bytes())
    return h.hexdigest()[:16]


def stamp(dispatcher: Any, sources: Iterable[Path] = KERNEL_SOURCES) -> bool:
    """Add the digest of ``sources`` to the cache stamp of one cached numba dispatcher.
    False if it has no disk cache (or numba keeps it elsewhere)."""
    cache_file = getattr(getattr(dispatcher, "_cache", None), "_cache_file", None)
    old = getattr(cache_file, "_source_stamp", None)
    if old is None:
        return False
    digest = sources_digest(tuple(sources))
    if not (isinstance(old, tuple) and old[-1:] == (digest,)):
        cache_file._source_stamp = (old, digest)
    return True


def stamp_cached(namespace: dict[str, Any],
                 sources: Iterable[Path] = KERNEL_SOURCES) -> int:
    """:func:`stamp` each cached numba dispatcher in ``namespace`` (a module's
    ``globals()``) that the module defines. Returns how many.

    Call it before any of them is called: the stamp is read when the cache is looked up.
    """
    module = namespace.get("__name__")
    sources = tuple(sources)
    done = 0
    for obj in list(namespace.values()):
        py_func = getattr(obj, "py_func", None)
        if py_func is not None and py_func.__module__ == module:
            done += stamp(obj, sources)
    return done


def _save_data_first(self: Any, key: Any, data: Any) -> None:
    """``IndexDataCacheFile.save`` with the data file written before the index entry that
    names it (module docstring). The same files and names as numba's own."""
    overloads = self._load_index()
    data_name = overloads.get(key)
    if data_name is not None:  # a fresh index already names it: numba rewrites the data
        self._save_data(data_name, data)
        return
    existing = set(overloads.values())
    data_name = next(self._data_name(i) for i in itertools.count(1)
                     if self._data_name(i) not in existing)
    self._save_data(data_name, data)
    overloads[key] = data_name
    self._save_index(overloads)


def order_cache_writes() -> bool:
    """Install :func:`_save_data_first` as numba's ``IndexDataCacheFile.save``. False (and
    numba unchanged) if its cache class lacks the methods it uses."""
    try:
        from numba.core.caching import IndexDataCacheFile
    except ImportError:
        return False
    needed = ("_load_index", "_save_index", "_save_data", "_data_name", "save")
    if not all(hasattr(IndexDataCacheFile, name) for name in needed):
        return False
    IndexDataCacheFile.save = _save_data_first
    return True


order_cache_writes()
