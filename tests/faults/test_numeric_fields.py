"""Every numeric scene and protocol field through ``--set`` at NaN, +-inf, 0, negative,
huge and wrong-type values (issue 10, "every numeric field at NaN, +-inf, 0, negative,
huge and wrong-type values"; items 7 and 11).

Each case is a real ``hgchan send`` process; it must exit 0 (the value is accepted and the
message runs) or 2, never 1 or a traceback, and with exit 2 stderr is ONE line naming the
field. Exit 3 (a numerical failure) is allowed only for the cases listed in
:data:`EXIT_3_KNOWN`, values the scene accepts but the integrator cannot finish yet (the
step limit: issue 10 items 4 and 11, the lead's); they are reported, not hidden.
"""

from __future__ import annotations

import pytest

from hgchan.protocols import Protocol
from hgchan.scenes import Scene

#: TOML literals of --set (``abc`` parses as the plain string "abc")
VALUES = ["nan", "inf", "-inf", "0", "-1", "1e300", "99999999999999999999999", "abc",
          "[1, 2]", "true"]


def numeric_fields(model):
    out = []
    for name, info in model.model_fields.items():
        kind = info.annotation
        if kind in (int, float) or str(kind) in ("float | None", "typing.Optional[float]") \
                or name == "levels":
            out.append(name)
    return out


SCENE_FIELDS = numeric_fields(Scene)
PROTOCOL_FIELDS = numeric_fields(Protocol)
#: accepted values the channel cannot finish yet (see the module docstring)
EXIT_3_KNOWN: set[tuple[str, str]] = set()


def cases(fields, target, values):
    return [(f, v, ["send", "A", "--set", f"{target}.{f}={v}"]) for f in fields
            for v in values]


def run_and_check(hgchan, all_cases):
    results = hgchan.run_many([c for _, _, c in all_cases], timeout=60,
                              warm=["send", "A"])
    bad, known = [], []
    for (field, value, _), (code, _, err) in zip(all_cases, results):
        lines = err.strip().splitlines()
        if code == 3 and (field, value) in EXIT_3_KNOWN:
            known.append(f"{field}={value}")
            continue
        ok = (code == 0 and "Traceback" not in err) or (
            code == 2 and len(lines) == 1 and field in lines[0])
        if not ok:
            bad.append(f"--set {field}={value}: exit {code}: {err.strip()[:200]}")
    assert not bad, "\n".join(bad)
    return known


def test_field_lists_are_complete():
    assert {"A", "B", "Q", "E", "m", "seed", "chemical_noise"} <= set(SCENE_FIELDS)
    assert {"dtau", "guard", "radix", "levels"} <= set(PROTOCOL_FIELDS)


def test_every_scene_field_at_hostile_values(hgchan):
    run_and_check(hgchan, cases(SCENE_FIELDS, "scene", VALUES))


def test_every_protocol_field_at_hostile_values(hgchan):
    run_and_check(hgchan, cases(PROTOCOL_FIELDS, "protocol", VALUES))


# --------------------------------------------------------------------------- CLI options

