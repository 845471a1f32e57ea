"""``hgchan sweep --receiver/--sync`` and ``--grid receiver=...``: bad values are one line
naming the field and the value, exit 2, and no results file; the receiver shows in the
tables of ``sweep`` and ``export``."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from hgchan.analysis.store import ResultStore
from hgchan.cli import app

runner = CliRunner()


@pytest.mark.parametrize("args, needles", [
    (["--grid", "receiver=zero-crossing,nope"], ["grid", "receiver", "'nope'"]),
    (["--grid", "sync=known,later"], ["grid", "sync", "'later'"]),
    (["--receiver", "nope"], ["receiver", "'nope'"]),
    (["--sync", "later"], ["sync", "'later'"]),
    # paper-ternary's preamble 0, 1, 2 is too short to synchronise
    (["--grid", "sync=known,preamble"], ["sync", "preamble", "too short"]),
])
def test_bad_settings_are_one_line_and_exit_2(tmp_path, args, needles):
    db = tmp_path / "x.sqlite"
    result = runner.invoke(app, ["sweep", *args, "--grid", "dtau=60", "-o", str(db)])
    assert result.exit_code == 2, result.output
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, lines
    for needle in needles:
        assert needle in lines[0]
    assert not db.exists()


def test_receiver_option_and_axis_in_the_tables(tmp_path):
    db = tmp_path / "r.sqlite"
    one = runner.invoke(app, ["sweep", "--receiver", "crossing-times", "--grid", "Q=40",
                              "--grid", "dtau=120", "-n", "10", "--batch", "10", "-j", "1",
                              "-o", str(db), "--json"])
    assert one.exit_code == 0, one.output
    with ResultStore(db, create=False) as store:
        (run,) = store.runs()
        assert run["settings"]["receiver"] == "crossing-times"
    axis = runner.invoke(app, ["sweep", "--grid", "receiver=zero-crossing,crossing-times",
                               "--grid", "dtau=120", "-n", "10", "--batch", "10", "-j", "1",
                               "-o", str(db)])
    assert axis.exit_code == 0, axis.output
    assert "formula decoder, sync known" in axis.stdout
    header = next(line for line in axis.stdout.splitlines() if "receiver" in line
                  and "dtau" in line)
    assert header.split("┃")[1].strip() == "receiver"
    exported = runner.invoke(app, ["export", str(db), "--json"])
    cells = json.loads(exported.stdout)["cells"]
    assert sorted(c.get("receiver", "-") for c in cells) == [
        "-", "crossing-times", "zero-crossing"]
    csv = runner.invoke(app, ["export", str(db), "--csv"]).stdout.splitlines()
    assert csv[0].startswith("Q,dtau,receiver,")
