"""``hgchan compare-receivers`` and ``send --receiver/--sync`` from the command line."""

from __future__ import annotations

import json

from typer.testing import CliRunner

from hgchan.cli import app

runner = CliRunner()


def test_compare_receivers_json():
    res = runner.invoke(app, ["compare-receivers", "--set", "dtau=120", "-n", "30",
                              "--receivers", "zero-crossing,crossing-times",
                              "--decoders", "formula,viterbi", "--json"])
    assert res.exit_code == 0, res.output
    rows = json.loads(res.stdout)["rows"]
    assert [(r["receiver"], r["decoder"]) for r in rows] == [
        ("zero-crossing", "formula"), ("crossing-times", "formula"),
        ("zero-crossing", "viterbi"), ("crossing-times", "viterbi")]
    for r in rows:  # dtau = 120 is decoded without error by all (issue 12's table)
        assert r["errors"] == 0 and r["ser_low"] == 0.0 and 0 < r["ser_high"] < 0.15
        assert r["bits_per_tau"] == __import__("math").log2(3) / 120


def test_unknown_receiver_is_one_line_exit_2():
    for args in (["send", "PRR", "--receiver", "psychic"],
                 ["compare-receivers", "--receivers", "psychic"],
                 ["send", "PRR", "--sync", "telepathy"],
                 ["send", "PRR", "--sync", "preamble"]):
        res = runner.invoke(app, args)
        assert res.exit_code == 2, (args, res.output)
        lines = [ln for ln in res.output.splitlines() if ln.strip()]
        assert len(lines) == 1, (args, res.output)
        field = {"send": "receiver", "compare-receivers": "receivers"}[args[0]]
        expected = ("sync" if args[2:3] == ["--sync"] and args[3] == "telepathy" else
                    "preamble" if args[2:3] == ["--sync"] else field)
        assert expected in lines[0], (args, lines)


def test_bits_per_hour_at_the_stated_reaction_time():
    """log2(3) bits per 120 tau without errors; at t_react = 30 s a tau is 30 s, so
    3600 / (120 * 30) symbols an hour carry log2(3) bits each."""
    import math

    res = runner.invoke(app, ["compare-receivers", "--set", "dtau=120", "-n", "20",
                              "--receivers", "zero-crossing", "--decoders", "formula",
                              "--t-react", "30", "--json"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    row = data["rows"][0]
    assert data["t_react_s"] == row["t_react_s"] == 30.0
    assert row["bits_per_hour"] == __import__("pytest").approx(
        math.log2(3) * 3600 / (120 * 30), rel=1e-12)
    for bad in ("0", "-5", "nan"):
        res = runner.invoke(app, ["compare-receivers", "--t-react", bad, "-n", "3"])
        assert res.exit_code == 2, (bad, res.output)
        lines = [ln for ln in res.output.splitlines() if ln.strip()]
        assert len(lines) == 1 and "t_react" in lines[0], (bad, res.output)


def test_uncertain_threshold_outside_0_1_is_one_line_exit_2():
    for bad in ("0", "1", "1.5", "-0.2", "nan"):
        for args in (["send", "PRR", "--set", f"uncertain_below={bad}"],
                     ["compare-receivers", "-n", "3", "--set", f"uncertain_below={bad}"]):
            res = runner.invoke(app, args)
            assert res.exit_code == 2, (args, res.output)
            lines = [ln for ln in res.output.splitlines() if ln.strip()]
            assert len(lines) == 1 and "uncertain_below" in lines[0], (args, res.output)


def test_compare_receivers_counts_the_flags_against_the_sent_symbols():
    """dtau = 60 with 5 % noise: crossing-times/formula makes errors (issue 20's case);
    the shares are recomputed here from the counts, and no wrong window is left "ok"
    (0 of 124 over 1000 symbols when written)."""
    res = runner.invoke(app, ["compare-receivers", "--set", "dtau=60", "--set",
                              "measurement_noise=0.05", "-n", "60",
                              "--receivers", "crossing-times", "--decoders", "formula",
                              "--json"])
    assert res.exit_code == 0, res.output
    (row,) = json.loads(res.stdout)["rows"]
    assert row["errors"] > 0 and row["unflagged_errors"] == 0
    assert row["unflagged_error_share"] == 0.0
    assert row["flagged_right_share"] == row["flagged_right"] / row["flagged"]
    assert row["flagged"] >= row["errors"] - row["unflagged_errors"]
    assert row["uncertain_below"] == 0.2 and row["tail_slots"] == 0
    # soft capacity: at most log2(3) bits a symbol, and per tau the same over the slot
    assert 0 < row["soft_capacity"] <= __import__("math").log2(3) + 1e-9
    assert row["soft_bits_per_tau"] == row["soft_capacity"] / 60.0


def test_a_bad_flag_rule_is_one_line_exit_2(tmp_path):
    for args in (["compare-receivers", "-n", "3", "--flags", "bogus"],
                 ["sweep", "--grid", "dtau=250", "-n", "3", "--flags", "bogus",
                  "-o", str(tmp_path / "s.sqlite"), "-j", "1"]):
        res = runner.invoke(app, args)
        assert res.exit_code == 2, (args, res.output)
        lines = [ln for ln in res.output.splitlines() if ln.strip()]
        assert len(lines) == 1 and "flags" in lines[0] and "bogus" in lines[0], res.output
