"""The receiver's record of a long send (issue 21: a 5000-character message in bounded
memory): :meth:`hgchan.channel.integrator.ChunkedRun._store` keeps the rows where the
polymer fractions or the strain change, and enough others that the phase receivers' grid
is unchanged.

The expected values come from the full record of the same run (every step kept): the
compacted widths must be the same piecewise-linear function, and the decoded message the
same per-window periods. The row-count guarantee is checked against the grid rule the
phase receivers use (:mod:`hgchan.receiver._signal`), not against the constant itself.
"""

from __future__ import annotations

import numpy as np
import pytest

from hgchan.channel.integrator import MIN_KEPT_ROWS, ChunkedRun


class _Rows(ChunkedRun):
    """A ChunkedRun with no compiled core: only its record keeping (``_store``)."""

    def __init__(self, keep_columns):  # noqa: D107 (no dataclass set-up: no kernel)
        self.keep_columns = keep_columns
        self.rec_width = 3
        self.rows, self._index, self._needed = [], [], []
        self.rows_seen, self._stride, self._spare = 0, 1, 0
        self._tail = None  # the spaced record's (min_spacing) held-back last row


def _piecewise_rows(n: int, rng: np.random.Generator) -> np.ndarray:
    """Rows (t, x, level): x varies every row, level is piecewise constant with jump pairs
    (two rows at one time, the level before and after) about every 300 rows."""
    t = np.cumsum(rng.uniform(0.01, 0.2, n))
    jumps = np.sort(rng.choice(np.arange(5, n - 5), size=n // 300, replace=False))
    t[jumps + 1] = t[jumps]  # a jump pair: the same time twice
    level = np.cumsum(np.isin(np.arange(n), jumps + 1)).astype(float) % 2 + 1.0
    return np.column_stack([t, rng.normal(size=n), level])


@pytest.mark.parametrize("n", [5_000, 400_000])
def test_the_kept_level_is_the_full_records_function(n, rng):
    """Stored in chunks of 4096 like the core's buffer: the kept rows' level, linearly
    interpolated, equals the full record's at 10^5 random times and at every jump, and
    every jump pair is kept."""
    rows = _piecewise_rows(n, rng)
    run = _Rows(keep_columns=(2,))
    for k in range(0, n, 4096):
        run._store(rows[k:k + 4096])
    kept = run.trace_rows()
    assert run.rows_seen == n
    probe = np.sort(np.r_[rng.uniform(rows[0, 0], rows[-1, 0], 100_000), rows[:, 0]])
    assert np.array_equal(np.interp(probe, kept[:, 0], kept[:, 2]),
                          np.interp(probe, rows[:, 0], rows[:, 2]))
    pair = np.flatnonzero(np.diff(rows[:, 0]) == 0)
    assert pair.size > 10
    # column 1 is random, so it names a row: both rows of every jump pair are kept, and
    # every kept row is a row of the full record
    assert np.isin(rows[np.r_[pair, pair + 1], 1], kept[:, 1]).all()
    assert np.isin(kept[:, 1], rows[:, 1]).all()
    assert np.all(np.diff(kept[:, 0]) >= 0)
    if n <= 2 * MIN_KEPT_ROWS:
        assert np.array_equal(kept, rows) and not run.compacted  # short: every row
    else:
        assert run.compacted and MIN_KEPT_ROWS <= len(kept) < n / 2


def test_a_compacted_record_gives_the_phase_receivers_the_same_grid():
    """The phase receivers average over min(2^18, max(2^13, 4 N)) cells (_signal.uniform):
    a compacted record keeps at least MIN_KEPT_ROWS rows, so 4 N reaches the cap as the
    full record (compacted only above 2 MIN_KEPT_ROWS rows) does."""
    from hgchan.receiver import _signal

    assert 4 * MIN_KEPT_ROWS >= _signal._MAX_GRID


def test_a_medium_message_decodes_with_the_same_periods_both_ways():
    """40 letters (30 000 tau, about 2e5 steps, compacted to about 1.3e5 rows): every
    window's crossings and period, and the decoded text, equal those of the full record
    (zero-crossing receiver: a crossing at a jump pair is the jump time itself)."""
    from hgchan.link import send
    from hgchan.protocols import load_protocol
    from hgchan.scenes import load_scene

    sc, pr = load_scene("paper-send-signal"), load_protocol("paper-ternary")
    text = "TWO GELS SIT AT THE ENDS OF A CLOSED BOX"
    full = send(text, sc, pr, record=True)
    kept = send(text, sc, pr)  # long enough that the link keeps the receiver's record
    assert full.trace.extra["record"] == "every step"
    assert kept.trace.extra["record"] == "receiver"
    assert kept.trace.stats["rows"] < 0.7 * full.trace.stats["rows"]
    assert kept.trace.stats["rows_computed"] == full.trace.stats["rows"]
    for a, b in zip(full.window_periods.windows, kept.window_periods.windows, strict=True):
        assert np.array_equal(a.crossings, b.crossings)
        assert a.period == b.period or (np.isnan(a.period) and np.isnan(b.period))
        assert a.status == b.status
    assert kept.decoded_text == full.decoded_text and full.ok
    assert np.array_equal(kept.trace.events.t, full.trace.events.t)


def test_a_short_send_keeps_every_step():
    from hgchan.link import send
    from hgchan.protocols import load_protocol
    from hgchan.scenes import load_scene

    tx = send("PRR", load_scene("paper-send-signal"), load_protocol("paper-ternary"))
    assert tx.trace.extra["record"] == "every step"
    assert tx.trace.stats["rows"] == tx.trace.stats["rows_computed"] == tx.trace.t.size


def test_lumped_swelling_keeps_every_step_and_is_estimated_so():
    """Phi relaxes at every step with lumped swelling: the receiver's record would keep
    every row, so a long send keeps the full record and its full estimate."""
    from hgchan import budget
    from hgchan.channel.reduced import ReducedChannel
    from hgchan.scenes import load_scene

    from hgchan.transmitter import StrainSchedule

    channel = ReducedChannel(load_scene("paper-send-signal").replace(swelling="lumped"))
    channel.keep_for_receiver(2.25e5)
    assert channel.record is True
    channel.record = "receiver"  # asked for explicitly: estimated as the full record
    asked = []
    check = channel.check_budget
    channel.check_budget = lambda *a, **k: asked.append(k["record"]) or check(*a, **k)
    channel.transmit(StrainSchedule.constant(0.0, 5.0))
    assert asked == [True]


def test_record_must_be_true_false_or_receiver():
    from hgchan.channel.reduced import ReducedChannel
    from hgchan.errors import InputError
    from hgchan.scenes import load_scene

    with pytest.raises(InputError, match="record"):
        ReducedChannel(load_scene("paper-send-signal"), record="some")
