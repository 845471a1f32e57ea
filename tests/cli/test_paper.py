"""``hgchan paper`` (hgchan.cli.paper): one cheap runner (``--only equations``) end to end,
its JSON consistent with the files it writes, and bad input in one line with exit 2. The
whole quick run and its numbers are in tests/analysis/paper/test_paper.py (slow)."""

import json

from typer.testing import CliRunner

from hgchan.cli import app

runner = CliRunner()


def test_one_runner_as_json_and_the_files_it_writes(tmp_path):
    out = tmp_path / "paper"
    result = runner.invoke(app, ["paper", "--only", "equations", "--quick", "--out", str(out),
                                 "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["quick"] is True
    # the tally counts every paper row once; equations has no hgchan checks
    assert sum(data["verdicts"].values()) == data["paper_claims"] >= 1
    assert data["hgchan_checks"] == 0
    assert (out / "report.md").is_file() and data["report_md"] == str(out / "report.md")
    assert json.loads((out / "report.json").read_text())["paper_claims"] == \
        data["paper_claims"]
    assert not list(out.glob("*.png"))                   # equations draws no figure
    assert "runner equations:" in result.stderr


def one_line_error(result):
    assert result.exit_code == 2, result.output
    lines = [x for x in result.output.splitlines() if x.strip()]
    assert len(lines) == 1 and "Traceback" not in result.output
    return lines[0]


def test_bad_input_is_one_line(tmp_path):
    line = one_line_error(runner.invoke(app, ["paper", "--out", " "]))
    assert "--out" in line and "directory" in line
    line = one_line_error(runner.invoke(app, ["paper", "--only", "bogus", "--out",
                                              str(tmp_path / "p")]))
    assert "only" in line and "'bogus'" in line and "equations" in line
    assert not (tmp_path / "p" / "report.md").exists()
