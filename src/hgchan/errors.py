"""Errors that hgchan reports to a user as one line.

Every error names what was wrong: an :class:`InputError` names the field and the bad value,
a :class:`NumericalError` names the scene, the simulated time and the variable. The CLI
prints ``str(error)`` and exits with code 2 (bad input) or 3 (numerical failure), without a
traceback.
"""

from __future__ import annotations

import math
from typing import Any


class HgchanError(Exception):
    """Base class of the errors hgchan reports to a user."""

    exit_code = 1


#: the longest value an error message quotes whole (a message is one line)
QUOTE_LIMIT = 200


def quoted(value: Any, limit: int = QUOTE_LIMIT) -> str:
    """``repr(value)``, cut to its first ``limit - 40`` characters and its length where it
    is longer than ``limit``: a refused 20 000-level list is one line, not 100 KB.

    >>> quoted("Q")
    "'Q'"
    >>> quoted(list(range(100)), limit=60)
    '[0, 1, 2, 3, 4, 5, 6... (390 characters)'
    """
    text = repr(value)
    if len(text) <= limit:
        return text
    return f"{text[:max(limit - 40, 10)].rstrip(', ')}... ({len(text)} characters)"


class InputError(HgchanError, ValueError):
    """Bad input: a field, the value it got and what is wrong with it.

    Args:
        field: dotted name of the field or argument (``"protocol.levels"``, ``"text"``).
        value: the value that was rejected (quoted with ``repr`` in the message).
        message: what is wrong, lower case, without the value.
    """

    exit_code = 2

    def __init__(self, field: str, value: Any, message: str):
        self.field = field
        self.value = value
        self.message = message
        super().__init__(f"{field}: {message} (got {quoted(value)})")

    def __reduce__(self) -> tuple[Any, ...]:
        # pickle (a worker process sends its error back) rebuilds from the fields, not
        # from ``args`` (the formatted message), which ``__init__`` would not accept
        return (type(self), (self.field, self.value, self.message))


class InvalidFields(InputError):
    """Values a pydantic model (a scene, a protocol) refused, as one :class:`InputError`.

    ``field``, ``value`` and ``message`` are the first refusal's (``scene.Q``, ``-1``,
    ``Input should be greater than or equal to 0``; further refused fields are named after
    it); :attr:`lines` holds one ``field: message (got value)`` line per refusal, the lines
    the command line prints. Built by :func:`from_validation`, so that the Python face and
    the CLI name a bad value the same way.
    """

    def __init__(self, field: str, value: Any, message: str, lines: list[str]):
        self.lines = list(lines)
        super().__init__(field, value, message)

    def __reduce__(self) -> tuple[Any, ...]:
        return (type(self), (self.field, self.value, self.message, self.lines))


_WHOLE = object()  # the input of a model-wide refusal: the whole table


def validation_lines(exc: Any) -> list[str]:
    """``model.field: message (got value)`` for each error of a pydantic
    ``ValidationError`` (a model-wide refusal, with no field, without the value: its input
    is the whole table)."""
    return [line for _, _, line in _refusals(exc)]


def _refusals(exc: Any) -> list[tuple[str, Any, str]]:
    """``(field, value, line)`` per error; ``value`` is ``_WHOLE`` for a model-wide one."""
    model = (getattr(exc, "title", "") or "").lower()
    out = []
    for err in exc.errors():
        loc = ".".join(str(part) for part in err.get("loc", ()))
        field = ".".join(part for part in (model, loc) if part) or "input"
        msg = str(err.get("msg", "")).removeprefix("Value error, ")
        line = f"{field}: {msg}"
        if loc and "input" in err:
            line += f" (got {quoted(err['input'])})"
        out.append((field, err.get("input") if loc else _WHOLE, line))
    return out


def from_validation(exc: Any, given: Any = None) -> InvalidFields:
    """A pydantic ``ValidationError`` as an :class:`InvalidFields`: the first refused
    field, its value and pydantic's words; ``given`` (the changes asked for) stands for
    the value of a model-wide refusal (such as ``advection`` without poroelastic
    swelling), whose input is the whole table.
    """
    refusals = _refusals(exc)
    field, value, line = refusals[0]
    message = line.removeprefix(f"{field}: ")
    if value is _WHOLE:
        value = given
    elif message.endswith(f" (got {quoted(value)})"):
        message = message[:-len(f" (got {quoted(value)})")]
    if len(refusals) > 1:
        message += "; also refused: " + ", ".join(f for f, _, _ in refusals[1:])
    return InvalidFields(field, value, message, [r[2] for r in refusals])


class NumericalError(HgchanError, RuntimeError):
    """A simulation failed numerically: which scene, at what time, in which variable."""

    exit_code = 3

    def __init__(self, scene: str, time: float, variable: str, message: str):
        self.scene = scene
        self.time = time
        self.variable = variable
        self.message = message
        super().__init__(
            f"scene {scene!r}: {message} in {variable} at tau = {time:.6g}"
        )

    def __reduce__(self) -> tuple[Any, ...]:
        return (type(self), (self.scene, self.time, self.variable, self.message))


class Interrupted(KeyboardInterrupt):
    """A run stopped by a signal (Ctrl-C = SIGINT, or SIGTERM), saying what was done.

    A :class:`KeyboardInterrupt`, so whatever handles Ctrl-C handles it; ``str(error)`` is
    the one line to print (``"interrupted after 3 cells (SIGTERM)"``) and ``exit_code`` is
    the shell's convention, 128 + the signal number (130 for SIGINT, 143 for SIGTERM).
    """

    def __init__(self, message: str = "interrupted", exit_code: int = 130):
        self.message = message
        self.exit_code = exit_code
        super().__init__(message)

    def __reduce__(self) -> tuple[Any, ...]:
        return (type(self), (self.message, self.exit_code))


def checked(field: str, value: Any, *, low: float = -math.inf, high: float = math.inf,
            low_open: bool = False, high_open: bool = False, integer: bool = False,
            why: str = "") -> Any:
    """``value`` if it is a finite number (an integer with ``integer``) in the interval
    from ``low`` to ``high`` (each end closed unless ``*_open``), else an
    :class:`InputError` naming ``field``, the value and the interval (then ``why``).

    >>> checked("--tol", 0.01, low=0, high=0.5, low_open=True)
    0.01
    >>> checked("--peaks", 0, low=1, integer=True)
    Traceback (most recent call last):
    ...
    hgchan.errors.InputError: --peaks: must be an integer >= 1 (got 0)
    >>> checked("--tol", float("nan"), low=0, high=0.5, low_open=True)
    Traceback (most recent call last):
    ...
    hgchan.errors.InputError: --tol: must be a finite number in (0, 0.5] (got nan)
    """
    if math.isfinite(low) and math.isfinite(high):
        where = f"in {'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}"
    elif math.isfinite(low):
        where = f"{'>' if low_open else '>='} {low:g}"
    elif math.isfinite(high):
        where = f"{'<' if high_open else '<='} {high:g}"
    else:
        where = ""
    what = (("an integer " if integer else "a finite number ") + where).rstrip()
    message = f"must be {what}" + (f": {why}" if why else "")
    number = isinstance(value, int) if integer else isinstance(value, (int, float))
    if isinstance(value, bool) or not number:
        raise InputError(field, value, message)
    x = value if integer else float(value)  # an int of any size compares exactly
    inside = ((integer or math.isfinite(x)) and (low < x if low_open else low <= x)
              and (x < high if high_open else x <= high))
    if not inside:
        raise InputError(field, value, message)
    return value
