"""The ``hgchan`` console script's entry point: the stop signals first, then the CLI.

The signal handlers (:func:`hgchan.signals.install`) go in before anything heavy is
imported, so a Ctrl-C, SIGTERM or SIGHUP at any moment from start to exit ends with its
own code and one line, never a traceback: during the imports, during a run (the command
says how far it got), and while the output is written or the interpreter shuts down
(:func:`hgchan.signals.hold`). Before this module is imported, from the package's first
line on, a stop signal is noted (:mod:`hgchan._early`) and :func:`main` stops at once
with its code; what comes before that line is the interpreter's own start.
"""

from __future__ import annotations

import sys

from hgchan import signals


def _say(line: str) -> None:
    try:
        sys.stderr.write(line + "\n")
        sys.stderr.flush()
    except (OSError, ValueError):
        pass


def _finish(code: int) -> None:
    """Exit with ``code`` at once, signals held: the exit handlers run here, the streams
    are flushed, and then the process ends without the interpreter's finalisation (whose
    default signal handlers would turn a late Ctrl-C into a negative rc)."""
    import atexit
    import os

    signals.hold()
    try:
        atexit._run_exitfuncs()
    except BaseException:  # an exit handler's failure must not change the exit code
        pass
    if signals.last() is not None and code == 0:
        # the run had finished and its output was written when the signal came
        _say(f"interrupted ({signals.signal_name(signals.last())}) after the command "
             "finished: its output above is complete")
        code = signals.exit_code(signals.last())
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):
            pass
    signals.ignore()
    os._exit(code)


def main() -> None:
    signals.install()
    from hgchan import _early

    if _early.NOTED:  # a signal while the package loaded (hgchan._early): stop now
        for signum in _early.NOTED:
            signals.received(signum)
        signals.hold()
        _say(signals.stopped_line(KeyboardInterrupt()))
        _finish(signals.code_of(KeyboardInterrupt()))
    code = 0
    try:
        from hgchan.cli import run

        run()
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
        if not isinstance(exc.code, (int, type(None))):
            _say(str(exc.code))
    except BaseException as exc:  # stopped before or after a command's own handler
        interrupt = signals.interrupt_behind(exc)
        if interrupt is None:
            raise
        signals.hold()
        _say(signals.stopped_line(interrupt))
        code = signals.code_of(interrupt)
    _finish(code)


if __name__ == "__main__":
    main()
