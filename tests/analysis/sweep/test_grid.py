"""Sweep grids (hgchan.analysis.sweep.grid): the grammar of ``--grid FIELD=VALUES``, and
the setting axes ``--grid receiver=...``, ``--grid sync=...`` (and ``decoder``).

What is checked, and against what:

- the forms of the grammar, and each bad item named with what is wrong;
- the zero-crossing cells of a grid with a receiver axis have bit for bit the counts of
  the same grid without the axis (same seeds: a setting axis is in the cell key, not in
  the seed), which runs on the batch path;
- the crossing-times cells have the counts of the same seeded messages sent here, one by
  one, through :func:`hgchan.link.send_symbols` with that receiver: the messages are
  redrawn from ``SeedSequence([seed, *sha256(key)[:16]])`` as the module docstring of
  :mod:`hgchan.analysis.sweep` states, and the counts tallied by hand;
- a sync axis reaches :func:`~hgchan.link.send_symbols` (the batch path refuses it);
- bad values name the grid item and the value. The cells' keys and seeds are in
  test_tasks.py, run keys in test_settings.py.

Cells are small (Q = 40, 40 symbols in two messages at dtau 60 and 120).
"""

from __future__ import annotations

import hashlib
import json
import struct

import numpy as np
import pytest

from hgchan.analysis.store import ResultStore
from hgchan.analysis.sweep import (DEFAULT_GRID, SweepSettings, cell_tasks, parse_grid,
                                   run_cell, run_sweep)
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


def test_parse_grid_forms():
    q, dtau, levels, codec = parse_grid(["Q=logspace(-3,3,13)", "dtau = 25, 50,100",
                                         "levels=[0,0.2,0.4],[0,0.15,0.3]",
                                         'protocol.name="a","b"'])
    assert (q.target, q.key, len(q.values)) == ("scene", "Q", 13)
    assert q.values == pytest.approx(10.0 ** np.linspace(-3, 3, 13))
    assert (dtau.target, dtau.values) == ("protocol", (25, 50, 100))
    assert levels.values == ([0, 0.2, 0.4], [0, 0.15, 0.3])
    assert (codec.target, codec.key, codec.values) == ("protocol", "name", ("a", "b"))
    (lin,) = parse_grid(["guard=linspace(0, 50, 3)"])
    assert lin.values == (0.0, 25.0, 50.0)


@pytest.mark.parametrize("item,needle", [
    ("Qx=1,2", "unknown field 'Qx'"),
    ("Q", "expected FIELD=VALUES"),
    ("Q=", "no values"),
    ("Q=logspace(1,2)", "three arguments"),
    ("Q=logspace(a,2,3)", "needs numbers"),
    ("Q=1,,2", "empty value"),
    ("Q=1,1", "repeated values"),
])
def test_bad_grid_items_name_the_item(item, needle):
    with pytest.raises(InputError) as info:
        parse_grid([item])
    assert info.value.field == "grid" and info.value.value == item
    assert needle in info.value.message


def test_invalid_values_name_the_grid_item():
    with pytest.raises(InputError, match="dtau=-5"):
        cell_tasks(SCENE, PROTOCOL, parse_grid(["Q=1", "dtau=10,-5"]), SETTINGS)
    with pytest.raises(InputError, match="levels"):
        cell_tasks(SCENE, PROTOCOL, parse_grid(["levels=[0,0.5]"]), SETTINGS)
    with pytest.raises(InputError, match="appears twice"):
        parse_grid(["Q=1", "scene.Q=2"])


def test_default_grid_parses():
    axes = parse_grid(DEFAULT_GRID)
    assert [a.name for a in axes] == ["Q", "dtau"]
    assert len(cell_tasks(SCENE, PROTOCOL, axes, SETTINGS)) == 13 * 5
