"""``hgchan send`` and ``hgchan simulate`` (hgchan.cli.send), through typer's CliRunner.

Simulations are few and shared through module-scoped fixtures: the first reduced-channel
call in a fresh process may spend a while loading (or compiling) the numba kernel.
"""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from hgchan.cli import app
from hgchan.scenes import load_scene

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
runner = CliRunner()


def run(*args: str):
    return runner.invoke(app, list(args))


def strict_json(text: str) -> dict:
    """Parse JSON that must not contain NaN or Infinity."""
    def reject(name: str):
        raise AssertionError(f"non-finite number {name} in JSON")
    return json.loads(text, parse_constant=reject)


def assert_one_line_error(result, *needles: str) -> None:
    assert result.exit_code == 2, (result.exit_code, result.output)
    assert "Traceback" not in result.output
    assert result.stdout == ""
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, result.stderr
    for needle in needles:
        assert needle in lines[0], (needle, lines[0])


# --------------------------------------------------------------------------- send

@pytest.fixture(scope="module")
def prr_json() -> dict:
    result = run("send", "PRR", "--json")
    assert result.exit_code == 0, result.output
    assert result.stderr == ""
    return strict_json(result.stdout)  # the whole of stdout is one JSON object


def test_send_prints_table_and_verdict():
    result = run("send", "PRR")
    assert result.exit_code == 0, result.output
    assert "PRR -> PRR" in result.stdout
    assert "0 of 9 symbol errors" in result.stdout
    assert "scene paper-send-signal, Q = 40, formula decoder" in result.stdout
    assert "✓" in result.stdout and "✗" not in result.stdout


def test_send_json(prr_json, reference_period):
    assert prr_json["decoded_text"] == "PRR"
    assert prr_json["symbol_errors"] == 0
    assert prr_json["coupling_Q"] == 40
    assert len(prr_json["windows"]) == 9
    for window in prr_json["windows"]:
        assert window["status"] == "ok"
        assert window["period"] > 0 and len(window["periods"]) >= 2
    # the sent digits of P, R, R and their periods: the steady periods at E = 0.2 and 0.4
    # of the independent reference integration (42.015, 32.51)
    assert prr_json["symbols"] == [1, 2, 1, 2, 0, 0, 2, 0, 0]
    assert prr_json["windows"][0]["period"] == pytest.approx(reference_period(0.2), abs=0.1)
    assert prr_json["windows"][1]["period"] == pytest.approx(reference_period(0.4), abs=0.1)


@pytest.mark.parametrize("decoder", ["calibrated", "formula-volume"])
def test_send_other_decoders(decoder):
    result = run("send", "PRR", "--decoder", decoder, "--json")
    assert result.exit_code == 0, result.output
    data = strict_json(result.stdout)
    assert data["decoder"] == decoder
    assert data["decoded_text"] == "PRR"
    if decoder == "calibrated":
        assert len(data["preamble_windows"]) == 3


def test_send_set_overrides_and_short_dtau_warning():
    result = run("send", "PRR", "--set", "Q=60", "--set", "dtau=30", "--json")
    assert result.exit_code == 0, result.output  # symbol errors are not a failure
    data = strict_json(result.stdout)
    assert data["coupling_Q"] == 60
    assert data["dtau"] == 30
    assert [w["end"] - w["start"] for w in data["windows"]] == [30.0] * 9
    assert "warning: dtau = 30" in result.stderr


def test_send_scene_file_from_scenes_show(tmp_path):
    shown = run("scenes", "show", "paper-send-signal")
    assert shown.exit_code == 0, shown.output
    path = tmp_path / "mine.toml"
    path.write_text(shown.stdout)
    assert load_scene(path) == load_scene("paper-send-signal")  # round trip

    edited = tmp_path / "edited.toml"
    edited.write_text(shown.stdout.replace("\nQ = 40.0\n", "\nQ = 45.0\n"))
    result = run("send", "PRR", "--scene", str(edited), "--json")
    assert result.exit_code == 0, result.output
    data = strict_json(result.stdout)
    assert data["coupling_Q"] == 45
    assert data["decoded_text"] == "PRR"


def test_send_plot_writes_png(tmp_path):
    path = tmp_path / "prr.png"
    result = run("send", "PRR", "--plot", str(path))
    assert result.exit_code == 0, result.output
    assert path.read_bytes()[:8] == PNG_MAGIC


