"""The paper report's rows and tally (hgchan.analysis.paper.claims): each claim of the
paper counted once, hgchan's own checks apart, the verdict of a relative comparison, and
the files written."""

import json
import math

import pytest

from hgchan.analysis.paper import Claim, FigureResult, PaperReport, Settings
from hgchan.analysis.paper.claims import relative_verdict, write_report


def _report(*claims):
    return PaperReport([FigureResult("f", "F", list(claims))], quick=True, wall_time=1.0,
                       cpu_time=1.0)


def test_tally_counts_paper_claims_once_and_never_hgchan_checks():
    a = Claim("fig. x caption", "beyond Q ~ 1 it rests", "Q = 1.1", "reproduced", key="death")
    again = Claim("supp. §9", "the same death", "Q = 1.1", "reproduced", key="death")
    other = Claim("eq. (1)", "T = 3", "T = 4", "differs", "by +33.3 %")
    own = Claim("x (hgchan)", "a check of ours", "0 errors", "reproduced", source="hgchan")
    rep = _report(a, again, other, own)
    assert rep.counts() == {"reproduced": 1, "differs": 1, "cannot follow": 0,
                            "not reproduced yet": 0}
    assert rep.paper_claims() == [a, other] and rep.checks() == [own]
    md = rep.markdown()
    # the summary leads, names what differs with its reason, then the two tables
    assert md.index("## Summary") < md.index("## The paper's claims")
    assert "2 claims of the paper checked" in md and "eq. (1)" in md.split("## The")[0]
    assert "by +33.3 %" in md.split("## The")[0]
    table2 = md.split("## hgchan's own checks")[1]
    assert "a check of ours" in table2 and "a check of ours" not in md.split(
        "## hgchan's own checks")[0]
    assert "(= #1)" in md  # the repeated row is shown, pointing at the claim it repeats


def test_claim_refuses_an_unknown_source():
    with pytest.raises(ValueError, match="source"):
        Claim("x", "y", "z", "reproduced", source="mine")


@pytest.mark.parametrize("measured,expected,tol,verdict,detail", [
    (1.02, 1.0, 0.05, "reproduced", "within +2.0 %"),     # 1.02/1 - 1 = +2 %
    (0.9, 1.0, 0.05, "differs", "by -10.0 %"),
    (1.5, 1.0, 0.5, "reproduced", "within +50.0 %"),     # the tolerance is inclusive
    (math.nan, 1.0, 0.05, "differs", "no finite measurement"),
    (1.0, 0.0, 0.05, "differs", "no finite measurement"),
])
def test_relative_verdict(measured, expected, tol, verdict, detail):
    assert relative_verdict(measured, expected, tol) == (verdict, detail)


def test_settings_sizes():
    assert (Settings(quick=True).cells, Settings().cells) == (8, 24)
    assert Settings(quick=True).n(3, 30) == 3 and Settings().n(3, 30) == 30
    assert Settings(quick=True).fig2_duration < Settings().fig2_duration


def test_the_report_files_hold_the_markdown_and_json_without_nan(tmp_path):
    rep = _report(Claim("eq. (1)", "T = 3", "T = nan", "differs", "no finite measurement"))
    md, js = write_report(rep, tmp_path)
    assert md.read_text().startswith(rep.markdown())
    data = json.loads(js.read_text())           # strict JSON: a nan would not parse here
    assert "NaN" not in js.read_text()
    assert data == json.loads(json.dumps(data))


def test_claim_refuses_an_unknown_verdict():
    with pytest.raises(ValueError, match="verdict"):
        Claim("x", "y", "z", "fine")
    assert relative_verdict(1.0, 1.0, 0.0)[0] == "reproduced"
