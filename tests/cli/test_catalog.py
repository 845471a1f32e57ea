"""``hgchan codecs|receivers|decoders|models list``: the registries, not hand-kept lists.

The check that the lists come from the registries: a variant defined here, in the test,
must appear in its list (a hand-kept list could not know it), and every registered name
must appear (none left out).
"""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from hgchan.cli import app

runner = CliRunner()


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