@pytest.mark.parametrize("args, needles", [
    (["PRR", "--set", "levels=[0,0.5,1.2]"], ["protocol.levels", "1.2"]),
    (["PRR", "--set", "Q=-1"], ["scene.Q", "-1"]),
    (["PRR", "--set", "foo=1"], ["set: unknown key 'foo'", "scene fields:",
                                 "protocol fields:"]),
    (["PRR", "--set", "noequals"], ["set", "noequals"]),
    (["PRR", "--scene", "no-such-scene"], ["scene", "no-such-scene"]),
    (["PRR", "--protocol", "no-such-protocol"], ["protocol", "no-such-protocol"]),
    (["", ], ["text", "''"]),
    (["HI!"], ["text[2]", "'!'"]),
    (["PRR", "--plot", "figure.nope"], ["plot", "figure.nope"]),
])
def test_send_bad_input_is_one_line(args, needles):
    assert_one_line_error(run("send", *args), *needles)


def test_send_malformed_scene_file(tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text("A = [1,\n")
    assert_one_line_error(run("send", "PRR", "--scene", str(path)), "scene", "broken.toml",
                          "TOML")


def test_errors_exit_codes_numerical_and_interrupt(monkeypatch):
    import hgchan.link
    from hgchan.errors import NumericalError

    def fail(*args, **kwargs):
        raise NumericalError("paper-send-signal", 12.5, "Y1", "step size underflow")

    monkeypatch.setattr(hgchan.link, "send", fail)
    result = run("send", "PRR")
    assert result.exit_code == 3
    assert result.stderr.strip() == ("error: scene 'paper-send-signal': step size underflow "
                                     "in Y1 at tau = 12.5")

    def interrupt(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(hgchan.link, "send", interrupt)
    result = run("send", "PRR")
    assert result.exit_code == 130
    line = result.stderr.strip()
    assert line.startswith("interrupted (SIGINT) in send, before its first result"), line
    assert len(line.splitlines()) == 1 and "Traceback" not in result.output


# --------------------------------------------------------------------------- simulate

def test_simulate_json_locked_and_plot(tmp_path, reference_period):
    path = tmp_path / "steady.png"
    result = run("simulate", "--strain", "0.2", "--duration", "600", "--json",
                 "--plot", str(path))
    assert result.exit_code == 0, result.output
    data = strict_json(result.stdout)
    assert data["locked"] is True
    assert data["strain"] == 0.2 and data["settle"] == 200
    for gel in ("gel1", "gel2", "width1"):
        # the independent reference integration's steady period at E = 0.2 (42.015)
        assert data[gel]["mean"] == pytest.approx(reference_period(0.2), abs=0.05)
        assert data[gel]["count"] >= 8
    assert data["ratio"] == pytest.approx(1.0, abs=1e-6)
    # strong-coupling formula: 4-5 % below the measured period at Q = 40 (docs/design.md §5.5)
    assert data["formula_paper"] == pytest.approx(40.22, abs=0.01)
    assert data["formula_volume"] == pytest.approx(40.28, abs=0.01)
    assert data["single_oscillator"] == 64.0
    assert path.read_bytes()[:8] == PNG_MAGIC


def test_simulate_text_and_bad_input():
    result = run("simulate", "--scene", "uncoupled", "--strain", "0.2", "--duration", "400")
    assert result.exit_code == 0, result.output
    assert "not locked" in result.stdout
    assert "single oscillator" in result.stdout
    assert_one_line_error(run("simulate", "--strain", "1.5"), "strain", "1.5")
    assert_one_line_error(run("simulate", "--set", "dtau=3"), "set", "dtau",
                          "protocol field")


@pytest.mark.parametrize("sigma", ["0.05", pytest.param("0.1", marks=pytest.mark.slow)])
def test_send_runs_to_the_end_at_the_accepted_chemical_noise(sigma):
    """Issue 10, item 4: "HELLO WORLD" at chemical_noise = 0.05 used to stop at the step
    limit (exit 3). Every value the scene accepts (up to 0.1, its bound) runs to the end
    on the default scene: exit 0 and one decoded character per sent one (symbol errors
    are allowed: the noise is strong)."""
    result = run("send", "HELLO WORLD", "--set", f"chemical_noise={sigma}", "--json")
    assert result.exit_code == 0, result.output
    data = strict_json(result.stdout)
    assert len(data["decoded_text"]) == len("HELLO WORLD")
    assert len(data["windows"]) == 3 * len("HELLO WORLD")  # paper-ternary: 3 symbols each
