"""``hgchan network send`` (hgchan.cli.network): a broadcast decoded on every receiver as
JSON, and refusals (a bad network, one text too many) as one line with exit 2. The
sender-sync options are in tests/network/test_sender_sync.py."""

from __future__ import annotations

import json

from typer.testing import CliRunner

from hgchan.cli import app


def test_cli_network_send_and_its_refusals(tmp_path):
    runner = CliRunner()
    ok = runner.invoke(app, ["network", "send", "PRR", "--scene", "star-1-4", "--json"])
    assert ok.exit_code == 0, ok.output
    data = json.loads(ok.stdout)
    assert [link["decoded_text"] for link in data["links"]] == ["PRR"] * 4
    assert all(row["locked"] for row in data["locking"])
    bad = tmp_path / "bad.toml"
    bad.write_text('Q = 40.0\ntopology = "row"\n[[gels]]\nname = "a"\nrole = "sender"\n'
                   'position = 0.0\n[[gels]]\nname = "b"\nrole = "receiver"\n'
                   'position = 0.2\n')
    res = runner.invoke(app, ["network", "send", "PRR", "--scene", str(bad)])
    assert res.exit_code == 2
    assert "gels[1].position" in res.output and "Traceback" not in res.output
    res = runner.invoke(app, ["network", "send", "PRR", "HI", "--scene", "chain-3"])
    assert res.exit_code == 2 and "one text per sender" in res.output


def test_network_set_takes_the_network_fields():
    """Issue 19: ``network send --set topology=edges`` (and reference_gap) said "unknown
    key". Now a network's own keys reach the scene: a topology change without the new
    layout is refused naming topology (one line, exit 2), reference_gap and a gel's field
    run, and a two-gel command still refuses them as unknown."""
    runner = CliRunner()
    res = runner.invoke(app, ["network", "send", "PRR", "--scene", "chain-3",
                              "--set", "topology=edges"])
    assert res.exit_code == 2 and res.output.count("\n") == 1
    assert res.output.startswith("error: topology:") and "[[edges]]" in res.output
    ok = runner.invoke(app, ["network", "send", "PRR", "--scene", "chain-3", "--json",
                             "--set", "reference_gap=50", "--set", "gels[g2].kappa=1.1"])
    assert ok.exit_code == 0, ok.output
    assert json.loads(ok.stdout)["links"][0]["decoded_text"] == "PRR"
    res = runner.invoke(app, ["send", "PRR", "--set", "reference_gap=50"])
    assert res.exit_code == 2 and "unknown key 'reference_gap'" in res.output


def test_hostile_network_options_exit_2_in_one_line():
    """Found by probing every network option: an empty --at decoded nothing and exited 0,
    'all,rx' said 'all' names no gel, a camera slower than a symbol ran (9 of 9 wrong),
    --access tdma with one sender ran as joint,
    reach --couplings 0 named the topology, and reach --set Q=5 was overwritten unsaid.
    Each is refused before anything runs: one line, exit 2, naming the field."""
    runner = CliRunner()
    for args, field in [
        (["send", "PRR", "--at", ""], "at"), (["send", "PRR", "--at", ","], "at"),
        (["send", "PRR", "--at", "rx,rx"], "at"), (["send", "PRR", "--at", "all,rx"], "at"),
        (["send", "PRR", "--set", "frame_interval=1e5"], "frame_interval"),
        (["send", "PRR", "--access", "tdma"], "access"),   # one sender: tdma is joint
        (["reach", "--lengths", "3", "--couplings", "0"], "couplings"),
        (["reach", "--lengths", "3", "--couplings", "nan"], "couplings"),
        (["reach", "--lengths", "3", "--set", "Q=5"], "set"),
        (["reach", "--lengths", "3", "--set", "topology=pool"], "set"),
    ]:
        res = runner.invoke(app, ["network", *args])
        assert res.exit_code == 2, (args, res.output)
        assert res.output.startswith(f"error: {field}:") and res.output.count("\n") == 1


def test_reach_couples_each_gap_with_the_q_it_reports():
    """reach's chains are 25 a0 apart and each gap couples with the Q of --couplings. The
    reference gap was the scene's ell, so --set ell=2.5 made every coupling ten times
    weaker than the table said: at Q = 0.01 a chain of 3 then lost PRR (5 of 9 wrong,
    measured) where it carries it without error. Now ell does not change the result."""
    runner = CliRunner()
    runs = [runner.invoke(app, ["network", "reach", "--lengths", "3", "--couplings", "0.01",
                                "--json", *extra]) for extra in ([], ["--set", "ell=2.5"])]
    assert all(r.exit_code == 0 for r in runs), [r.output for r in runs]
    chains = [json.loads(r.stdout)["chains"][0] for r in runs]
    assert chains[0]["errors"] == chains[1]["errors"]
