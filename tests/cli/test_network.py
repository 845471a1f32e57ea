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
