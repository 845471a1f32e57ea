"""Stop signals noted from the first line of hgchan's code that the ``hgchan`` command runs.

The command (the console script, or ``python -m hgchan``) imports this package before
:func:`hgchan._start.main` installs the stop signals (:func:`hgchan.signals.install`), and
on a loaded machine that import took about 90 ms (``signal`` loads ``enum``, ``typing``
...): a Ctrl-C then was a KeyboardInterrupt traceback and rc -2. The package's first lines
therefore set, with the C module ``_signal`` (nothing to import), a handler that only notes
each stop signal, when the interpreter's arguments name ``hgchan``; :func:`adopt` keeps it
if this process is the command (:func:`is_command`) and undoes it at once otherwise (a
library import, in a notebook or under pytest, is left as it was). ``main`` then stops at
once with the first noted signal's code and one line (:func:`hgchan._start.main`).

What comes before the package's first line is the interpreter's: before it runs any
Python (its first few milliseconds) the kernel's default action ends the process (rc -2;
a shell shows 130, nothing is printed), and during ``site`` and the console script's own
``import re, sys`` a Ctrl-C is Python's KeyboardInterrupt (tests/faults/test_signals.py
measures these windows).
"""

from __future__ import annotations

import sys

import _signal as _sig  # the C module: no imports (``signal`` loads enum)

#: stop signals noted before :func:`hgchan.signals.install`, in order (the list the
#: package's first lines append to; :func:`adopt` makes it this one)
NOTED: list[int] = []


def is_command(argv: list[str] | None = None) -> bool:
    """Whether the interpreter was started as the ``hgchan`` command: its original
    arguments (``sys.orig_argv``) run ``-m hgchan`` or a script named ``hgchan``.

    >>> is_command(["python", "-m", "hgchan", "send"]), is_command(["py", "/v/bin/hgchan"])
    (True, True)
    >>> is_command(["python", "-m", "pytest"]), is_command(["python", "-c", "import hgchan"])
    (False, False)
    >>> is_command(["python", "-X", "importtime", "-mhgchan"])
    True
    >>> is_command(["python", "-m", "pytest", "tests/hgchan"])
    False
    """
    args = list(getattr(sys, "orig_argv", []) if argv is None else argv)[1:]
    k = 0
    while k < len(args):
        a = args[k]
        if a == "-m":
            return args[k + 1:k + 2] == ["hgchan"]
        if a.startswith("-m"):
            return a[2:] == "hgchan"
        if a.startswith("-c"):
            return False
        if a in ("-X", "-W", "--check-hash-based-pycs"):  # options with an argument
            k += 2
            continue
        if a.startswith("-"):
            k += 1
            continue
        return a.replace("\\", "/").rsplit("/", 1)[-1] == "hgchan"
    return False


def adopt(before: dict[int, object], noted: list[int], argv: list[str] | None = None
          ) -> bool:
    """Keep the noting handlers the package's first lines set (``before``: the handlers
    they replaced; ``noted``: the list they append to) if this process is the command;
    otherwise put ``before`` back and deliver again what was noted meanwhile, so a library
    import changes nothing. Returns whether they were kept."""
    global NOTED
    if is_command(argv):
        NOTED = noted
        return True
    for s, h in before.items():
        try:
            _sig.signal(s, h)
        except (ValueError, OSError, TypeError):
            pass
    for s in noted:
        import os

        os.kill(os.getpid(), s)
    noted.clear()
    return False
