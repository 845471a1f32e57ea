"""Sample messages: built-in texts to send, by name, or any UTF-8 text file.

STAND-IN (branch wt-cli): the minimal API the CLI needs; the full module (packaged data,
every built-in message) comes from the docs branch and replaces this file at merge.

The built-in messages are the repository's top-level ``messages/<name>.toml`` files, each
with two string keys, ``description`` and ``text``.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path

from hgchan.errors import InputError

#: the folder of the built-in messages (top level of the source tree)
MESSAGES_DIR = Path(__file__).resolve().parents[2] / "messages"


@dataclass(frozen=True)
class Message:
    """One built-in message: its name (the file's stem), description, text and file."""

    name: str
    description: str
    text: str
    path: Path


def _read(path: Path) -> Message:
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as err:
        raise InputError("message", str(path), f"cannot be read: {err}") from None
    if not all(isinstance(data.get(k), str) for k in ("description", "text")):
        raise InputError("message", str(path), "needs the string keys description, text")
    return Message(path.stem, data["description"], data["text"], path)


def list_messages() -> list[Message]:
    """Every built-in message, sorted by name."""
    return [_read(p) for p in sorted(MESSAGES_DIR.glob("*.toml"))]


def load_message(name_or_path: str) -> str:
    """The text of a built-in message, or of a UTF-8 text file (trailing newlines stripped).

    Raises:
        InputError: ``message``: an unknown name, or a file that is missing, unreadable,
            not UTF-8 or empty.
    """
    value = str(name_or_path)
    builtin = {m.name: m for m in list_messages()}
    if value in builtin:
        return builtin[value].text
    path = Path(value)
    if not path.is_file():
        raise InputError("message", value, f"unknown message; built-in: "
                         f"{', '.join(builtin) or 'none'}, or a path to a UTF-8 text file")
    try:
        text = path.read_text(encoding="utf-8").rstrip("\r\n")
    except (OSError, UnicodeDecodeError) as err:
        raise InputError("message", value, f"cannot be read as UTF-8 text: {err}") from None
    if not text:
        raise InputError("message", value, "is empty")
    return text
