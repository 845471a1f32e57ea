"""``hgchan accuracy`` (hgchan.cli.accuracy): the ladder as JSON (no NaN), a figure, a
table, and bad input in one line. The ladder is cut to two tolerances and the
deterministic effects (``small_ladder``) to stay fast."""

import json

import pytest
from typer.testing import CliRunner

from hgchan.analysis.accuracy import rungs
from hgchan.cli import app

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture
def runner():
    return CliRunner()


@pytest.fixture
def strict_json():
    """``json.loads`` that fails on a non-finite number."""
    def reject(name):
        raise AssertionError(f"non-finite number {name} in JSON")
    return lambda text: json.loads(text, parse_constant=reject)


@pytest.fixture
def small_ladder(monkeypatch):
    """The CLI's ladder cut to two tolerances and the deterministic effects."""
    effects = rungs.effect_changes
    monkeypatch.setattr(rungs, "REDUCED_RTOLS_QUICK", (1e-4, 1e-6))
    monkeypatch.setattr(rungs, "effect_changes", lambda sc: [
        e for e in effects(sc) if not e[1].startswith(("chemical", "measurement", "rate"))])


def test_accuracy_command_json_and_plot(tmp_path, small_ladder, runner, strict_json):
    plot = tmp_path / "ladder.png"
    result = runner.invoke(app, ["accuracy", "--quick", "--no-full", "--json",
                                 "--plot", str(plot)])
    assert result.exit_code == 0, result.output
    data = strict_json(result.stdout)
    assert data["reference"]["label"] == "rtol 1e-06"
    assert any(r["reference"] for r in data["rungs"])
    assert {"effect", "reason"} <= set(data["not_available"][0])
    assert plot.read_bytes()[:8] == PNG_MAGIC


def test_accuracy_command_table(small_ladder, runner):
    result = runner.invoke(app, ["accuracy", "P", "--quick", "--no-full"])
    assert result.exit_code == 0, result.output
    out = result.stdout
    assert "accuracy ladder" in out and "[ref]" in out and "not available" in out
    assert "reference:" in out


def test_accuracy_command_rejects_bad_input(runner):
    result = runner.invoke(app, ["accuracy", "hello!", "--no-full"])
    assert result.exit_code == 2
    assert "Traceback" not in result.output
