"""numba's disk cache made aware of the kernels' dependencies.

numba keys a cached function on the modification time and size of the one file that
defines it. A compiled function contains the code of everything it calls, though, so
after an edit of :mod:`~hgchan.channel._rodas` (or :mod:`~hgchan.channel._linalg`, ...) the
cached batch kernel of :mod:`~hgchan.channel._batch` still ran the old integrator: measured
in December 2026, 700 us per symbol instead of 176 after the core had been made faster,
with no message. Wrong code would have run just as quietly.

:func:`stamp_cached` adds a digest of all the kernel sources to the freshness stamp of every
cached dispatcher of a module, so that an edit of any kernel file recompiles every kernel
on first use. Each kernel module calls it at its end. The stamp is numba's own
(``IndexDataCacheFile._source_stamp``, compared with the one stored in the index file); if
a numba version lacks it, the call does nothing and numba's own rule applies.
"""

from __future__ import annotations

import functools
import hashlib
from pathlib import Path
from typing import Any, Iterable

#: the files whose code the compiled kernels contain: the core, its tableau, borrowing and
#: linear algebra, the two models, the batch kernel and the rate laws they wrap
#: (``_pde_model`` holds only Python around the full kernel, and numba's own stamp covers
#: its one compiled helper)
_HERE = Path(__file__).parent
KERNEL_SOURCES = tuple(_HERE / f"{name}.py" for name in (
    "_batch", "_borrow", "_full_kernel", "_linalg", "_reduced_kernel", "_rodas",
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
