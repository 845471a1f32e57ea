"""A clean run writes nothing on stderr (issue 10, item 11: "every full-model run prints a
stray blank line on stderr"; ``send PRR`` and ``send --json`` did too, whenever the run
lasted long enough to start the progress bar).

Real ``hgchan`` processes with stderr a file (not a terminal), as in a pipe or a log; the
kernels are loaded once before (``warm``), so no "compiling ..." notice is expected.
"""

from __future__ import annotations

import json

CLEAN = [
    ["send", "PRR"],
    ["send", "PRR", "--json"],
    ["simulate", "--duration", "300"],
    ["simulate", "--duration", "300", "--json"],
    # long enough (about a second of integration) that the progress bar surely starts:
    # the case the stray newline came from
    ["simulate", "--duration", "200000"],
]


def test_clean_runs_leave_stderr_empty(hgchan):
    results = hgchan.run_many(CLEAN, timeout=120, warm=["send", "A"])
    for args, (code, out, err) in zip(CLEAN, results):
        assert code == 0, (args, err)
        assert err == "", (args, err)
        assert out.strip(), args
        if "--json" in args:
            json.loads(out)  # stdout is the JSON object and nothing else
