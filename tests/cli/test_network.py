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
