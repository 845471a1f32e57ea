"""Level-set optimisation (hgchan.analysis.levels) against cases with a known optimum.

Known answers (derived in the module docstring):

- M = 2: moving two levels apart raises the information and lowers the error rate for any
  monotone period law, so the optimum is the range's end points.
- Equal-variance Gaussian noise: the ML error rate is (1/M) sum over gaps of 2 Q(g / 2s);
  Q is convex for positive arguments, so for a fixed span the equal gaps minimise it: the
  optimum is equally spaced in the noise's domain (in T for an absolute jitter, in log T
  for a relative one), whatever the law maps that to in strain.

Tolerances: the quadrature grid of the output has a step h = (span + 20 s) / 4000; the
ML error integrand has kinks at the thresholds, so the optimum moves by O(h). For the
cases below h is 0.2 % of a gap; the tests allow 1 %, and the alternative they must tell
apart (equal spacing in strain under an exponential law) is 17 % off.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from typer.testing import CliRunner

from hgchan.analysis.levels import level_metrics, optimise_levels
from hgchan.cli import app
from hgchan.errors import InputError


def exp_law(e: float) -> float:
    """T(E) = 60 exp(-E): log T is linear in E, T is not."""
    return 60.0 * math.exp(-e)


def test_two_levels_go_to_the_ends_of_the_range():
    for law in (lambda e: 60.0 - 40.0 * e, exp_law):
        for criterion in ("mi", "ser"):
            best = optimise_levels(law, 2, 0.1, (0.0, 0.5), criterion=criterion)
            assert best.levels == pytest.approx([0.0, 0.5], abs=1e-6)


def test_absolute_jitter_gives_equal_spacing_in_period():
    best = optimise_levels(exp_law, 4, 2.0, (0.0, 0.5), criterion="ser", absolute=True)
    gap = (60.0 - 60.0 * math.exp(-0.5)) / 3          # 7.869 tau
    assert np.abs(np.diff(best.periods)) == pytest.approx([gap] * 3, rel=0.01)
    # equal spacing in strain would give gaps 9.2, 7.8, 6.6: not what it found
    even = np.abs(np.diff([exp_law(e) for e in np.linspace(0, 0.5, 4)]))
    assert abs(even[0] - gap) / gap > 0.1


def test_relative_jitter_gives_equal_spacing_in_log_period():
    # log T = log 60 - E: equal spacing in log T is equal spacing in strain
    best = optimise_levels(exp_law, 4, 0.03, (0.0, 0.5), criterion="ser")
    assert best.levels == pytest.approx([0, 1 / 6, 1 / 3, 0.5], abs=0.005)


def test_metrics_of_two_levels_match_the_closed_forms():
    """Two levels 2d apart in log T with jitter s: ML error Q(d/s) (the threshold at the
    midpoint), and the binary-input Gaussian information by an independent quadrature."""
    from scipy.stats import norm

    s, d = 0.05, 0.05
    mi, ser = level_metrics([60.0, 60.0 * math.exp(-2 * d)], s)
    assert ser == pytest.approx(norm.sf(d / s), rel=1e-4)
    y = np.linspace(-1, 1, 200_001)
    f0, f1 = norm.pdf(y, -d, s), norm.pdf(y, d, s)
    mix = 0.5 * (f0 + f1)
    true = 0.5 * np.trapezoid(f0 * np.log2(f0 / mix) + f1 * np.log2(f1 / mix), y)
    assert mi == pytest.approx(true, abs=1e-4)


@pytest.mark.parametrize("args, field", [
    (dict(M=1), "levels"), (dict(M=9), "levels"), (dict(jitter=0.0), "noise"),
    (dict(jitter=float("nan")), "noise"), (dict(strain_range=(0.5, 0.0)), "range"),
    (dict(criterion="max"), "criterion")])
def test_bad_input_names_the_field(args, field):
    kw = dict(M=3, jitter=0.05, strain_range=(0.0, 0.4)) | args
    with pytest.raises(InputError) as err:
        optimise_levels(exp_law, **kw)
    assert err.value.field == field


def test_cli_levels_table_and_refusals():
    runner = CliRunner()
    out = runner.invoke(app, ["analyze", "levels", "--levels", "2", "--noise", "0.05",
                              "--json"])
    assert out.exit_code == 0, out.output
    import json

    (row,) = json.loads(out.stdout)["rows"]
    # paper-ternary's range 0..0.4: two levels at its ends
    assert row["optimised"]["levels"] == pytest.approx([0.0, 0.4], abs=1e-6)
    for bad in (["--levels", "9"], ["--levels", "x"], ["--noise", "-1"],
                ["--range", "0.3,0.1"], ["--range", "a"]):
        res = runner.invoke(app, ["analyze", "levels", *bad])
        assert res.exit_code == 2 and len(res.output.strip().splitlines()) == 1, res.output
