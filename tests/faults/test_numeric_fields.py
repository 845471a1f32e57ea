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
