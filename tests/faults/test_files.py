"""Garbage and foreign files wherever ``hgchan`` reads one (issue 10, items 7 and 8).

Scene and protocol files (TOML) and results files (SQLite) that are binary, UTF-16,
empty, a directory, or another program's valid file must give exit 0 or 2, never 1 or a
traceback; with exit 2 the first stderr line names what was read (``scene``, ``protocol``,
``results``). The cases run as real processes (the ``run_many`` fork driver).
"""

from __future__ import annotations

import json

import sqlite3
import stat

import pytest

#: ``(kind, writer)``: a file of each kind (``None`` = a directory)
GARBAGE = {
    "binary": b"\x00\x9c\xff\xfe\x01garbage\x80\x81",
    "utf16": 'name = "x"\nQ = 3.0\n'.encode("utf-16"),
    "utf16-no-bom": 'name = "x"\n'.encode("utf-16-le"),
    "latin1": 'name = "Pr\xfcfung"\n'.encode("latin-1"),
    "empty": b"",
    "not-toml": b"{ this is json: 1 }\n",
    "foreign-toml": b'[project]\nname = "foo"\n',
    "nul": b'name = "a\x00b"\n',
}
#: kinds that are a valid (empty) input rather than a bad one
MAY_PASS = {"empty"}

TINY_SWEEP = ["--grid", "dtau=60", "-n", "2", "--batch", "2", "-j", "1", "--no-progress"]


def make(tmp_path, kind, suffix=".toml"):
    path = tmp_path / f"{kind}{suffix}"
    if kind == "dir":
        path.mkdir()
    else:
        path.write_bytes(GARBAGE[kind])
    return path


def check(results, cases, field):
    bad = []
    for (code, _, err), case in zip(results, cases):
        kind = case[-1]
        lines = err.strip().splitlines()
        ok = (code == 2 and lines and field in lines[0] and "Traceback" not in err
              and "internal error" not in err) or (code == 0 and kind in MAY_PASS)
        if not ok:
            bad.append(f"{' '.join(map(str, case[:-1]))} ({kind}): exit {code}: "
                       f"{err.strip()[:300]}")
    assert not bad, "\n".join(bad)


def scene_cases(tmp_path, kinds, commands):
    cases = []
    for kind in kinds:
        path = make(tmp_path, kind)
        for cmd in commands:
            cases.append([*cmd(path), kind])
    return cases


SCENE_COMMANDS = {
    "scenes-show": lambda p: ["scenes", "show", p],
    "send": lambda p: ["send", "A", "--scene", p],
    "simulate": lambda p: ["simulate", "--duration", "50", "--scene", p],
    "sweep": lambda p: ["sweep", *TINY_SWEEP, "--scene", p, "-o", p.parent / "s.sqlite"],
    "accuracy": lambda p: ["accuracy", "--scene", p],
    "compare": lambda p: ["compare", "--scene", p],
    "compare-protocols": lambda p: ["compare-protocols", "paper-ternary", "-n", "3",
                                    "--scene", p],
    "analyze-spectrum": lambda p: ["analyze", "spectrum", "--scene", p],
}
PROTOCOL_COMMANDS = {
    "protocols-show": lambda p: ["protocols", "show", p],
    "accuracy": lambda p: ["accuracy", "--protocol", p],
    "send": lambda p: ["send", "A", "--protocol", p],
    "sweep": lambda p: ["sweep", *TINY_SWEEP, "--protocol", p, "-o", p.parent / "p.sqlite"],
    "compare-protocols": lambda p: ["compare-protocols", p, "-n", "3"],
}
BAD_KINDS = [k for k in GARBAGE if k not in MAY_PASS] + ["dir"]


def run_cases(hgchan, cases):
    return hgchan.run_many([c[:-1] for c in cases])


def test_every_kind_of_bad_scene_file_on_one_command(hgchan, tmp_path):
    cases = scene_cases(tmp_path, BAD_KINDS, [SCENE_COMMANDS["scenes-show"]])
    check(run_cases(hgchan, cases), cases, "scene")


def test_every_command_reading_a_scene_refuses_a_utf16_one(hgchan, tmp_path):
    cases = scene_cases(tmp_path, ["utf16"], SCENE_COMMANDS.values())
    check(run_cases(hgchan, cases), cases, "scene")


def test_every_kind_of_bad_protocol_file_on_one_command(hgchan, tmp_path):
    kinds = [k for k in BAD_KINDS if k != "dir"]  # a directory: "no such protocol"
    cases = scene_cases(tmp_path, kinds, [PROTOCOL_COMMANDS["send"]])
    check(run_cases(hgchan, cases), cases, "protocol")


