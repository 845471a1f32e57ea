"""``hgchan paper --quick``: one run, every figure's headline number against a value derived
independently (each test says where its number comes from)."""

import json

import pytest
from typer.testing import CliRunner

from hgchan.analysis.paper import VERDICTS, Claim, relative_verdict
from hgchan.cli import app


slow = pytest.mark.slow  # one quick paper run: ~30 s on 2 loaded cores


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    result = CliRunner().invoke(app, ["paper", "--quick", "--out", str(out), "--json"])
    assert result.exit_code == 0, result.output
    return out, json.loads(result.stdout)


def _claims(report, figure):
    fig = next(f for f in report["figures"] if f["name"] == figure)
    return fig["claims"]


@slow
def test_writes_every_figure_and_both_reports(quick):
    out, report = quick
    names = {"fig2_full_plots", "compare_full_model", "vary_q", "send_signal",
             "supp_chaos_plot", "supp_t1_t2_plot", "supp_full_plot"}
    assert {p.stem for p in out.glob("*.png")} == names
    md = (out / "report.md").read_text(encoding="utf-8")
    assert all(f["title"] in md for f in report["figures"])
    assert json.loads((out / "report.json").read_text(encoding="utf-8"))["figures"]
    assert all(c["verdict"] in VERDICTS for f in report["figures"] for c in f["claims"])


@slow
def test_caption_q_is_the_physical_groups(quick):
    # Q = (L/a0) t_react/t_diff = ell/(delta Da) with the caption's ell = 25, delta = 0.125,
    # Da = 1: 200 by hand
    q = next(c for c in _claims(quick[1], "equations") if "Q = 40" in c["claim"])
    assert q["value"] == pytest.approx(25 / (0.125 * 1.0)) and q["verdict"] == "cannot follow"


@slow
def test_figure2_both_gels_switch_between_free_widths(quick):
    # free gels: widths a0 and a0/Phi_inf; each switches several times in 400 tau (~74 tau
    # per period)
    rows = _claims(quick[1], "fig2_full_plots")
    assert rows[0]["value"] >= 4 and "0.500..1.000" in rows[0]["measured"]


@slow
def test_compare_full_model_agrees_with_the_storage_reduced_model(quick):
    # the other model where they must agree: the reduced model with the gap's storage
    # matches the full one within 2 % at Da = 1 at the send-signal groups (docs/design.md
    # §5.7); here 10 % on a coarse grid. Without storage the periods differ by ~20x.
    rows = _claims(quick[1], "compare_full_model")
    assert 0.9 < rows[1]["value"] < 1.1
    assert rows[0]["value"] < 0.1 and rows[0]["verdict"] == "cannot follow"


@slow
def test_chaos_plot_uncoupled_ratio_is_k(quick):
    # Q = 0, constant rate law: gel 2 is gel 1 with time sped up by k = 5, so T1/T2 = 5
    # exactly (time rescaling); tolerance for the crossing interpolation
    assert _claims(quick[1], "supp_chaos_plot")[0]["value"] == pytest.approx(5.0, rel=1e-3)


@slow
def test_send_signal_headlines(quick):
    rows = _claims(quick[1], "send_signal")
    # reduced model: every estimate within the decision half-spacing of the levels (0.1)
    assert rows[0]["verdict"] == "reproduced" and rows[0]["value"] < 0.1
    # full model at dtau = 250: the full period (~800, storage weighting) exceeds the symbol
    assert rows[1]["value"] > 0
    # at three storage-weighted periods per symbol the full model carries PRR
    assert rows[2]["value"] == 0


@slow
def test_t1_t2_asymptotic_period_within_its_order(quick):
    # eq. y10y20 is asymptotic in eps = 1/50: an O(eps^(1/2)) ~ 14 % error bound
    assert _claims(quick[1], "supp_t1_t2_plot")[0]["value"] < 0.14


def test_claim_refuses_an_unknown_verdict():
    with pytest.raises(ValueError, match="verdict"):
        Claim("x", "y", "z", "fine")
    assert relative_verdict(1.0, 1.0, 0.0)[0] == "reproduced"
