"""``hgchan scenes|protocols list|show`` (the built-in inputs, as TOML that loads back) and
``hgchan codecs|receivers|decoders|models list``: the registries, not hand-kept lists.

The check that the lists come from the registries: a variant defined here, in the test,
must appear in its list (a hand-kept list could not know it), and every registered name
must appear (none left out).
"""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from hgchan.cli import app
from hgchan.protocols import load_protocol
from hgchan.scenes import preset_names

runner = CliRunner()


def run(*args: str):
    return runner.invoke(app, list(args))


def listed(group):
    result = runner.invoke(app, [group, "list"], env={"COLUMNS": "200"})
    assert result.exit_code == 0, result.output
    return result.output


def test_a_receiver_defined_anywhere_is_listed_and_accepted():
    from hgchan.receiver import base, registered_receivers
    from hgchan.receiver.zero_crossing import ZeroCrossingReceiver

    class Probe(ZeroCrossingReceiver):
        """A probe receiver defined by the test."""

        name = "probe-from-a-test"

    try:
        out = listed("receivers")
        assert "probe-from-a-test" in out and "A probe receiver defined by the test" in out
        for name in registered_receivers():
            assert name in out
        # the error message of an unknown name lists it too
        bad = runner.invoke(app, ["send", "A", "--receiver", "nope"])
        assert bad.exit_code == 2 and "probe-from-a-test" in bad.output
    finally:
        base._REGISTRY.pop("probe-from-a-test", None)


@pytest.mark.parametrize(("group", "names"), [
    ("decoders", "hgchan.decoder:registered_decoders"),
    ("codecs", "hgchan.encoding:registered_codecs"),
    ("codecs", "hgchan.encoding:registered_layers"),
    ("models", "hgchan.channel:registered_channels"),
    ("models", "hgchan.effects:EFFECTS")])
def test_every_registered_variant_is_listed(group, names):
    import importlib

    module, attr = names.split(":")
    registry = getattr(importlib.import_module(module), attr)
    registry = registry() if callable(registry) else registry
    out = listed(group)
    for name in registry:
        assert name in out, (group, name)


def test_a_duplicate_name_is_refused():
    from hgchan.decoder.formula import FormulaDecoder

    with pytest.raises(TypeError, match="already taken"):
        type("Another", (FormulaDecoder,), {"name": "formula", "__doc__": "x"})


def test_scenes_list_and_show():
    result = run("scenes", "list")
    assert result.exit_code == 0, result.output
    for name in preset_names():
        assert name in result.stdout
    shown = run("scenes", "show", "paper-send-signal")
    assert shown.exit_code == 0
    assert 'name = "paper-send-signal"' in shown.stdout
    assert "\nm = inf\n" in shown.stdout


def test_scenes_show_of_a_network_scene_points_to_network_show(tmp_path):
    """``scenes show chain-3`` suggested ``hgchan network send``; the command that shows it
    is ``network show``, which does (the hint is a command that runs). A network file too;
    ``send --scene chain-3`` still points to ``network send``."""
    for scene in ("chain-3", "relay-row"):
        result = run("scenes", "show", scene)
        assert result.exit_code == 2 and result.stderr.splitlines() == [
            f"error: scene: is a network scene; show it with: hgchan network show {scene} "
            f"(got '{scene}')"]
        shown = run("network", "show", scene)
        assert shown.exit_code == 0 and f'name = "{scene}"' in shown.output
        path = tmp_path / f"{scene}.toml"
        path.write_text(shown.output, encoding="utf-8")
        from_file = run("scenes", "show", str(path))
        assert from_file.exit_code == 2 and f"hgchan network show {path}" in from_file.stderr
    send = run("send", "PRR", "--scene", "chain-3")
    assert send.exit_code == 2 and "hgchan network send TEXT --scene chain-3" in send.stderr


def test_protocols_list_and_show(tmp_path):
    result = run("protocols", "list")
    assert result.exit_code == 0, result.output
    assert "paper-ternary" in result.stdout
    shown = run("protocols", "show", "paper-ternary")
    assert shown.exit_code == 0, shown.output
    path = tmp_path / "p.toml"
    path.write_text(shown.stdout)
    assert load_protocol(path) == load_protocol("paper-ternary")
