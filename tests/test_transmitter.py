"""Transmitter: symbols -> piecewise-constant strain schedule."""

import numpy as np
import pytest

from hgchan.errors import InputError
from hgchan.transmitter import StrainSchedule, transmit


def test_schedule_holds_each_level_for_one_slot():
    s = transmit([1, 2, 1, 2, 0, 0, 2, 0, 0], [0.0, 0.2, 0.4], 250.0)
    assert s.n_slots == 9 and s.duration == 2250.0
    assert np.allclose(s.switch_times, 250.0 * np.arange(10))
    assert np.allclose(s.levels, [0.2, 0.4, 0.2, 0.4, 0, 0, 0.4, 0, 0])
    # right-continuous at the switches
    assert s.strain_at(249.999) == 0.2 and s.strain_at(250.0) == 0.4
    assert s.strain_at(10_000.0) == 0.0
    assert np.allclose(s.windows(), np.column_stack([s.switch_times[:-1], s.switch_times[1:]]))


def test_guard_and_preamble():
    s = transmit([2, 0], [0.0, 0.1, 0.2], 100.0, guard=20.0, preamble=[0, 1, 2])
    assert s.n_slots == 5 and s.preamble == 3
    assert np.allclose(s.switch_times, 120.0 * np.arange(6))
    assert np.allclose(s.windows()[:, 0], 120.0 * np.arange(5) + 20.0)
    assert s.message_symbols.tolist() == [2, 0]
    assert s.symbols.tolist() == [0, 1, 2, 2, 0]


@pytest.mark.parametrize("args,field", [
    (([3], [0.0, 0.1, 0.2], 10.0), "symbols[0]"),
    (([], [0.0, 0.1], 10.0), "symbols"),
    (([0], [0.0, 0.1], 0.0), "dtau"),
    (([1], [0.0, 1.0], 10.0), "schedule.levels"),
])
def test_bad_input(args, field):
    with pytest.raises(InputError) as info:
        transmit(*args)
    assert info.value.field == field


def test_constant_schedule():
    s = StrainSchedule.constant(0.3, 500.0)
    assert s.n_slots == 1 and s.duration == 500.0 and s.levels[0] == 0.3
    with pytest.raises(InputError, match="duration"):
        StrainSchedule.constant(0.3, -1.0)
