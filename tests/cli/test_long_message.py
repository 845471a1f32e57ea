"""A 2000-character message (messages/long.toml) through ``hgchan send`` on the default
scene: it decodes with no symbol error, and the long run drives the progress bar (issue 10:
a fixed step cap used to stop every message above ~440 characters)."""

import json

import pytest
from typer.testing import CliRunner

import hgchan.cli.send as send_cli
from hgchan.cli import app
from hgchan.messages import load_message


@pytest.mark.slow
def test_a_2000_character_message_decodes_without_error_with_a_progress_bar(monkeypatch):
    text = load_message("long")
    assert len(text) >= 2000
    reports = []
    real = send_cli.progress_callback

    def recording(label="full model"):
        bar = real(label)

        def callback(t, t_end):
            reports.append((t, t_end))
            bar(t, t_end)
        return callback

    monkeypatch.setattr(send_cli, "progress_callback", recording)
    result = CliRunner().invoke(app, ["send", "--message", "long", "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["symbol_errors"] == 0
    assert data["decoded_text"] == text
    # the bar advanced over the whole run: many reports, increasing, ending at the end
    t = [r[0] for r in reports]
    assert len(t) >= 10 and t == sorted(t)
    assert t[-1] == pytest.approx(reports[-1][1])
    assert reports[-1][1] == pytest.approx(3 * len(text) * 250.0)
