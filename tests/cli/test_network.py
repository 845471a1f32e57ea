"""``hgchan network send`` (hgchan.cli.network): a broadcast decoded on every receiver as
JSON, and refusals (a bad network, one text too many) as one line with exit 2. The
sender-sync options are in tests/network/test_sender_sync.py."""

from __future__ import annotations

import json

import numpy as np
import pytest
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


def _gel(errors, statuses, periods, hops):
    """A stand-in for a GelLink: what reach_record reads."""
    from types import SimpleNamespace

    return SimpleNamespace(symbol_errors=errors, statuses=statuses, hops=hops,
                           sent=np.zeros(len(statuses), dtype=int),
                           reference_periods=np.array(periods))


def test_reach_does_not_count_a_gel_it_cannot_vouch_for():
    """The rule (reach_record's docstring): reached = no symbol error, the levels told
    apart (learned periods at least LEVEL_SEPARATION = 0.01 apart in log T, the run's
    warning otherwise) and at least one decision "ok". At N = 3, Q = 0.004 the middle gel
    decoded PRR's 9 symbols right with every one "uncertain" and its levels closer than
    that, and counted as reached (README's `network reach`, "0* 1*, reach 1 of 2")."""
    from hgchan.cli.network import reach_record

    apart, close = [30.0, 40.0, 55.0], [40.0, 40.2, 55.0]  # log gaps 0.29 and 0.005
    ok3, flagged3 = ["ok"] * 3, ["uncertain"] * 3
    rec = reach_record([_gel(0, flagged3, close, 1), _gel(1, flagged3, close, 2)])
    assert rec["reach"] == 0 and rec["reached"] == [False, False]
    assert rec["indistinct"] == [True, True] and rec["flagged"] == [3, 3]
    # each condition alone keeps a gel out; one "ok" decision of three is enough
    for gel in (_gel(0, flagged3, apart, 1), _gel(0, ok3, close, 1), _gel(1, ok3, apart, 1)):
        assert reach_record([gel])["reach"] == 0
    some = ["uncertain", "ok", "inconsistent"]
    rec = reach_record([_gel(0, ok3, apart, 2), _gel(0, some, apart, 1),
                        _gel(0, flagged3, apart, 3)])
    assert rec["reached"] == [True, True, False] and rec["reach"] == 2  # in order of hops
    assert rec["decisions"] == [3, 3, 3] and rec["errors"] == [0, 0, 0]


def test_reach_names_its_chain_in_the_progress_and_on_ctrl_c(monkeypatch):
    """Each chain's progress bar is labelled with N and Q (a chain of 64 gels ran 21 s
    without a word), and a Ctrl-C says which chain it stopped at: the channel's own line
    names only scene 'custom'. The run is replaced by one that stops as a Ctrl-C inside
    the integrator does (Interrupted with the channel's line, exit 130)."""
    import hgchan.cli.common as common
    import hgchan.network.link as link
    from hgchan.errors import Interrupted

    given = []
    monkeypatch.setattr(common, "progress_callback", lambda label: label)

    def stopped(*args, progress=None, **kwargs):
        given.append(progress)
        raise Interrupted("interrupted (SIGINT) at tau = 50 of 900 (scene 'custom', 0.5 s)",
                          130)

    monkeypatch.setattr(link, "send_network", stopped)
    res = CliRunner().invoke(app, ["network", "reach", "--lengths", "5,3",
                                   "--couplings", "0.004,40"])
    assert given == ["chain 1 of 4: N = 5, Q = 0.004"]  # the bar's label
    assert "simulating" not in res.output  # no terminal: the status line is not written
    assert res.exit_code == 130 and res.output.count("\n") == 1
    assert res.output.startswith("interrupted (SIGINT) at tau = 50 of 900")
    assert "in reach, at chain 1 of 4: N = 5, Q = 0.004; 0 of 4 chains done" in res.output


def test_reach_says_what_each_chain_does_on_a_terminal(monkeypatch):
    """On a terminal each chain gets one status line before it runs: the progress bar
    covers the simulation only, and a 64-gel chain then decoded for 22 s (measured at
    load 4.6) with nothing on the screen."""
    import io

    from rich.console import Console

    import hgchan.cli.network as network
    import hgchan.network.link as link
    from hgchan.errors import Interrupted

    screen = io.StringIO()
    terminal = Console(file=screen, force_terminal=True, width=200, color_system=None,
                       highlight=False)
    monkeypatch.setattr(network, "console", lambda **kw: terminal)

    def stopped(*args, **kwargs):
        raise Interrupted("interrupted (SIGINT) at tau = 1 of 9 (scene 'custom', 0.1 s)", 130)

    monkeypatch.setattr(link, "send_network", stopped)
    CliRunner().invoke(app, ["network", "reach", "--lengths", "64", "--couplings", "0.003"])
    assert "chain 1 of 1: N = 64, Q = 0.003: simulating 64 gels, then decoding at 63" in (
        " ".join(screen.getvalue().split()))


@pytest.mark.slow
def test_readmes_weak_chain_is_not_reached():
    """README's `network reach --couplings 40,0.006,0.004` at N = 3, Q = 0.004 (measured
    2026-12-24): the middle gel decodes PRR's 9 symbols right, every one "uncertain", its
    levels indistinguishable (the run's warning): reach 0 of 2, not 1, and the table marks
    the gel (? and =) and says why in its legend."""
    runner = CliRunner()
    res = runner.invoke(app, ["network", "reach", "--lengths", "3", "--couplings", "0.004",
                              "--json"])
    assert res.exit_code == 0, res.output
    chain = json.loads(res.stdout)["chains"][0]
    assert chain["flagged"] == chain["decisions"] == [9, 9]
    assert chain["indistinct"] == [True, True] and chain["reach"] == 0
    table = runner.invoke(app, ["network", "reach", "--lengths", "3", "--couplings", "0.004"])
    text = " ".join(table.output.split())  # the legend wraps at the console's width
    assert f"{chain['errors'][0]}*?=" in text and "0 of 2" in text
    assert "is not reached, even with 0 errors" in text


def test_the_at_help_says_the_default_each_command_uses():
    """`network sweep --help` said "--at ... (default: the receivers ...)" beside
    "[default: all]": the sweep's default is all (decode_targets: every gel that is not
    held). Each command's --at text now claims the default its option has (the click
    option typer builds, which the help prints as "[default: ...]")."""
    import typer

    group = typer.main.get_command(app).commands["network"]
    for command, default in (("sweep", "all"), ("send", None)):
        option = next(p for p in group.commands[command].params if p.name == "at")
        assert option.default == default
        says_receivers = "default: the receivers" in option.help
        assert says_receivers == (default is None), (command, option.help)
