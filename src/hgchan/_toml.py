"""Reading and writing the flat TOML files of scenes and protocols.

Reading uses :mod:`tomllib`; writing is a small writer for flat tables of scalars and
lists (all hgchan configs are flat), with a comment line above each key so a printed
config documents itself.
"""

from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path
from typing import Any, Iterable

from hgchan.errors import InputError


def read_toml(path: Path, field: str) -> dict[str, Any]:
    """Parse a UTF-8 TOML file (a UTF-8 byte-order mark is allowed).

    Raises:
        InputError: naming ``field`` and the path, for a file that is missing, unreadable,
            not UTF-8 text (binary, UTF-16) or not valid TOML.
    """
    try:
        data = Path(path).read_bytes()
    except FileNotFoundError:
        raise InputError(field, str(path), "cannot be read (no such file)") from None
    except OSError as exc:
        raise InputError(field, str(path), f"cannot be read ({exc.strerror})") from None
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputError(field, str(path), f"is not UTF-8 text{_encoding_hint(data)}: "
                         f"byte {data[exc.start]:#04x} at offset {exc.start}") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(field, str(path), f"is not valid TOML: {exc}") from None


def _encoding_hint(data: bytes) -> str:
    """`` (it looks like UTF-16 ...)`` for a UTF-16 byte-order mark, else ``""``."""
    if data[:2] in (b"\xff\xfe", b"\xfe\xff"):
        return " (it looks like UTF-16; save it as UTF-8)"
    return ""


def parse_value(text: str) -> Any:
    """A ``--set key=value`` value: a TOML literal if it parses, else the plain string."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def format_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        if math.isnan(value):
            return "nan"
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(format_value(v) for v in value) + "]"
    msg = f"cannot write {type(value).__name__} to TOML"
    raise TypeError(msg)


def write_toml(items: Iterable[tuple[str, Any, str]], header: str = "") -> str:
    """Flat TOML text from ``(key, value, comment)`` triples; ``None`` values are left
    commented out, so the file still documents the key."""
    lines = [f"# {line}" if line else "#" for line in header.splitlines()]
    if lines:
        lines.append("")
    for key, value, comment in items:
        if comment:
            lines.append(f"# {comment}")
        if value is None:
            lines.append(f"# {key} =  (unset)")
        else:
            lines.append(f"{key} = {format_value(value)}")
    return "\n".join(lines) + "\n"
