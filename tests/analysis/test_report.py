"""The bandwidth report per receiver, on hand-built stores whose answer is known.

The cells are written directly (no channel): counts chosen so that each receiver's
shortest reliable dtau follows from the Wilson interval by hand. With 0 errors in n
symbols the Wilson 95 % upper end is z^2 / (n + z^2) (the score interval at p = 0), with
z = 1.959964:

- n = 3000: 1.279e-3, above a target of 1e-3 (the point estimate 0 is below it);
- n = 4000 and 5000: 9.59e-4 and 7.68e-4, below it;
- 2 errors in 100: the estimate alone, 0.02, is above it.
"""

from __future__ import annotations

import math

import pytest
from typer.testing import CliRunner

from hgchan.analysis.report import build_report
from hgchan.analysis.store import ResultStore
from hgchan.analysis.sweep import SweepSettings
from hgchan.cli import app
from hgchan.protocols import load_protocol
from hgchan.scenes import load_scene

Z = 1.959964
SCENE = load_scene("paper-send-signal")
PROTOCOL = load_protocol("paper-ternary")          # radix 3, guard 0
#: (receiver, dtau) -> (errors, symbols)
COUNTS = {
    ("zero-crossing", 40.0): (2, 100), ("zero-crossing", 60.0): (0, 3000),
    ("zero-crossing", 120.0): (0, 4000),
    ("crossing-times", 40.0): (2, 100), ("crossing-times", 60.0): (0, 4000),
    ("crossing-times", 120.0): (0, 5000),
    # a lucky short dtau behind a failing longer one does not count
    ("hilbert", 40.0): (0, 4000), ("hilbert", 60.0): (2, 100), ("hilbert", 120.0): (0, 4000),
    ("pll", 40.0): (2, 100), ("pll", 60.0): (2, 100), ("pll", 120.0): (2, 100),
}
BATCH = 50


