"""How a receiver judges one window: status, tolerance and quality (receiver.base)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hgchan.errors import InputError
from hgchan.receiver import make_receiver
from hgchan.receiver.base import judge_window


def judge(periods, settled=None, **kw):
    periods = np.asarray(periods, dtype=float)
    settled = np.ones(periods.size, bool) if settled is None else np.asarray(settled)
    return judge_window(0, 0.0, 1.0, np.empty(0), periods, settled,
                        **{"tolerance": 0.1, **kw})


def test_consistent_periods_are_ok_with_full_quality():
    wp = judge([50.0, 51.0, 49.0])
    assert wp.status == "ok" and wp.period == 50.0 and wp.quality == 1.0


def test_periods_beyond_the_tolerance_are_flagged_not_passed():
    # 40 and 60 around a median of 50 deviate by 20 % > 10 %: flagged, estimate kept
    wp = judge([40.0, 50.0, 60.0])
    assert wp.status == "inconsistent" and wp.period == 50.0
    assert wp.quality == pytest.approx(1 / 3)  # one of three periods within 10 %


def test_rejected_events_lower_the_quality():
    # q = (fraction within) / (1 + r / (n + 1)) = 1 / (1 + 3 / 3) = 1/2
    assert judge([50.0, 50.0], rejected=3).quality == pytest.approx(0.5)


def test_no_period_is_an_erasure_of_quality_zero():
    wp = judge([])
    assert wp.status == "no-oscillation" and math.isnan(wp.period) and wp.quality == 0.0


def test_unsettled_window():
    assert judge([50.0], settled=[False]).status == "unsettled"
    assert judge([50.0], settled=[False], unsettled_ok=True).status == "ok"


@pytest.mark.parametrize("bad", [0, -0.1, "x", math.nan])
def test_bad_tolerance_names_the_field(bad):
    with pytest.raises(InputError) as info:
        make_receiver("zero-crossing", tolerance=bad)
    assert info.value.field == "tolerance"
