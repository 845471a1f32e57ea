"""``hgchan check-stability`` over the hard-case table (hgchan.analysis.accuracy.hard_cases;
the cases themselves are run by ``tests/hard/``)."""

from hgchan.cli import app


def test_check_stability_command_one_case(runner, strict_json):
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