#: a cheap run of each command; an option under test replaces the one given here
COMMANDS = {
    "locking": ["analyze", "locking", "--n", "2", "--q-min", "0.01", "--q-max", "0.02",
                "--duration", "300"],
    "spectrum": ["analyze", "spectrum", "--q", "0", "--no-scene", "--duration", "300"],
    "stability": ["analyze", "stability", "--n", "2", "--q-min", "0.01", "--q-max", "0.02",
                  "--no-simulate", "--no-scene"],
    "simulate": ["simulate", "--duration", "300"],
    "simulate-full": ["simulate", "--model", "full", "--duration", "20"],
    "compare": ["compare", "--duration", "50"],
    "send": ["send", "A"],
    "sweep": ["sweep", "--grid", "dtau=60", "-n", "2", "--batch", "2", "-j", "1",
              "--no-progress", "-o", "s.sqlite"],
    "compare-protocols": ["compare-protocols", "paper-ternary", "-n", "3", "--batch", "3"],
    "compare-receivers": ["compare-receivers", "-n", "3"],
}
HUGE_INT = "99999999999999999999999"  # above 2**63
OPTION_VALUES = ["nan", "inf", "-inf", "0", "-1", "1e300", HUGE_INT, "abc"]
#: (command, option) -> the values of OPTION_VALUES that are legitimate (exit 0), and why;
#: every other value must be refused: exit 2, one line naming the option
OPTIONS = {
    ("locking", "--tol"): set(),         # (0, 0.5]: above 0.5 every ratio is "on a plateau"
    ("locking", "--duration"): set(),    # (0, MAX_DURATION = 1e9]
    ("locking", "--settle"): {"0"},      # [0, duration): 0 leaves nothing out
    ("locking", "--rtol"): set(),        # (0, 1), as the channels
    ("spectrum", "--peaks"): {HUGE_INT},  # >= 1; more than the spectrum has lists them all
    ("spectrum", "--duration"): set(),
    ("spectrum", "--settle"): {"0"},
    ("spectrum", "--rtol"): set(),
    ("stability", "--rtol"): set(),
    ("stability", "--sim-tol"): set(),   # (0, 0.5]: a relative bisection tolerance
    ("stability", "--duration"): set(),  # (0, MAX_DURATION = 1e9]
    ("stability", "--q-max"): set(),     # (q-min, MAX_Q = 1e6]
    ("simulate-full", "--cells"): set(),  # [8, 5000], checked before anything is said
    ("simulate", "--duration"): set(),
    ("simulate", "--settle"): {"0"},
    ("simulate", "--strain"): {"0"},     # [0, 1): E = 0 is the uncompressed gel
    ("simulate", "--rtol"): set(),
    ("compare", "--duration"): set(),
    ("send", "--rtol"): set(),
    # a cell stops at --target-errors (100), which dtau = 60 reaches in a few messages
    ("sweep", "--symbols"): set(),       # [1, MAX_CELL_SYMBOLS = 10**8]: ~11 CPU hours
    ("sweep", "--batch"): {HUGE_INT},    # a message is at most the cell's symbols
    ("sweep", "--seed"): {"0"},          # [0, 2**63): numba's int64
    ("sweep", "--rtol"): set(),
    ("sweep", "--target-errors"): set(),  # [1, MAX_CELL_SYMBOLS = 10**8]
    ("sweep", "--noise-seeds"): set(),    # [1, MAX_NOISE_SEEDS = 10**4]
    ("sweep", "--chunk-symbols"): {HUGE_INT},  # >= 1; a chunk larger than the cell: one
    ("sweep", "--sample-windows"): {"0", HUGE_INT},  # >= 0; 0: no sample, more: all
    ("compare-protocols", "--symbols"): set(),  # [1, MAX_SYMBOLS = 10**7]
    ("compare-protocols", "--batch"): {HUGE_INT},
    ("compare-protocols", "--seed"): {"0"},
    ("compare-protocols", "--rtol"): set(),
    ("compare-receivers", "--symbols"): set(),
    ("compare-receivers", "--seed"): {"0"},
}


def with_option(args, option, value):
    """``args`` with ``option`` set to ``value`` (replacing it, or its short alias)."""
    out, skip = [], False
    aliases = {"--symbols": "-n"}
    for k, token in enumerate(args):
        if skip:
            skip = False
            continue
        if token in (option, aliases.get(option)):
            skip = True
            continue
        out.append(token)
    return [*out, f"{option}={value}"]


@pytest.mark.slow  # ~55 s: every command option at every hostile value
def test_command_options_at_hostile_values(hgchan, tmp_path):
    """Issue 10, item 11 ("--tol -1 and --peaks -3 are accepted"; "locking --duration 0
    blames settle"): every numeric option at each value of OPTION_VALUES."""
    all_cases = [(cmd, opt, v, with_option(COMMANDS[cmd], opt, v))
                 for (cmd, opt) in OPTIONS for v in OPTION_VALUES]
    results = hgchan.run_many([c for *_, c in all_cases], timeout=60, cwd=tmp_path,
                              warm=["send", "A"])
    bad = []
    for (cmd, opt, value, args), (code, _, err) in zip(all_cases, results):
        lines = err.strip().splitlines()
        if value in OPTIONS[cmd, opt]:
            ok = code == 0 and "Traceback" not in err
        else:  # one line naming the option (not another one: "settle") and the value
            line = lines[0] if len(lines) == 1 else ""
            quoted = value in line or (value != "abc" and repr(float(value)) in line)
            named = opt.lstrip("-") in line or opt.lstrip("-").replace("-", "_") in line
            ok = code == 2 and named and quoted and (
                opt == "--settle" or "settle" not in line)
        if not ok:
            bad.append(f"{' '.join(args)}: exit {code}: {err.strip()[:200]}")
    assert not bad, "\n".join(bad)
