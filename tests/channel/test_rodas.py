"""The integrator core's event-location helpers (hgchan.channel._rodas).

References: cubics whose roots and slopes are known in closed form (a cubic is its own
Hermite interpolant, so the located root must be exact to the iteration's tolerance), and
the bracket rules of a safeguarded root finder (every trial strictly inside the bracket).
"""

from __future__ import annotations

import numpy as np
import pytest

from hgchan.channel import _rodas as core


@pytest.mark.parametrize("root", [0.05, 0.3, 0.5, 0.93])
@pytest.mark.parametrize("curv", [0.0, 1.0, -1.2])
def test_hermite_root_is_exact_on_cubics(root, curv):
    # g(theta) = (theta - root)(1 + curv theta + theta^2): increasing through its one root
    def g(th):
        return (th - root) * (1.0 + curv * th + th * th)

    def dg(th):
        return (1.0 + curv * th + th * th) + (th - root) * (curv + 2.0 * th)

    assert all(dg(th) > 0.0 for th in np.linspace(0.0, 1.0, 101))  # one simple root
    th, dp = core.hermite_root(g(0.0), g(1.0), dg(0.0), dg(1.0))
    assert abs(th - root) <= 2e-9
    assert g(th) >= 0.0  # the end of the bracket that has crossed
    assert dp == pytest.approx(dg(root), rel=1e-7)


def test_hermite_root_stays_in_the_step_with_misleading_slopes():
    # slopes pointing the wrong way: the interpolant wiggles, the root is still in (0, 1]
    th, _ = core.hermite_root(-1.0, 1.0, -30.0, -30.0)
    assert 0.0 < th <= 1.0


def test_next_trial_follows_hermite_newton_then_secant_inside_the_bracket():
    h, th, dp = 2.0, 0.25, 4.0
    lo, hi, glo, ghi = 0.0, 2.0, -1.0, 3.0
    assert core.next_trial(0, th, dp, h, 0.0, 0.0, 0.0, 0.0, lo, hi, glo, ghi) == 0.5
    # Newton from (0.5, g = 0.2) with dg/dh = dp / h = 2: 0.5 - 0.1
    assert core.next_trial(1, th, dp, h, 0.5, 0.2, 0.0, 0.0, 0.0, 0.5, glo, 0.2) == \
        pytest.approx(0.4)
    # secant through (0.5, 0.2) and (0.4, -0.05): root at 0.42
    assert core.next_trial(2, th, dp, h, 0.4, -0.05, 0.5, 0.2, 0.4, 0.5, -0.05, 0.2) == \
        pytest.approx(0.42)
    # a secant outside the bracket falls back to regula falsi on the bracket
    hx = core.next_trial(2, th, dp, h, 0.4, -0.05, 0.41, -0.049, 0.4, 0.5, -0.05, 0.2)
    assert hx == pytest.approx(0.5 - 0.2 * 0.1 / 0.25)
    # a zero slope (no Newton step) too
    hx = core.next_trial(1, th, 0.0, h, 0.5, 0.2, 0.0, 0.0, 0.0, 0.5, -1.0, 0.2)
    assert 0.0 < hx < 0.5
