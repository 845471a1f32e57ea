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


def test_send_model_full_runs_the_default_scenes_counterpart():
    # The default scene is a reduced-model scene; --model full maps it onto the full model
    # with the same groups and says so in one stderr line.
    result = runner.invoke(app, ["send", "PRR", "--model", "full", "--cells", "8", "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["model"] == "full" and data["scene"] == "paper-send-signal"
    switched = [ln for ln in result.stderr.splitlines() if ln.startswith("model full:")]
    assert len(switched) == 1
    for part in ("gel_interior 'well-mixed' -> 'resolved'", "swelling 'instant' -> "
                 "'poroelastic'", "water 'quasi-static' -> 'diffusive'"):
        assert part in switched[0]
    # the full model ignores Q = 40 and couples through the water: ell/(delta Da) = 25/0.125
    assert data["coupling_Q"] is None
    assert data["coupling"]["kind"] == "physical"
    assert data["coupling"]["value"] == 200.0
    # The dtau warning quotes the full model's period. By hand (docs/design.md §5.7): at E = 0
    # with m = inf both gels have a_i Phi_i = 1, so the storage-weighted rate is
    # (1 + 1)/ell = 0.08 on both sides of Y*, and T = (1+B)^2/(4 A^2)/0.08 = 64/0.08 = 800
    # (the full model measures about 830 there).
    assert any("T ~ 800 at E = 0, full model" in w for w in data["warnings"])


def test_simulate_model_full_does_not_report_the_scene_q():
    result = runner.invoke(app, ["simulate", "--model", "full", "--cells", "8",
                                 "--duration", "200"])
    assert result.exit_code == 0, result.output
    assert "Q = 40," not in result.stdout and "physical Q = ell/(delta Da) = 200" in result.stdout
    reduced = runner.invoke(app, ["simulate", "--duration", "200", "--json"])
    assert json.loads(reduced.stdout)["coupling"] == {"kind": "Q", "value": 40.0,
                                                       "description": "Q = 40"}


def test_model_reduced_maps_a_full_scene_and_bad_models_are_refused():
    result = runner.invoke(app, ["simulate", "--scene", "paper-fig2", "--model", "reduced",
                                 "--duration", "100", "--json"])
    assert result.exit_code == 0, result.output
    assert json.loads(result.stdout)["model"] == "reduced"
    assert "advection True -> False" in result.stderr
    bad = runner.invoke(app, ["send", "PRR", "--model", "bogus"])
    assert bad.exit_code == 2 and "model: unknown channel model" in bad.stderr
    # catalyst_in_water has no reduced counterpart: refused with the reason
    refused = runner.invoke(app, ["simulate", "--scene", "paper-fig2", "--set",
                                  "catalyst_in_water=true", "--model", "reduced"])
    assert refused.exit_code == 2 and "catalyst_in_water" in refused.stderr


def test_sweep_model_full_runs_cells_on_the_full_model(tmp_path):
    out = tmp_path / "s.sqlite"
    result = runner.invoke(app, ["sweep", "--model", "full", "--grid", "dtau=250",
                                 "--symbols", "2", "--batch", "2", "-j", "1", "-o", str(out),
                                 "--no-progress", "--json"])
    assert result.exit_code == 0, result.output
    assert result.stderr.count("model full:") == 1
    data = json.loads(result.stdout)
    assert data["cells_computed"] == 1 and data["cells_failed"] == 0


def test_simulate_full_shows_the_storage_weighted_formula():
    # issue 10, item 10: the full model's water gap stores species, so of the strong-coupling
    # formulas only the storage weighting applies to it (docs/design.md §5.7). The formula
    # (instant swelling, linear water profile) against the PDE at short-gap-full (Da = 0.1:
    # the gels lag) differed by 4.8 % when measured; 9 % allows about twice that, while the
    # paper weighting is off by 60 %. The text shows the storage line for the full model only
    res = runner.invoke(app, ["simulate", "--scene", "short-gap-full", "--duration", "3000",
                              "--json"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    assert abs(data["formula_storage"] / data["gel1"]["mean"] - 1) < 0.09
    assert abs(data["formula_paper"] / data["gel1"]["mean"] - 1) > 0.3  # far off: why it matters
    text = runner.invoke(app, ["simulate", "--scene", "short-gap-full", "--duration", "3000"])
    assert "storage weighting (the full model's)" in text.stdout
    reduced = runner.invoke(app, ["simulate", "--duration", "300"])
    assert "storage weighting" not in reduced.stdout
