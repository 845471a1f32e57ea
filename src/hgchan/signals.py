"""Stop signals, one way for every command: each has its own name and exit code.

==========  =====  =========================================================
signal      code   when
==========  =====  =========================================================
SIGINT      130    Ctrl-C
SIGTERM     143    ``kill PID``, a job scheduler's stop, a container's stop
SIGHUP      129    the terminal went away (ssh dropped, window closed)
SIGQUIT     131    Ctrl-\\
==========  =====  =========================================================

:func:`install` (called first thing by the ``hgchan`` entry point, before the heavy
imports) makes each of them raise :class:`~hgchan.errors.Interrupted` with code
``128 + signum``, so the run stops where it is, like Ctrl-C, and the command's handler
says how far it got. :func:`last` tells code that catches a bare ``KeyboardInterrupt``
which signal it was. Once a command is stopping or done, :func:`hold` turns every stop
signal into a note only, so that a second Ctrl-C, or one that arrives while the output is
written, cannot turn an orderly exit into a traceback.

How far a run got: long loops call :func:`progress` with a short note (``"symbol 1200 of
5000"``); the CLI adds the latest note to the line it prints when it is stopped.

>>> exit_code(signal.SIGTERM), signal_name(signal.SIGHUP)
(143, 'SIGHUP')
"""

from __future__ import annotations

import signal
import threading
import time
from typing import Any

#: the signals that stop a command, each with exit code 128 + its number
STOP_SIGNALS: tuple[int, ...] = tuple(
    s for s in (getattr(signal, n, None) for n in ("SIGINT", "SIGTERM", "SIGHUP", "SIGQUIT"))
    if s is not None)

_received: list[int] = []
_held = False
_note: list[str] = []
_started = time.monotonic()


def exit_code(signum: int) -> int:
    """The shell's code for a process stopped by ``signum``: 128 + its number."""
    return 128 + int(signum)


def signal_name(signum: int) -> str:
    try:
        return signal.Signals(signum).name
    except ValueError:
        return f"signal {signum}"


def last() -> int | None:
    """The last stop signal received in this process, or None."""
    return _received[-1] if _received else None


def progress(note: str) -> None:
    """Record how far the running command got (one short phrase, replaced each call)."""
    if _note:
        _note[0] = note
    else:
        _note.append(note)


def progress_note() -> str | None:
    return _note[0] if _note else None


def elapsed() -> float:
    """Seconds since :func:`install` (the command's start)."""
    return time.monotonic() - _started


def _raise(signum: int, frame: Any) -> None:
    from hgchan.errors import Interrupted

    _received.append(signum)
    if _held:
        return
    raise Interrupted(f"interrupted ({signal_name(signum)})", exit_code(signum))


def _note_only(signum: int, frame: Any) -> None:
    _received.append(signum)


def received(signum: int) -> None:
    """Note that ``signum`` arrived (for handlers of their own, such as the integrator's,
    which sets a flag inside compiled code instead of raising)."""
    _received.append(int(signum))


def _set_all(handler: Any) -> None:
    """``handler`` for every stop signal the process does not ignore (main thread only)."""
    if threading.current_thread() is not threading.main_thread():
        return
    for s in STOP_SIGNALS:
        try:
            if signal.getsignal(s) is not signal.SIG_IGN:
                signal.signal(s, handler)
        except (ValueError, OSError):
            pass


def install() -> None:
    """Each stop signal raises :class:`~hgchan.errors.Interrupted` (module docstring). A
    signal the process ignores stays ignored (``nohup`` ignores SIGHUP)."""
    global _held, _started
    _held = False
    _started = time.monotonic()
    _set_all(_raise)


def held() -> bool:
    """Whether :func:`hold` was called (the command is stopping or done)."""
    return _held


def hold() -> None:
    """From now on a stop signal is noted, not raised: the command is stopping or done."""
    global _held
    _held = True
    _set_all(_note_only)


def ignore() -> None:
    """Ignore every stop signal at the system level (the last moments before exit)."""
    for s in STOP_SIGNALS:
        try:
            signal.signal(s, signal.SIG_IGN)
        except (ValueError, OSError):
            pass


def stopped_line(exc: BaseException) -> str:
    """The one line for a command stopped by ``exc`` (a KeyboardInterrupt): the signal's
    name, and how far the run got when the line of ``exc`` does not say it already."""
    text = str(exc) or ""
    signum = _received[0] if _received else None
    name = signal_name(signum) if signum is not None else "SIGINT"
    if not text:
        text = f"interrupted ({name})"
    elif not text.startswith("interrupted"):
        text = f"interrupted ({name}): {text}"
    note = progress_note() or "while starting (loading modules and inputs; nothing run yet)"
    if note not in text and " at tau = " not in text and " after " not in text:
        text += f" {note}"
    if " s)" not in text and " s," not in text:
        text += f" (after {elapsed():.1f} s)"
    return text


def interrupt_behind(exc: BaseException | None) -> BaseException | None:
    """The KeyboardInterrupt (or :class:`~hgchan.errors.Interrupted`) that ``exc`` is, or
    that it was raised while handling (its ``__context__`` / ``__cause__`` chain), or None.

    A stop signal raised inside importlib's module lock can leave the lock's bookkeeping
    half done, and the import then fails with a KeyError "during handling of" the
    interrupt (seen on Python 3.11 when Ctrl-C lands in the CLI's imports): that KeyError
    is the interrupt, not a bug of the command.

    >>> try:
    ...     try:
    ...         raise KeyboardInterrupt("stop")
    ...     except KeyboardInterrupt:
    ...         {}[1]
    ... except KeyError as err:
    ...     found = interrupt_behind(err)
    >>> type(found).__name__, interrupt_behind(ValueError())
    ('KeyboardInterrupt', None)
    """
    seen: set[int] = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return exc
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return None


def code_of(exc: BaseException) -> int:
    """The exit code for ``exc``: that of the first signal received (the one that stopped
    the run; later ones arrived while it stopped), else its own, else 130."""
    if _received:
        return exit_code(_received[0])
    code = getattr(exc, "exit_code", None)
    return code if isinstance(code, int) and code > 128 else 130