def _record(errors: int, symbols: int) -> dict:
    """Counts of a cell: symbols spread evenly over the three levels, errors as erasures
    of level 0 (confusion columns: decided 0, 1, 2, erased)."""
    rows = [symbols // 3 + (1 if i < symbols % 3 else 0) for i in range(3)]
    confusion = [[rows[i] if j == i else 0 for j in range(4)] for i in range(3)]
    confusion[0][0] -= errors
    confusion[0][3] = errors
    return {"symbols": symbols, "errors": errors, "erasures": errors,
            "bit_errors": 2 * errors, "bits": 2 * symbols,
            "messages": math.ceil(symbols / BATCH), "noise_seeds": 0,
            "strain_n": symbols - errors, "strain_err_mean": 0.01, "strain_err_std": 0.01,
            "mean_period": 56.6, "confusion": confusion, "wall_time": 1.0, "worker": "test"}


def _store(path, settings: SweepSettings, counts: dict) -> ResultStore:
    receivers = list(dict.fromkeys(r for r, _ in counts))
    grid = [{"name": "receiver", "target": "settings", "key": "receiver",
             "values": receivers, "item": "receiver=" + ",".join(receivers)},
            {"name": "dtau", "target": "protocol", "key": "dtau",
             "values": [40.0, 60.0, 120.0], "item": "dtau=40,60,120"}]
    store = ResultStore(path)
    store.register_run("run", {
        "hgchan_version": "test", "scene_name": SCENE.name, "protocol_name": PROTOCOL.name,
        "scene_toml": "", "scene": SCENE.model_dump(), "protocol_toml": "",
        "protocol": PROTOCOL.model_dump(), "settings": settings.to_dict(), "grid": grid,
        "command": "test"})
    for (receiver, dtau), (errors, symbols) in counts.items():
        params = {"receiver": receiver, "dtau": dtau}
        store.write_cell("run", repr(params), params, _record(errors, symbols))
    return store


def test_record_confusion_is_what_it_says():
    rec = _record(2, 100)
    assert sum(map(sum, rec["confusion"])) == 100
    assert rec["confusion"][0] == [32, 0, 0, 2] and rec["confusion"][2] == [0, 0, 33, 0]


def test_wilson_upper_ends_of_the_docstring():
    from hgchan.analysis.statistics import binomial_interval

    for n, upper in ((3000, 1.279e-3), (4000, 9.59e-4), (5000, 7.68e-4)):
        assert Z**2 / (n + Z**2) == pytest.approx(upper, rel=1e-3)
        assert binomial_interval(0, n, "wilson", 0.95).high == pytest.approx(
            Z**2 / (n + Z**2), rel=1e-6)


def test_one_row_per_receiver_at_its_shortest_reliable_dtau(tmp_path):
    with _store(tmp_path / "r.sqlite", SweepSettings(), COUNTS) as store:
        rep = build_report(store, "run", target_ser=1e-3)
        point = build_report(store, "run", target_ser=1e-3, criterion="point")
    rows = {r.group["receiver"]: r for r in rep.rows}
    # in the order of the grid axis (COUNTS), not alphabetical
    assert list(rows) == ["zero-crossing", "crossing-times", "hilbert", "pll"]
    assert all(set(r.group) == {"receiver"} for r in rep.rows)
    expect = {"zero-crossing": 120.0, "crossing-times": 60.0, "hilbert": 120.0}
    for name, dtau in expect.items():
        assert rows[name].dtau == dtau
        # guard 0, no preamble (formula decoder, sync known): slot = dtau
        assert rows[name].bit_rate == pytest.approx(math.log2(3) / dtau, rel=1e-12)
        assert rows[name].bits_per_period == pytest.approx(math.log2(3) / dtau * 56.6)
    assert rows["pll"].dtau is None and "no dtau up to 120" in rows["pll"].note
    assert rep.settings == {"decoder": "formula", "sync": "known"}
    # the point estimate of 0 errors in 3000 meets the target: zero-crossing at 60
    assert {r.group["receiver"]: r.dtau for r in point.rows}["zero-crossing"] == 60.0


def test_a_preamble_sent_with_every_message_lengthens_the_slot(tmp_path):
    # sync = preamble with the template decoder: each message of 50 symbols also sends
    # its preamble, the linear de Bruijn sequence of order 2 over 3 levels (3^2 + 1 = 10
    # symbols) twice: 20 slots per 50 symbols
    settings = SweepSettings(decoder="template", sync="preamble", batch=BATCH)
    counts = {k: v for k, v in COUNTS.items() if k[0] == "crossing-times"}
    with _store(tmp_path / "p.sqlite", settings, counts) as store:
        rep = build_report(store, "run", target_ser=1e-3)
    (row,) = rep.rows
    assert row.dtau == 60.0
    assert row.slot == pytest.approx(60.0 * (1 + 20 * 80 / 4000))
    assert rep.settings == {"decoder": "template", "sync": "preamble"}


def test_cli_report_has_a_receiver_column(tmp_path):
    with _store(tmp_path / "c.sqlite", SweepSettings(), COUNTS):
        pass
    result = CliRunner().invoke(app, ["report", str(tmp_path / "c.sqlite"),
                                      "--target-ser", "1e-3"])
    assert result.exit_code == 0, result.output
    lines = result.stdout.splitlines()
    assert "receiver" in lines[2] and "decoder formula, sync known" in result.stdout
    row = next(line for line in lines if "crossing-times" in line)
    assert "│   60 │ 4000 │" in row


# ------------------------------------------------- flags, soft capacity, tail (schema 5)

def test_viterbi_tail_slot_is_counted_below_two_periods(tmp_path):
    """viterbi sends its preamble (the de Bruijn sequence of order 2 over 3 levels twice:
    20 slots) with every message, and one tail slot when dtau is below two
    strong-coupling periods of the lowest level (2 x 52.2 = 104 tau for
    paper-send-signal: formula period at E = 0): at dtau 60, 21 extra slots per message
    of 50 symbols; at 120 only the 20 of the preamble."""
    settings = SweepSettings(decoder="viterbi", receiver="crossing-times", batch=BATCH)
    counts = {k: v for k, v in COUNTS.items() if k[0] == "crossing-times"}
    with _store(tmp_path / "v.sqlite", settings, counts) as store:
        rep = build_report(store, "run", target_ser=1e-3)
        cells = {c["dtau"]: c for c in rep.cells}
    (row,) = rep.rows
    assert row.dtau == 60.0 and (row.preamble_slots, row.tail_slots) == (20, 1)
    assert row.slot == pytest.approx(60.0 * (1 + 21 * 80 / 4000))
    assert row.bit_rate == pytest.approx(math.log2(3) / (60.0 * (1 + 21 * 80 / 4000)))
    assert cells[120.0]["slot"] == pytest.approx(120.0 * (1 + 20 * 100 / 5000))


def _flagged_record(errors: int, symbols: int, flags: tuple, soft) -> dict:
    rec = _record(errors, symbols)
    rec.update(zip(("flag_windows", "flagged", "unflagged_errors", "flagged_right"), flags))
    rec["soft"] = soft
    return rec


def test_report_shows_flag_shares_and_soft_capacity(tmp_path):
    """A cell of 3000 symbols, 30 wrong: 27 of them flagged (3 unflagged: 10 %), 60
    flagged windows of which 33 right (55 %); its soft histogram holds every level on a
    cell of its own, so the soft capacity is log2 3 exactly (Blahut-Arimoto of the
    identity)."""
    from hgchan.analysis.capacity import SoftHistogram

    soft = SoftHistogram.around([30.0, 40.0, 50.0], 3)
    soft.add([0] * 1000 + [1] * 1000 + [2] * 1000, [50.0] * 1000 + [40.0] * 1000
             + [30.0] * 1000)
    counts = {("crossing-times", 60.0): (30, 3000)}
    with _store(tmp_path / "f.sqlite", SweepSettings(), {}) as store:
        params = {"receiver": "crossing-times", "dtau": 60.0}
        store.write_cell("run", repr(params), params, _flagged_record(
            *counts[("crossing-times", 60.0)], (3000, 60, 3, 33), soft.to_record()))
        rep = build_report(store, "run", target_ser=0.5)
    (row,) = rep.rows
    assert (row.flag_windows, row.unflagged_errors, row.flagged_right) == (3000, 3, 33)
    assert row.unflagged_error_share == pytest.approx(3 / 30)
    assert row.flagged_right_share == pytest.approx(33 / 60)
    assert row.soft_capacity == pytest.approx(math.log2(3), abs=1e-6)
    assert row.soft_capacity_rate == pytest.approx(math.log2(3) / 60.0, abs=1e-6)
    assert row.rate_to_soft_capacity == pytest.approx(1.0, abs=1e-5)  # both log2(3)/60
    result = CliRunner().invoke(app, ["report", str(tmp_path / "f.sqlite"),
                                      "--target-ser", "0.5"])
    assert result.exit_code == 0, result.output
    line = next(x for x in result.stdout.splitlines() if "crossing-times" in x)
    assert "3 (10 %)" in line and "33 (55 %)" in line and "1.585" in line


def test_a_file_before_schema_5_reports_with_dashes(tmp_path):
    """An old results file (cells without the flag and soft columns, user_version 4)
    reports; the new columns are '-'."""
    import sqlite3

    path = tmp_path / "old.sqlite"
    with _store(path, SweepSettings(), COUNTS):
        pass
    with sqlite3.connect(path) as conn:
        for col in ("flag_windows", "flagged", "unflagged_errors", "flagged_right",
                    "soft_json"):
            conn.execute(f"ALTER TABLE cells DROP COLUMN {col}")
        conn.execute("PRAGMA user_version = 4")
    with ResultStore(path, create=False) as store:
        rep = build_report(store, "run", target_ser=1e-3)
    row = next(r for r in rep.rows if r.group["receiver"] == "crossing-times")
    assert row.dtau == 60.0
    assert row.unflagged_errors is None and row.soft_capacity is None
    result = CliRunner().invoke(app, ["report", str(path), "--target-ser", "1e-3"])
    assert result.exit_code == 0, result.output
    line = next(x for x in result.stdout.splitlines() if "crossing-times" in x)
    assert line.replace(" ", "").endswith("│-│-│-│-│-│")  # the five new columns