def test_every_command_reading_a_protocol_refuses_a_utf16_one(hgchan, tmp_path):
    cases = scene_cases(tmp_path, ["utf16"], PROTOCOL_COMMANDS.values())
    check(run_cases(hgchan, cases), cases, "protocol")


@pytest.mark.slow
def test_every_bad_file_on_every_command(hgchan, tmp_path):
    cases = scene_cases(tmp_path, BAD_KINDS, SCENE_COMMANDS.values())
    check(run_cases(hgchan, cases), cases, "scene")
    (tmp_path / "p").mkdir()
    cases = scene_cases(tmp_path / "p", [k for k in BAD_KINDS if k != "dir"],
                        PROTOCOL_COMMANDS.values())
    check(run_cases(hgchan, cases), cases, "protocol")


# --------------------------------------------------------------------------- results files

def foreign_sqlite(path, tables):
    with sqlite3.connect(path) as conn:
        for sql in tables:
            conn.execute(sql)


RESULTS_KINDS = ["binary", "utf16", "not-toml", "dir", "foreign-cells", "foreign-runs",
                 "other-app", "empty"]


def make_results(tmp_path, kind):
    if kind in GARBAGE or kind == "dir":
        return make(tmp_path, kind, ".sqlite")
    path = tmp_path / f"{kind}.sqlite"
    foreign_sqlite(path, {
        "foreign-cells": ["CREATE TABLE cells (x INTEGER, y TEXT)",
                          "CREATE TABLE runs (run_key TEXT)"],
        "foreign-runs": ["CREATE TABLE runs (a, b)"],
        "other-app": ["CREATE TABLE users (id INTEGER PRIMARY KEY, name TEXT)"],
    }[kind])
    return path


def test_bad_results_files_on_export_report_and_sweep(hgchan, tmp_path):
    cases, before = [], {}
    for kind in RESULTS_KINDS:
        path = make_results(tmp_path, kind)
        if path.is_file():
            before[path] = path.read_bytes()
        cases += [["export", "--csv", path, kind], ["report", path, kind]]
        if kind != "empty":  # an empty file is an empty database: the sweep fills it
            cases.append(["sweep", *TINY_SWEEP, "-o", path, kind])
    check(run_cases(hgchan, cases), cases, "results")
    for path, data in before.items():   # a refused file is left as it was
        if "empty" not in path.name:
            assert path.read_bytes() == data, f"{path.name} was changed"


def test_results_in_a_read_only_directory_can_be_exported_and_reported(hgchan, tmp_path):
    import os

    folder = tmp_path / "ro"
    folder.mkdir()
    db = folder / "r.sqlite"
    made = hgchan.run("sweep", *TINY_SWEEP, "--grid", "Q=1,40", "-o", db)
    assert made.returncode == 0, made.stderr
    assert sorted(p.name for p in folder.iterdir()) == ["r.sqlite"]  # WAL checkpointed
    folder.chmod(stat.S_IRUSR | stat.S_IXUSR)
    db.chmod(stat.S_IRUSR)
    try:
        export, report = hgchan.run_many([["export", "--csv", db], ["report", db]])
        assert export[0] == 0, export[2]
        assert len(export[1].strip().splitlines()) == 1 + 2      # header + two cells
        assert report[0] == 0, report[2]
        if os.geteuid() != 0:  # root may write anywhere: SQLite then makes its -shm
            assert sorted(p.name for p in folder.iterdir()) == ["r.sqlite"]
    finally:
        folder.chmod(stat.S_IRWXU)
        db.chmod(stat.S_IRUSR | stat.S_IWUSR)


def test_an_empty_scene_file_is_a_one_line_notice(hgchan, tmp_path):
    """Issue 10, item 11: an empty scene file ran silently on all defaults. It still runs
    (an empty TOML table is a valid scene: every field at its default, exit 0) and says
    so in one line; the decoded result is that of the default-valued scene."""
    empty = tmp_path / "empty.toml"
    empty.write_text("# nothing but a comment\n")
    code, out, err = hgchan.run_many([["send", "A", "--scene", str(empty), "--json"]],
                                     warm=["send", "A"])[0]
    assert code == 0, err
    assert err.strip().splitlines() == [f"scene file {empty} is empty: all defaults"]
    assert json.loads(out)["decoded_text"] == "A"
