"""CLI on the full model: send through it, grid option checks, model comparison."""

import json

from typer.testing import CliRunner

from hgchan.cli import app

runner = CliRunner()


def test_send_through_the_full_model_decodes():
    result = runner.invoke(app, ["send", "PRR", "--scene", "short-gap-full", "--set",
                                 "dtau=500", "--decoder", "calibrated", "--cells", "12",
                                 "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["decoded_text"] == "PRR" and data["model"] == "full"
    assert data["solver"]["cells"] == 12


def test_cells_option_is_checked():
    result = runner.invoke(app, ["send", "PRR", "--cells", "12"])
    assert result.exit_code == 2
    assert "cells: sets the grid of the full model only" in result.output
    result = runner.invoke(app, ["send", "PRR", "--scene", "short-gap-full", "--cells", "3"])
    assert result.exit_code == 2
    assert "cells: must lie in [8, 5000]" in result.output
    assert "Traceback" not in result.output


def test_compare_reports_both_models_and_storage_closes_the_gap():
    base = ["compare", "--scene", "short-gap-full", "--duration", "500", "--strain", "0.2",
            "--cells", "12", "--json"]
    plain = json.loads(runner.invoke(app, base).stdout)
    stored = json.loads(runner.invoke(app, base + ["--storage"]).stdout)
    assert plain["full_period"] == stored["full_period"]
    assert abs(stored["period_ratio"] - 1) < 0.05 < abs(plain["period_ratio"] - 1)
    assert plain["Q_physical"] == 16.0
