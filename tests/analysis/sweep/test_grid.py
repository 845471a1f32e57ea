"""Setting axes of a sweep: ``--grid receiver=...``, ``--grid sync=...`` (and ``decoder``).

What is checked, and against what:

- the zero-crossing cells of a grid with a receiver axis have bit for bit the counts of
  the same grid without the axis (same seeds: a setting axis is in the cell key, not in
  the seed), which runs on the batch path;
- the crossing-times cells have the counts of the same seeded messages sent here, one by
  one, through :func:`hgchan.link.send_symbols` with that receiver: the messages are
  redrawn from ``SeedSequence([seed, *sha256(key)[:16]])`` as the module docstring of
  :mod:`hgchan.analysis.sweep` states, and the counts tallied by hand;
- a sync axis reaches :func:`~hgchan.link.send_symbols` (the batch path refuses it);
- bad values name the grid item and the value; the run key of a run without setting
  axes is unchanged (earlier stores stay valid).

Cells are small (Q = 40, 40 symbols in two messages at dtau 60 and 120).
"""

from __future__ import annotations

import hashlib
import json
import struct

import numpy as np
import pytest

from hgchan.analysis import sweep as sweep_mod
from hgchan.analysis.store import ResultStore
from hgchan.analysis.sweep import (SweepSettings, cell_tasks, parse_grid, run_cell,
                                   run_key, run_sweep)
from hgchan.fastlink.batch import batch_unsupported
from hgchan.errors import InputError
from hgchan.link import send_symbols
from hgchan.protocols import load_protocol
from hgchan.scenes import load_scene

SCENE = load_scene("paper-send-signal")
PROTOCOL = load_protocol("paper-ternary")
BASE = ["Q=40", "dtau=60,120"]
SETTINGS = SweepSettings(max_symbols=40, batch=20, seed=3)
COUNTS = ("symbols", "errors", "erasures", "bit_errors", "bits", "messages", "strain_n",
          "confusion")


def counts(store: ResultStore, key: str) -> dict[str, dict]:
    return {c["cell_key"]: {k: c[k] for k in COUNTS} for c in store.cells(key)}


def test_setting_axes_parse_and_validate():
    axes = parse_grid(["receiver=zero-crossing,crossing-times,hilbert", "sync=known,preamble",
                       "settings.decoder=formula", "dtau=40,60,120"])
    assert [(a.target, a.key) for a in axes] == [
        ("settings", "receiver"), ("settings", "sync"), ("settings", "decoder"),
        ("protocol", "dtau")]
    assert axes[0].values == ("zero-crossing", "crossing-times", "hilbert")
    for item, value in (("receiver=zero-crossing,nope", "'nope'"), ("sync=later", "'later'"),
                        ("decoder=guess", "'guess'")):
        with pytest.raises(InputError) as err:
            parse_grid([item])
        assert err.value.field == "grid" and value in str(err.value) and item in str(err.value)
    with pytest.raises(InputError, match="receiver: unknown receiver"):
        SweepSettings(receiver="nope")
    with pytest.raises(InputError, match="sync: must be one of known, preamble"):
        SweepSettings(sync="later")


def test_run_keys_of_runs_without_setting_axes_are_unchanged():
    assert {"receiver", "sync"}.isdisjoint(SweepSettings().to_dict())
    assert SweepSettings(receiver="hilbert").to_dict()["receiver"] == "hilbert"
    assert run_key(SCENE, PROTOCOL, SweepSettings(sync="preamble", decoder="template")) \
        != run_key(SCENE, PROTOCOL, SweepSettings(decoder="template"))


def test_receiver_is_in_the_cell_key_not_in_the_seed():
    grid = cell_tasks(SCENE, PROTOCOL, parse_grid(["receiver=zero-crossing,crossing-times",
                                                   *BASE]), SETTINGS)
    plain = cell_tasks(SCENE, PROTOCOL, parse_grid(BASE), SETTINGS)
    assert len(grid) == 4 and len({t.cell_key for t in grid}) == 4
    for task in grid:
        assert json.loads(task.cell_key)["receiver"] == task.settings.receiver
        assert task.rng_key in {p.cell_key for p in plain}
    assert [t.settings.receiver for t in grid] == ["zero-crossing"] * 2 + ["crossing-times"] * 2


def test_sync_preamble_needs_a_preamble_that_can_synchronise():
    # paper-ternary's preamble is 0, 1, 2: too short (receiver/sync.py: MIN_PREAMBLE = 8)
    with pytest.raises(InputError, match="sync 'preamble' with the formula decoder"):
        cell_tasks(SCENE, PROTOCOL, parse_grid(["sync=known,preamble", "dtau=60"]),
                   SweepSettings())
    # the template decoder sends a de Bruijn preamble: 2 x 9 symbols holding every level
    grid = cell_tasks(SCENE, PROTOCOL, parse_grid(["sync=known,preamble", "dtau=60"]),
                      SweepSettings(decoder="template"))
    assert [t.settings.sync for t in grid] == ["known", "preamble"]


