"""Where hgchan's built-in data files live: scenes, protocols and sample messages.

Each kind of built-in data is a folder of files, one item per file, named by the file's stem:

============  =============================  ==========================
kind          source checkout / editable     installed wheel
============  =============================  ==========================
``scenes``    ``<repo>/scenes/*.toml``       ``hgchan/_scenes/*.toml``
``protocols`` ``<repo>/protocols/*.toml``    ``hgchan/_protocols/*.toml``
``messages``  ``<repo>/messages/*.toml``     ``hgchan/_messages/*.toml``
============  =============================  ==========================

The wheel copies the top-level folders into the package (``force-include`` in
``pyproject.toml``); a source tree keeps them at the top level, next to ``src/``. The packaged
copy wins when both exist. This module only finds files; :mod:`hgchan.scenes`,
:mod:`hgchan.protocols` and :mod:`hgchan.messages` read them.
"""

from __future__ import annotations

from pathlib import Path

from hgchan.errors import InputError

#: the kinds of built-in data, each a top-level folder of the repository
KINDS: tuple[str, ...] = ("scenes", "protocols", "messages")

#: file suffix of every built-in item
SUFFIX = ".toml"


def builtin_dir(kind: str) -> Path:
    """The folder holding the built-in files of ``kind``.

    ``hgchan/_<kind>`` next to this module when it exists (an installed wheel), else
    ``<kind>/`` at the top level of the source tree this module sits in (``src/hgchan/`` two
    levels down). The folder returned may be missing in a broken install; then
    :func:`builtin_paths` is empty.

    Args:
        kind: one of :data:`KINDS`.

    Raises:
        InputError: ``kind`` is not one of :data:`KINDS`.

    >>> builtin_dir("protocols").name in ("protocols", "_protocols")
    True
    >>> builtin_dir("presets")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    hgchan.errors.InputError: kind: unknown kind of built-in data; known: scenes, ... (got 'presets')
    """
    if kind not in KINDS:
        raise InputError("kind", kind,
                         f"unknown kind of built-in data; known: {', '.join(KINDS)}")
    package = Path(__file__).resolve().parent
    packaged = package / f"_{kind}"
    if packaged.is_dir():
        return packaged
    return package.parents[1] / kind


def builtin_paths(kind: str) -> dict[str, Path]:
    """Every built-in file of ``kind`` by name (the file's stem), in file-name order.

    Args:
        kind: one of :data:`KINDS`.

    Raises:
        InputError: ``kind`` is not one of :data:`KINDS`.

    >>> paths = builtin_paths("scenes")
    >>> paths["paper-send-signal"].name
    'paper-send-signal.toml'
    >>> list(builtin_paths("messages"))
    ['hello-world', 'long', 'pangram', 'prr', 'utf8']
    """
    folder = builtin_dir(kind)
    if not folder.is_dir():
        return {}
    return {path.stem: path for path in sorted(folder.glob(f"*{SUFFIX}")) if path.is_file()}
