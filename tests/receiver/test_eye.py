"""Eye-diagram points (hgchan.receiver.eye): each period between successive events, at
the time its end has within its symbol slot, with that slot's symbol."""

import numpy as np
from hypothesis import given, settings, strategies as st

from hgchan.receiver.eye import eye_points


def test_points_by_hand():
    """Events 30, 80, 150, 260, 390 in slots [0, 100), [100, 200), [200, 300) sent 1, 0, 2.
    Periods end at 80 (slot 0: phase 80, T = 50), 150 (slot 1: 50, 70), 260 (slot 2: 60,
    110); 390 is past the last slot and dropped."""
    p = eye_points([30.0, 80.0, 150.0, 260.0, 390.0], [0.0, 100.0, 200.0, 300.0], [1, 0, 2])
    assert p.phase.tolist() == [80.0, 50.0, 60.0]
    assert p.period.tolist() == [50.0, 70.0, 110.0]
    assert p.symbol.tolist() == [1, 0, 2]


def test_an_end_on_a_slot_edge_belongs_to_the_slot_it_opens():
    p = eye_points([50.0, 100.0], [0.0, 100.0, 200.0], [1, 2])
    assert (p.phase.tolist(), p.symbol.tolist()) == ([0.0], [2])


def test_fewer_than_two_events_give_no_points():
    for events in ([], [5.0]):
        p = eye_points(events, [0.0, 100.0], [1])
        assert p.phase.size == p.period.size == p.symbol.size == 0


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(0.0, 1000.0), min_size=2, max_size=40, unique=True),
       st.integers(1, 8))
def test_every_point_lies_in_its_slot(events, n_slots):
    events = sorted(events)
    edges = np.linspace(0.0, 1000.0, n_slots + 1)
    symbols = np.arange(n_slots) % 3
    p = eye_points(events, edges, symbols)
    slot = edges[1] - edges[0]
    assert np.all((p.phase >= 0) & (p.phase < slot + 1e-9))
    assert np.all(p.period > 0)
    assert p.period.sum() <= events[-1] - events[0] + 1e-9
    ends = np.array(events[1:])
    assert p.period.size == np.sum(ends < 1000.0)
