"""Errors that hgchan reports to a user as one line.

Every error names what was wrong: an :class:`InputError` names the field and the bad value,
a :class:`NumericalError` names the scene, the simulated time and the variable. The CLI
prints ``str(error)`` and exits with code 2 (bad input) or 3 (numerical failure), without a
traceback.
"""

from __future__ import annotations

from typing import Any


class HgchanError(Exception):
    """Base class of the errors hgchan reports to a user."""

    exit_code = 1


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
        super().__init__(f"{field}: {message} (got {value!r})")

    def __reduce__(self) -> tuple[Any, ...]:
        # pickle (a worker process sends its error back) rebuilds from the fields, not
        # from ``args`` (the formatted message), which ``__init__`` would not accept
        return (type(self), (self.field, self.value, self.message))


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
