"""The registration every stage with variants uses (decoders, receivers, codecs, layers).

A base class keeps a ``dict`` and calls :func:`register` from ``__init_subclass__``; a
subclass that defines its own ``name`` joins. A package whose modules each hold variants
calls :func:`import_submodules` in its ``__init__`` so the built-ins register on import.
"""

from __future__ import annotations

import importlib
import pkgutil
import re
from typing import Any, Iterable

LOWER_NAME = re.compile(r"[a-z][a-z0-9-]*")
"""Names of lower-case letters, digits and '-', starting with a letter (codec layers)."""


def register(registry: dict[str, type], kind: str, cls: type, *,
             pattern: re.Pattern[str] | None = None, rule: str = "a non-empty string") -> None:
    """Add ``cls`` to ``registry`` under the ``name`` it defines itself (none: nothing).

    ``kind`` names the registry in errors; ``pattern`` restricts names (``rule`` says how).
    A second class of another qualified name under a taken name is an error; the same class
    defined again (a re-imported module) replaces it.

    >>> reg = {}
    >>> class A: name = "a"
    >>> register(reg, "thing", A); sorted(reg)
    ['a']
    >>> class B: name = "a"
    >>> register(reg, "thing", B)
    Traceback (most recent call last):
    ...
    TypeError: thing name 'a' is already taken by A
    """
    name = cls.__dict__.get("name")
    if name is None:
        return
    if not isinstance(name, str) or not name or (
            pattern is not None and not pattern.fullmatch(name)):
        raise TypeError(f"{kind} {cls.__qualname__}: name must be {rule}")
    known = registry.get(name)
    if known is not None and known.__qualname__ != cls.__qualname__:
        raise TypeError(f"{kind} name {name!r} is already taken by {known.__qualname__}")
    registry[name] = cls


def import_submodules(package: str, path: Iterable[str]) -> list[Any]:
    """Import every module of ``package`` (its ``__path__``), so their variants register."""
    return [importlib.import_module(f"{package}.{m.name}") for m in pkgutil.iter_modules(path)]
