"""The hard-case suite of the channel models (hgchan.analysis.accuracy.hard_cases.CASES).

One test per case, from the same table ``hgchan check-stability`` prints: finite and
non-negative concentrations, polymer conserved, no repeated switching at Y* (sliding only
where documented), bounded steps, agreement with a converged reference (reduced: an
independent scipy LSODA integration at rtol 1e-10; full: convergence to a limit over three
grids and at rtol 1e-8), for the full model the gel widths within the compression law's
equilibrium widths, and the case's own expectation. Slow cases (fine grids, long full-model runs) are marked
``slow``.
"""

import math

import pytest

from hgchan.analysis.accuracy.hard_cases import CASES, HardCase, case_named, run_case


def _param(case: HardCase):
    return pytest.param(case, id=case.name, marks=[pytest.mark.slow] if case.slow else [])


@pytest.mark.parametrize("case", [_param(c) for c in CASES])
def test_hard_case(case):
    result = run_case(case)
    assert result.passed, "\n".join(result.failures)
    names = [c.name for c in result.checks]
    for required in ("finite", "polymer", "switching", "steps", "refinement"):
        assert required in names
    if case.model == "full":
        assert "widths" in names and "limit of the" in case.refine_what
    assert result.steps > 0 and math.isfinite(result.wall)


def test_every_case_is_documented_once():
    names = [c.name for c in CASES]
    assert len(names) == len(set(names))
    for c in CASES:
        assert c.what and c.why_hard and c.expected, c.name
        assert c.model in ("reduced", "full")
        assert c.period_rtol > 0 and c.max_steps > 0
    # the list: each kind of hard case is present
    for needle in ("B=50", "Q=1000", "Q=0", "E=0.99", "m=1", "Phi_inf=3", "dtau<T",
                   "graze Y*", "long run", "full fast water", "full coarse grid",
                   "full fine grid"):
        assert case_named(needle)
    assert case_named("long run").message is not None
    assert all(c.sliding for c in CASES if c.model == "full")
    assert not any(c.sliding for c in CASES if c.model == "reduced")


def test_a_chattering_trace_fails_the_switching_check():
    # the check itself: two switches of gel 1 0.001 apart with no slide-in is repeated
    # switching; the same pair where the second starts a documented slide passes
    import numpy as np

    from hgchan.analysis.accuracy.hard_cases import CaseRun, check_switching
    from hgchan.channel.base import ChannelTrace, EventLog
    from hgchan.scenes import Scene

    def run(kinds, times, gels):
        ev = EventLog(np.array(times), np.array(gels), np.array(kinds, dtype=object),
                      np.zeros(len(times), bool))
        z = np.zeros((2, 2))
        tr = ChannelTrace("s", "full", np.array([0.0, 1.0]), z, z, z + 1, z + 1,
                          np.zeros(2), ev)
        return CaseRun(Scene(), tr, None, 0.0, 0.0, {})

    strict = HardCase("x", "x", "x", "x", min_switch_interval=0.01)
    documented = HardCase("y", "y", "y", "y", min_switch_interval=0.01, sliding=True)
    chatter = run(["deswell", "reswell"], [1.0, 1.001], [0, 0])
    assert not check_switching(strict, chatter).ok
    assert not check_switching(documented, chatter).ok
    slide = run(["reswell", "deswell", "slide-in", "slide-out"], [1.0, 1.001, 1.001, 1.2],
                [0, 0, 0, 0])
    assert check_switching(documented, slide).ok
    assert not check_switching(strict, slide).ok  # sliding not documented there
