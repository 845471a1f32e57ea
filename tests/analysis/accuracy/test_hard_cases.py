"""``hgchan check-stability`` over the hard-case table (hgchan.analysis.accuracy.hard_cases;
the cases themselves are run by ``tests/hard/``)."""

import json

from typer.testing import CliRunner

from hgchan.cli import app

runner = CliRunner()
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def strict_json(text):
    def reject(name):
        raise AssertionError(f"non-finite number {name} in JSON")
    return json.loads(text, parse_constant=reject)


# --- helpers ---------------------------------------------------------------------------

def test_check_stability_command_one_case():
    result = runner.invoke(app, ["check-stability", "--case", "Q=0", "--json"])
    assert result.exit_code == 0, result.output
    data = strict_json(result.stdout)
    assert data["passed"] == 1 and data["failed"] == 0
    case = data["cases"][0]
    assert case["case"]["why_hard"] and case["steps"] > 0
    table = runner.invoke(app, ["check-stability", "--case", "Q=0"])
    assert table.exit_code == 0 and "why hard" in table.stdout and "pass" in table.stdout
    bad = runner.invoke(app, ["check-stability", "--case", "nope"])
    assert bad.exit_code == 2 and "unknown case" in bad.stderr
