"""A recording run stops itself at the memory limit (ChunkedRun.max_bytes): the estimate
before a run (hgchan.budget) can be low, and the memory a run uses must be bounded even
then.

The case: ``kappa1 = 30`` makes gel 1 oscillate 30 times faster than the default scene
(hgchan.budget.speed_factor), and a recorded PRR keeps about 30 times the default's rows
(2250 tau at ~7 rows per tau by default: ~16 000 rows of 8 columns, 1 MB; at kappa1 = 30,
several hundred thousand). The estimate is made blind to that here (``scene_speed``
patched to 1: what every estimate was before the factor), and the memory limit set so
that the blind estimate passes and the real record does not fit.
"""

from __future__ import annotations

import re

import pytest

from hgchan import budget
from hgchan.errors import InputError


def _send(scene):
    from hgchan.link import send
    from hgchan.protocols import load_protocol

    return send("PRR", scene, load_protocol("paper-ternary"), record=True)


def test_a_run_that_keeps_more_than_estimated_stops_at_the_limit(monkeypatch):
    from hgchan.scenes import load_scene

    scene = load_scene("paper-send-signal").replace(kappa1=30.0)
    monkeypatch.setattr(budget, "scene_speed", lambda scene: 1.0)
    # the blind estimate: ~5.4 MB with COPIES; the guard: (limit - BASE) / COPIES = 4 MiB
    monkeypatch.setenv("HGCHAN_MEMORY_LIMIT", str(budget.BASE_BYTES + 12 * 2**20))
    with pytest.raises(InputError) as info:
        _send(scene)
    err = info.value
    assert err.field == "duration"
    words = str(err).split()
    assert "kept" in words and "stopped" in str(err)
    # it stopped early, and said where: "by tau T of D"
    at = float(words[words.index("by") + 2])
    of = float(words[words.index("by") + 4])
    assert 0 < at < of, str(err)
    # and it stopped at the limit: what it kept is at most the guard's bytes, (limit -
    # BASE) / COPIES = 4 MiB, plus the one chunk it stored last (the buffer's 4096 rows of
    # 8 columns, 0.25 MiB)
    size = re.search(r"kept ([\d.]+) (B|KiB|MiB|GiB)", str(err))
    kept = float(size.group(1)) * {"B": 1, "KiB": 2**10, "MiB": 2**20, "GiB": 2**30}[
        size.group(2)]
    assert 4 * 2**20 < kept <= 4.25 * 2**20, str(err)


def test_the_same_run_fits_an_honest_estimate_or_a_larger_limit(monkeypatch):
    """The guard refuses nothing that fits: the same send under a limit that holds its
    record runs to the end and decodes (the guard's threshold is the limit, not the
    estimate)."""
    from hgchan.scenes import load_scene

    scene = load_scene("paper-send-signal").replace(kappa1=30.0)
    monkeypatch.setattr(budget, "scene_speed", lambda scene: 1.0)
    monkeypatch.setenv("HGCHAN_MEMORY_LIMIT", str(budget.BASE_BYTES + 600 * 2**20))
    tx = _send(scene)
    assert tx.trace.t[-1] - tx.trace.t[0] > 2000
    assert tx.trace.t.size > 30 * 7.1 * 1000  # the fast gel's many rows were all kept
