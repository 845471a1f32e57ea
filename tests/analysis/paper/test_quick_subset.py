"""``hgchan paper --quick --only vary_q`` in the default run: the report files and the
vary_q headline numbers against values derived here, independently of hgchan.

Independent reference (written out in this file, scipy only):

- the compression law of docs/design.md §2.2, (Phi - Phi0)/Phi0 = m (1 + E - Phi^(1/3)),
  solved by brentq at E = 0.5, m = 100: Phi2- = 3.2269 (Phi0 = 1), Phi2+ = 3.3303
  (Phi0 = Phi_inf = 2);
- the paper's strong-coupling formula (docs/design.md §4.2, paper weighting, linear rate
  law): T = Y_max/(A r+) + (Y*/A)(1/r- - 1/r+), r+- = (Phi1+- + Phi2+-)/2, = 3.867;
- the synchronised pair (conftest.py: one Brusselator at the volume-weighted rate,
  switching at Y*): 4.9537 (a direct Radau run of the switching pair gave the same to
  1e-4). At Q = 100 the two gels differ by O(1/Q), so the simulated shared period must
  agree within 1 %.
"""

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from hgchan.cli import app

A, B, Y_STAR, PHI_INF, M, E = 1.0, 5.0, 5.0, 2.0, 100.0, 0.5  # scenes/paper-vary-q.toml


def _phi2(phi0):
    from scipy.optimize import brentq

    return brentq(lambda p: (p - phi0) / phi0 - M * (1 + E - p ** (1 / 3)), 1e-9, 50.0,
                  xtol=1e-14)


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper_only")
    result = CliRunner().invoke(app, ["paper", "--quick", "--only", "vary_q", "--out",
                                      str(out), "--json"])
    assert result.exit_code == 0, result.output
    return out, json.loads(result.stdout)


def test_only_writes_that_figure_and_both_reports(run):
    out, report = run
    assert [f["name"] for f in report["figures"]] == ["vary_q"]
    assert {p.name for p in out.iterdir()} == {"vary_q.png", "report.md", "report.json"}
    assert (out / "vary_q.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    on_disk = json.loads((out / "report.json").read_text(encoding="utf-8"))
    rows = on_disk["figures"][0]["claims"]
    assert len(rows) >= 4
    for row in rows:
        assert row["claim"] and row["measured"] and row["verdict"]
    md = (out / "report.md").read_text(encoding="utf-8")
    assert all(row["measured"] in md for row in rows)


def test_vary_q_compression_roots_and_formula(run):
    # hand roots of the compression law (module docstring): 3.227 and 3.330, the corrected
    # numbers of the preset comment (issue 11)
    lo, hi = _phi2(1.0), _phi2(PHI_INF)
    assert (round(lo, 3), round(hi, 3)) == (3.227, 3.330)
    rows = run[1]["figures"][0]["claims"]
    formula = next(r for r in rows if r["label"].startswith("eq. (coupled_period)"))
    assert formula["source"] == "hgchan"  # B = 5: the paper does not apply it here
    assert f"Phi2- = {lo:.4g}" in formula["measured"]
    assert f"Phi2+ = {hi:.4g}" in formula["measured"]
    # the paper's formula (paper weighting), by hand: 3.867
    r_lo, r_hi = (1.0 + lo) / 2, (PHI_INF + hi) / 2
    T = (1 + B) ** 2 / (4 * A) / (A * r_hi) + (Y_STAR / A) * (1 / r_lo - 1 / r_hi)
    shared = next(r for r in rows if r["claim"].startswith("before equalising"))
    # value of the formula row = formula / simulated shared period
    assert formula["value"] * shared["value"] == pytest.approx(T, rel=1e-3)


def test_vary_q_shared_period_is_the_synchronised_pair(run, pair_period, pair_rate):
    # the largest Q of the quick grid (100): the shared period against the one-Brusselator
    # reduction integrated by scipy (module docstring), within 1 % (O(1/Q) differences)
    rows = run[1]["figures"][0]["claims"]
    shared = next(r for r in rows if r["claim"].startswith("before equalising"))
    assert "Q = 100" in shared["measured"]
    T = pair_period(A, B, Y_STAR, pair_rate(1.0, _phi2(1.0), E),
                    pair_rate(PHI_INF, _phi2(PHI_INF), E))
    assert T == pytest.approx(4.9537, abs=1e-4)  # a direct Radau run of the switching pair
    assert shared["value"] == pytest.approx(T, rel=0.01)
    assert shared["verdict"] == "reproduced"


def test_only_refuses_an_unknown_runner(tmp_path):
    result = CliRunner().invoke(app, ["paper", "--quick", "--only", "vary_q,fig9", "--out",
                                      str(tmp_path)])
    assert result.exit_code == 2
    assert "only" in result.output and "'fig9'" in result.output