def test_sync_axis_goes_to_the_per_message_path(monkeypatch):
    assert batch_unsupported(SCENE, PROTOCOL, "formula", sync="known") is None
    assert "sync 'preamble'" in batch_unsupported(SCENE, PROTOCOL, "formula",
                                                  sync="preamble")
    grid = cell_tasks(SCENE, PROTOCOL, parse_grid(["sync=preamble", "dtau=60"]),
                      SweepSettings(decoder="template", max_symbols=10, batch=10))
    seen = {}

    class Sent(Exception):
        pass

    def record(symbols, scene, protocol, **kw):
        seen.update(kw)
        raise Sent

    monkeypatch.setattr("hgchan.link.send_symbols", record)
    with pytest.raises(Sent):
        run_cell(grid[0])
    assert seen["sync"] == "preamble" and seen["receiver"] == "zero-crossing"
    assert seen["decoder"] == "template"


def _messages(seed: int, key: str, n: int, batch: int, radix: int):
    """The messages of a cell, redrawn as the sweep's module docstring states: symbols,
    then one noise seed, per message, from SeedSequence([seed, *sha256(key)[:16]])."""
    words = struct.unpack("<4I", hashlib.sha256(key.encode()).digest()[:16])
    rng = np.random.default_rng(np.random.SeedSequence([seed, *words]))
    out = []
    for _ in range(n // batch):
        symbols = rng.integers(0, radix, batch)
        out.append((symbols, int(rng.integers(0, 2**32, 1)[0])))
    return out


def test_receiver_axis_counts(tmp_path):
    with ResultStore(tmp_path / "plain.sqlite") as store:
        plain = counts(store, run_sweep(store, SCENE, PROTOCOL, parse_grid(BASE),
                                        SETTINGS).run_key)
    axes = parse_grid(["receiver=zero-crossing,crossing-times", *BASE])
    with ResultStore(tmp_path / "axis.sqlite") as store:
        summary = run_sweep(store, SCENE, PROTOCOL, axes, SETTINGS)
        assert not summary.failed
        cells = {c["cell_key"]: c for c in store.cells(summary.run_key)}
    assert len(cells) == 4
    for dtau in (60.0, 120.0):
        base_key = json.dumps({"Q": 40.0, "dtau": dtau}, sort_keys=True,
                              separators=(",", ":"))
        zc = cells[json.dumps({"Q": 40.0, "dtau": dtau, "receiver": "zero-crossing"},
                              sort_keys=True, separators=(",", ":"))]
        assert {k: zc[k] for k in COUNTS} == plain[base_key]          # bit for bit

        ct = cells[json.dumps({"Q": 40.0, "dtau": dtau, "receiver": "crossing-times"},
                              sort_keys=True, separators=(",", ":"))]
        protocol = load_protocol("paper-ternary", {"dtau": dtau})
        confusion = np.zeros((3, 4), dtype=int)      # last column: erasures
        for symbols, noise in _messages(3, base_key, 40, 20, 3):
            tx = send_symbols(symbols, SCENE, protocol, receiver="crossing-times",
                              noise_seed=noise, rtol=1e-5, atol=1e-8)
            for sent, got in zip(tx.sent_symbols, tx.decoded.symbols):
                confusion[sent, got if got >= 0 else 3] += 1
        errors = int(confusion.sum() - np.trace(confusion[:, :3]))
        assert (ct["symbols"], ct["errors"], ct["erasures"]) == (
            40, errors, int(confusion[:, 3].sum()))
        assert np.array_equal(np.asarray(ct["confusion"]), confusion)
    # the receivers differ where the windows are short (dtau 60: zero-crossing erases
    # about half the windows, sweep.DEFAULT_GRID's notes), so the axis is not ignored
    assert cells['{"Q":40.0,"dtau":60.0,"receiver":"crossing-times"}']["confusion"] != \
        cells['{"Q":40.0,"dtau":60.0,"receiver":"zero-crossing"}']["confusion"]


def test_a_clock_beyond_the_sync_search_is_refused_before_the_sweep_starts():
    """Preamble sync searches slots of (1 ± 0.035) Δτ (hgchan.receiver.sync.CLOCK_RANGE):
    a cell whose sender's clock lies outside would fail when computed; the grid refuses it
    at once, naming the grid item, and a fixed clock_error names the field itself. The
    same clock under known sync is a valid cell."""
    from hgchan.analysis.sweep import SweepSettings, cell_tasks, parse_grid
    from hgchan.errors import InputError
    from hgchan.protocols import load_protocol
    from hgchan.scenes import load_scene

    scene, protocol = load_scene("paper-send-signal"), load_protocol("paper-ternary")
    pre = SweepSettings(decoder="template", sync="preamble")
    with pytest.raises(InputError) as err:
        cell_tasks(scene, protocol, parse_grid(["clock_error=0.02,0.05"]), pre)
    assert err.value.field == "grid" and "clock_error" in str(err.value.value)
    with pytest.raises(InputError) as err:
        cell_tasks(scene.replace(clock_error=-0.05), protocol, parse_grid(["dtau=250"]), pre)
    assert err.value.field == "clock_error" and err.value.value == -0.05
    assert len(list(cell_tasks(scene, protocol, parse_grid(["clock_error=0.02,0.03"]), pre))) == 2
    known = SweepSettings(decoder="template")
    assert len(list(cell_tasks(scene, protocol, parse_grid(["clock_error=0.05"]), known))) == 1
