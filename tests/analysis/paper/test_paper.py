"""``hgchan paper --quick``: one run, every figure's headline number against a value derived
independently (each test says where its number comes from)."""

import json

import pytest
from typer.testing import CliRunner

from hgchan.analysis.paper import VERDICTS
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
             "supp_chaos_plot", "supp_t1_t2_plot", "supp_full_plot", "supp_phase_plot",
             "supp_approx_compare", "supp_coupled_system_phi"}
    assert {p.stem for p in out.glob("*.png")} == names
    md = (out / "report.md").read_text(encoding="utf-8")
    assert all(f["title"] in md for f in report["figures"])
    assert json.loads((out / "report.json").read_text(encoding="utf-8"))["figures"]
    assert all(c["verdict"] in VERDICTS for f in report["figures"] for c in f["claims"])
    # the tally counts the paper's rows only, each key once; the summary leads report.md
    paper = {c["key"]: c["verdict"] for f in report["figures"] for c in f["claims"]
             if c["source"] == "paper"}
    assert sum(report["verdicts"].values()) == len(paper) == report["paper_claims"]
    assert md.index("## Summary") < md.index("## The paper's claims") < md.index(
        "## hgchan's own checks")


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
def test_supplement_stabilisation_is_not_of_the_symmetric_point(quick):
    # supplement §III: "increasing Q completely stabilises the fixed point ... (A, B/A)".
    # (A, B/A) = (1, 50) is unstable at every Q: the Jacobian's trace there (supplement
    # §III) is (B - 1 - A^2)(1 + k) - 4Q = 528 - 4Q > 0 for Q < 132, so some eigenvalue
    # has a positive real part; the oscillation dies onto an asymmetric fixed point
    # (X1 ~ 10.8, test_t1_t2_threshold.py, written out with scipy): "differs"
    row = next(c for c in _claims(quick[1], "supp_t1_t2_plot") if c["label"] == "supp. §III")
    assert row["verdict"] == "differs" and "asymmetric" in row["detail"]
    assert min(row["values"]["symmetric_max_re"]) > 0
    X1, Y1, X2, Y2 = row["values"]["rest_fixed_point"]["state"]
    assert X1 > 5 and Y2 > 75 and row["values"]["rest_fixed_point"]["stable"]
    assert not any(c["verdict"] == "not reproduced yet" for c in _claims(quick[1],
                                                                         "supp_chaos_plot"))


@slow
def test_chaos_plot_uncoupled_ratio_is_k(quick):
    # Q = 0, constant rate law: gel 2 is gel 1 with time sped up by k = 5, so T1/T2 = 5
    # exactly (time rescaling); tolerance for the crossing interpolation
    assert _claims(quick[1], "supp_chaos_plot")[0]["value"] == pytest.approx(5.0, rel=1e-3)


@slow
def test_send_signal_headlines(quick, pair_period, pair_rate):
    rows = _claims(quick[1], "send_signal")
    # reduced model: every estimate within the decision half-spacing of the levels (0.1)
    assert rows[0]["verdict"] == "reproduced" and rows[0]["value"] < 0.1
    got = rows[0]["values"]
    assert got["decoded"] == "PRR"
    # PRR in the paper's code: P = 121, R = 200 (base 3) -> levels 0.2 0.4 0.2, 0.4 0 0, ...
    assert got["sent_levels"] == [0.2, 0.4, 0.2, 0.4, 0.0, 0.0, 0.4, 0.0, 0.0]
    A, B, Y_star, Phi_inf = 1.0, 15.0, 5.0, 1.5  # scenes/paper-send-signal.toml, m = inf
    for E, T in zip(got["sent_levels"], got["periods"]):
        phi2 = (1 + E) ** 3  # m = inf: Phi2- = Phi2+ = (1+E)^3 (docs/design.md §5.8)
        # the paper's formula (docs/design.md §4.2, paper weighting): leading order, 4-8 %
        # below the simulated period at Q = 40 (§5.5), so 10 %
        r_lo, r_hi = (1 + phi2) / 2, (Phi_inf + phi2) / 2
        formula = (1 + B) ** 2 / (4 * A) / (A * r_hi) + (Y_star / A) * (1 / r_lo - 1 / r_hi)
        assert T == pytest.approx(formula, rel=0.10)
        # the synchronised pair (conftest.py), exact for Q -> inf: within 1 % at Q = 40
        # (measured 3e-4 when written)
        exact = pair_period(A, B, Y_star, pair_rate(1.0, phi2, E), pair_rate(Phi_inf, phi2, E))
        assert T == pytest.approx(exact, rel=0.01)
    # full model at dtau = 250: the full period (~800, storage weighting) exceeds the
    # symbol, so at least one of the 9 symbols is lost (not the 0 of the reduced model)
    assert 1 <= rows[1]["value"] <= 9 and rows[1]["verdict"] == "cannot follow"
    # at three storage-weighted periods per symbol the full model carries PRR
    assert rows[2]["value"] == 0


@slow
def test_supp_full_plot_one_period_everywhere(quick, pair_period):
    # every point (three per gel, the water's midpoint) oscillates with one shared period
    # (the gels lock: spread between points within 1 %), and that period is the
    # synchronised pair's in a closed container (conftest.py with the storage rate
    # (a1 kappa1 + a2 kappa2)/ell of docs/design.md §4.2, constant rate law, kappa2 = 5,
    # a_i = 1/Phi_i: 6/25 below Y*, 3/25 above; 80.8 tau). That estimate switches the gels
    # instantly; at Da = 1 they lag (docs/design.md §5.6), which put the full model 8 %
    # below it when written, hence 15 %.
    row = _claims(quick[1], "supp_full_plot")[0]
    periods = row["values"]["periods"]
    assert len(periods) == 7 and "water midpoint" in row["values"]["points"]
    assert max(periods) / min(periods) - 1 < 0.01
    estimate = pair_period(1.0, 5.0, 5.0, 6 / 25, 3 / 25)
    assert estimate == pytest.approx(80.81, abs=0.01)
    assert sum(periods) / 7 == pytest.approx(estimate, rel=0.15)


@slow
def test_t1_t2_asymptotic_period_within_its_order(quick):
    # eq. y10y20 is asymptotic in eps = 1/50: an O(eps^(1/2)) ~ 14 % error bound
    assert _claims(quick[1], "supp_t1_t2_plot")[0]["value"] < 0.14
