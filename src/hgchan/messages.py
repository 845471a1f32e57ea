"""Sample messages: built-in texts to send, by name, or any UTF-8 text file.

The built-in messages are the repository's top-level ``messages/<name>.toml`` files
(``hgchan/_messages`` in a wheel, found by :mod:`hgchan.builtin`), each with two string
keys, ``description`` and ``text``::

    load_message("prr")             # 'PRR'
    load_message("notes/hello.txt") # the file's text, trailing newline stripped
    [m.name for m in list_messages()]
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path

from hgchan.builtin import builtin_dir, builtin_paths
from hgchan.errors import InputError

#: the keys of a built-in message file, each a string
MESSAGE_KEYS = ("description", "text")


@dataclass(frozen=True)
class Message:
    """One built-in message.

    Attributes:
        name: the file's stem, as given to :func:`load_message`.
        description: what the text is for, one line.
        text: the text itself.
        path: the file it was read from.
    """

    name: str
    description: str
    text: str
    path: Path


#: the longest message file read, in bytes (1 MB: a million letters would be 2.5e8 tau of
#: channel at the default slot; the channel's memory check refuses far shorter ones). A
#: file is read up to this much and no further (``/dev/zero`` is refused at once).
MAX_MESSAGE_BYTES = 2**20


def _read_text(path: Path, value: str) -> str:
    """A file's whole text as UTF-8; any failure is an InputError naming ``message``."""
    try:
        if path.is_dir():
            raise InputError("message", value, "cannot be read: it is a directory")
        if not path.is_file() and not path.is_fifo() and path.exists():
            raise InputError("message", value, "cannot be read: it is not a regular file "
                             "or a pipe (a device such as /dev/zero has no end)")
        with path.open("rb") as f:
            data = f.read(MAX_MESSAGE_BYTES + 1)
        if len(data) > MAX_MESSAGE_BYTES:
            raise InputError("message", value, f"is longer than {MAX_MESSAGE_BYTES} bytes "
                             "(the longest message file read)")
        return data.decode("utf-8")
    except PermissionError:
        raise InputError("message", value, "cannot be read (permission denied)") from None
    except FileNotFoundError:
        raise InputError("message", value, "no such file") from None
    except UnicodeDecodeError as err:
        raise InputError("message", value, f"is not UTF-8 text ({err.reason} at byte "
                                           f"{err.start})") from None
    except OSError as err:
        raise InputError("message", value, f"cannot be read ({err.strerror})") from None


def _read_builtin(name: str, path: Path) -> Message:
    try:
        data = tomllib.loads(_read_text(path, str(path)))
    except tomllib.TOMLDecodeError as err:
        raise InputError("message", str(path), f"is not valid TOML: {err}") from None
    keys = set(data)
    if keys != set(MESSAGE_KEYS) or not all(isinstance(data[k], str) for k in MESSAGE_KEYS):
        raise InputError("message", str(path),
                         f"needs exactly the string keys {', '.join(MESSAGE_KEYS)}; "
                         f"has {', '.join(sorted(keys)) or 'none'}")
    return Message(name=name, description=data["description"], text=data["text"], path=path)


def list_messages() -> list[Message]:
    """Every built-in message, sorted by name.

    >>> [m.name for m in list_messages()][:3]
    ['hello-world', 'long', 'pangram']
    >>> next(m for m in list_messages() if m.name == "prr").text
    'PRR'
    """
    return [_read_builtin(name, path) for name, path in builtin_paths("messages").items()]


def load_message(name_or_path: str) -> str:
    """The text of a built-in message, or of a UTF-8 text file.

    A built-in name wins over a file of the same name in the working directory. A file is
    read whole; its trailing newlines (``\\n`` or ``\\r\\n``) are stripped, nothing else.

    Args:
        name_or_path: a built-in name (``"prr"``, see :func:`list_messages`) or a path.

    Raises:
        InputError: ``message``: an unknown name, or a file that is missing, unreadable, not
            UTF-8 or empty.

    >>> load_message("hello-world")
    'HELLO WORLD'
    >>> load_message("no-such-message")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    hgchan.errors.InputError: message: unknown message; built-in: hello-world, ... (got 'no-such-message')
    """
    value = str(name_or_path)
    builtin = builtin_paths("messages")
    if value in builtin:
        return _read_builtin(value, builtin[value]).text
    path = Path(value)
    if not path.exists():
        known = ", ".join(builtin) or "none found in " + str(builtin_dir("messages"))
        raise InputError("message", value,
                         f"unknown message; built-in: {known}, or a path to a UTF-8 text file")
    text = _read_text(path, value).rstrip("\r\n")
    if not text:
        raise InputError("message", value, "is empty")
    return text
