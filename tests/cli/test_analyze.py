"""``hgchan analyze stability|locking|spectrum``: JSON, figures, one-line bad input."""

import json

import pytest
from typer.testing import CliRunner

from hgchan.cli import app

runner = CliRunner()


def _json(result):
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)


@pytest.mark.slow  # ~8 s
def test_cli_stability_json_and_plot(tmp_path):
    png = tmp_path / "s.png"
    data = _json(runner.invoke(app, ["analyze", "stability", "--q-min", "0.01", "--q-max",
                                     "0.2", "--n", "6", "--no-simulate", "--json",
                                     "--plot", str(png)]))
    coupled, scene = data["systems"]
    assert coupled["name"] == "coupled_system" and scene["name"] == "hgchan paper-vary-q"
    assert any(t["kind"] == "fold" for t in coupled["thresholds"])
    assert png.read_bytes()[:4] == b"\x89PNG"
    text = runner.invoke(app, ["analyze", "stability", "--q-min", "0.01", "--q-max", "0.2",
                               "--n", "4", "--no-simulate", "--no-scene"])
    assert text.exit_code == 0 and "unstable at every Q" in text.stdout


def test_cli_locking_and_spectrum_json():
    data = _json(runner.invoke(app, ["analyze", "locking", "--q-min", "0.0055", "--q-max",
                                     "0.006", "--n", "2", "--duration", "3000", "--json"]))
    assert [round(p["ratio"]) for p in data["points"]] == [2, 2]
    data = _json(runner.invoke(app, ["analyze", "spectrum", "--q", "0,10", "--scene-q", "1",
                                     "--duration", "400", "--json"]))
    runs = data["coupled_system"]["runs"]
    assert [r["Q"] for r in runs] == [0.0, 10.0]
    # Q = 0: gel 2 runs 5 times faster than gel 1
    T1 = runs[0]["dominant_Y1"][0]["period"]
    T2 = runs[0]["dominant_Y2"][0]["period"]
    assert T1 / T2 == pytest.approx(5.0, rel=0.02)
    assert data["scene"]["runs"][0]["oscillating"]


def test_cli_bad_input_is_one_line():
    r = runner.invoke(app, ["analyze", "stability", "--q-min", "0", "--no-simulate"])
    assert r.exit_code == 2 and "q-min" in r.output
    r = runner.invoke(app, ["analyze", "spectrum", "--q", "a,b"])
    assert r.exit_code == 2 and "q:" in r.output
