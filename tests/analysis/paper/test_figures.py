"""Figures of ``hgchan paper`` drawn from synthetic data whose values are known (no
simulation): each panel must show the numbers it was given."""

import numpy as np

from hgchan.plotting import paper as figures


def _send_data():
    # PRR in the paper's code: levels 0.2 0.4 0.2 0.4 0 0 0.4 0 0 (test_paper.py); the
    # formula's periods per level are made up (50, 40, 30), the measured ones 5 % longer,
    # one window without a period
    sent = np.array([0.2, 0.4, 0.2, 0.4, 0.0, 0.0, 0.4, 0.0, 0.0])
    formula = {0.0: 50.0, 0.2: 40.0, 0.4: 30.0}
    periods = np.array([formula[e] * 1.05 for e in sent])
    periods[4] = np.nan
    t = np.linspace(0.0, 9 * 250.0, 500)
    return {"reduced": {"t": t, "width": np.ones_like(t),
                        "switch_times": np.arange(10) * 250.0, "levels": sent,
                        "estimate": sent, "dtau": 250.0, "periods": periods, "sent": sent,
                        "decoder": "formula", "formula": formula}}, sent, formula, periods


def test_send_signal_shows_the_period_of_each_window_against_the_formula(tmp_path,
                                                                        monkeypatch):
    data, sent, formula, periods = _send_data()
    seen = {}

    def keep(fig, path):  # the axes are what is checked; writing PNGs is tested elsewhere
        seen["fig"] = fig
        return path

    monkeypatch.setattr(figures, "save_figure", keep)
    assert figures._send(data, tmp_path / "send.png") == tmp_path / "send.png"
    ax_p = seen["fig"].axes[1]  # the row's right panel (the twin axis comes later)
    lines = {ln.get_label(): ln for ln in ax_p.get_lines()}
    marks = lines["formula at E sent"]
    np.testing.assert_allclose(marks.get_ydata(), [formula[e] for e in sent])
    got = lines["measured in the window"]
    ok = np.isfinite(periods)
    np.testing.assert_allclose(got.get_xdata(), np.arange(1, 10)[ok])
    np.testing.assert_allclose(got.get_ydata(), periods[ok])
    assert list(lines["no period in the window"].get_xdata()) == [5]
