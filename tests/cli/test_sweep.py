"""``hgchan sweep``, ``export``, ``report`` and ``compare-protocols`` (hgchan.cli.sweep):
a sweep exported and reported, bad grids in one line; ``--receiver/--sync`` and
``--grid receiver=...``: bad values are one line naming the field and the value, exit 2,
and no results file; the receiver shows in the tables of ``sweep`` and ``export``."""

from __future__ import annotations

import json
import math
from pathlib import Path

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
    # a cell's symbol budget was capped only by int64 room (2**62): an error-free cell at
    # -n 1e12 would have run for centuries; MAX_CELL_SYMBOLS = 1e8 is ~11 CPU hours
    (["-n", "1000000000000"], ["max_symbols", "1000000000000", "1e+08"]),
    (["--max-symbols", "100000001"], ["max_symbols", "100000001", "1e+08"]),
    (["--target-errors", "100000001"], ["target_errors", "100000001", "1e+08"]),
    # one message must fit one compiled call (Ctrl-C is looked at between calls): a
    # review's kappa1 = 1000 with --batch 10000 was one call of ~1.8e10 steps, ~7 h, deaf
    # to SIGINT and SIGTERM (SIGKILL after 10 min)
    (["--grid", "kappa1=1000", "--batch", "10000", "--sample-windows", "0"],
     ["--batch", "10000", "kappa1=1000", "steps", "lower --batch"]),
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


PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def test_cli_sweep_export_report(tmp_path):
    db = tmp_path / "cli.sqlite"
    args = ["sweep", "--grid", "Q=0.01,40", "--grid", "dtau=60,120", "-n", "20",
            "--batch", "10", "-j", "1", "--results", str(db)]
    first = runner.invoke(app, args)
    assert first.exit_code == 0, first.output
    assert "4 cells computed, 0 skipped" in first.stdout
    again = runner.invoke(app, args)
    assert "0 cells computed, 4 skipped" in again.stdout

    csv_out = tmp_path / "cells.csv"
    exp = runner.invoke(app, ["export", str(db), "--csv", "-o", str(csv_out)])
    assert exp.exit_code == 0, exp.output
    lines = csv_out.read_text().splitlines()
    assert lines[0].startswith("Q,dtau,run_key,cell_key,symbols,errors")
    assert len(lines) == 5
    js = runner.invoke(app, ["export", str(db), "--json", "--ci", "clopper-pearson"])
    data = json.loads(js.stdout)
    assert len(data["cells"]) == 4 and data["runs"][0]["scene"]["Q"] == 40.0
    assert "\nQ = 40.0\n" in data["runs"][0]["scene_toml"]
    for c in data["cells"]:
        assert c["ci"] == "clopper-pearson" and c["ser_low"] <= c["ser"] <= c["ser_high"]

    plots = tmp_path / "plots"
    rep = runner.invoke(app, ["report", str(db), "--target-ser", "0.2", "--criterion",
                              "point", "--t-react", "2", "--plot-dir", str(plots), "--json"])
    assert rep.exit_code == 0, rep.output
    report = json.loads(rep.stdout)
    assert report["time_axis"] == "dtau" and len(report["rows"]) == 2
    strong = [r for r in report["rows"] if r["group"]["Q"] == 40.0][0]
    assert strong["dtau"] in (60.0, 120.0)
    assert strong["bit_rate"] == pytest.approx(math.log2(3) / strong["slot"])
    assert strong["bit_rate_per_s"] == pytest.approx(strong["bit_rate"] / 2)
    assert 0 <= strong["mutual_information"] <= strong["capacity"] + 1e-9 <= math.log2(4)
    # heatmap, SER vs dtau, rate vs Q; then an eye diagram and decision regions for each
    # of the 4 cells from its stored sample (tests/analysis/sweep/test_tallies.py)
    names = [Path(p).name for p in report["plots"]]
    assert len([n for n in names if not n.startswith(("eye_", "decisions_"))]) == 3
    assert sorted(n for n in names if n.startswith("eye_")) == sorted(
        f"eye_Q{q}_dtau{d}.png" for q in ("0.01", "40") for d in (60, 120))
    assert len([n for n in names if n.startswith("decisions_")]) == 4
    for p in report["plots"]:
        assert Path(p).read_bytes()[:8] == PNG_MAGIC
    text = runner.invoke(app, ["report", str(db)])
    assert text.exit_code == 0 and "shortest dtau" in text.stdout


def test_cli_bad_grid_is_one_line(tmp_path):
    result = runner.invoke(app, ["sweep", "--grid", "Q=logspace(1,2)", "--results",
                                 str(tmp_path / "x.sqlite")])
    assert result.exit_code == 2, result.output
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and "grid" in lines[0] and "Q=logspace(1,2)" in lines[0]
    missing = runner.invoke(app, ["report", str(tmp_path / "none.sqlite")])
    assert missing.exit_code == 2 and "no such file" in missing.stderr
    both = runner.invoke(app, ["export", str(tmp_path / "none.sqlite")])
    assert both.exit_code == 2
    bad_value = runner.invoke(app, ["sweep", "--grid", "dtau=10,-5", "--results",
                                    str(tmp_path / "y.sqlite")])
    assert bad_value.exit_code == 2 and "dtau=-5" in bad_value.stderr
    assert not (tmp_path / "y.sqlite").exists()         # nothing created for bad input


def test_cli_compare_protocols():
    result = runner.invoke(app, ["compare-protocols", "paper-ternary", "repeat3-ternary",
                                 "paper-ternary@calibrated", "-n", "27", "--json"])
    assert result.exit_code == 0, result.output
    rows = json.loads(result.stdout)["rows"]
    assert [(r["protocol"], r["decoder"]) for r in rows] == [
        ("paper-ternary", "formula"), ("repeat3-ternary", "formula"),
        ("paper-ternary", "calibrated")]
    paper, rep3, cal = rows
    assert paper["symbols_per_char"] == 3 and rep3["symbols_per_char"] == 9
    assert paper["tau_per_char"] == 750 and rep3["tau_per_char"] == 900
    assert cal["tau_per_char"] > 750                         # the preamble costs time
    assert paper["info_rate"] == pytest.approx(math.log2(27) / 750)
    assert rep3["cer"] == 0


def test_a_sample_message_that_cannot_fit_is_refused_before_any_cell(tmp_path, monkeypatch):
    """A review: under HGCHAN_MEMORY_LIMIT=500M, kappa1 = 1000 computed the cell's symbols
    on the batch path for 40 s, then its recorded sample message (--sample-windows, 100 by
    default) was refused by the budget (1.02 GiB) and the cell failed: exit 3, and "failed
    cells are retried" although a retry must fail the same way (kappa1 = 1000 with
    --batch 50 is now refused for its message's steps; kappa1 = 100 under 250M is the
    same case: the sample's receiver record, ~3e5 rows, needs ~100 MiB of the 50 MiB
    left). Now refused before any cell runs, naming --sample-windows."""
    monkeypatch.setenv("HGCHAN_MEMORY_LIMIT", "250M")
    db = tmp_path / "x.sqlite"
    result = runner.invoke(app, ["sweep", "--grid", "kappa1=100", "--grid", "dtau=250",
                                 "-n", "50", "--batch", "50", "-o", str(db)])
    assert result.exit_code == 2, result.output
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: --sample-windows"), lines
    assert "--sample-windows 0" in lines[0] and "MiB in memory" in lines[0]
