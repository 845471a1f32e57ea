"""The cells of a grid (hgchan.analysis.sweep.tasks): one task per point of the product
of the axes, in grid order (last axis fastest), keyed by the normalised values; a setting
axis is in the cell key but not in the seed; combinations checked before the sweep starts.
"""

from __future__ import annotations

import json

import pytest

from hgchan.analysis.sweep import SweepSettings, cell_tasks, parse_grid
from hgchan.analysis.sweep.tasks import EAGER_GRID_CELLS, CellGrid
from hgchan.errors import InputError
from hgchan.protocols import load_protocol
from hgchan.scenes import load_scene

SCENE = load_scene("paper-send-signal")
PROTOCOL = load_protocol("paper-ternary")
BASE = ["Q=40", "dtau=60,120"]
SETTINGS = SweepSettings(max_symbols=40, batch=20, seed=3)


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


def test_a_clock_beyond_the_sync_search_is_refused_before_the_sweep_starts():
    """Preamble sync searches slots of (1 ± 0.035) Δτ (hgchan.receiver.sync.CLOCK_RANGE):
    a cell whose sender's clock lies outside would fail when computed; the grid refuses it
    at once, naming the grid item, and a fixed clock_error names the field itself. The
    same clock under known sync is a valid cell."""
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


def test_cells_come_in_grid_order_with_normalised_keys():
    """Q = 1, 40 and dtau = 60, 120: the last axis fastest, the values as the models
    normalise them (1 -> 1.0), the key the sorted JSON of the values; the cost is the
    slot (dtau + guard) times max_symbols."""
    grid = cell_tasks(SCENE, PROTOCOL, parse_grid(["Q=1,40", "dtau=60,120"]), SETTINGS)
    assert isinstance(grid, CellGrid) and grid.eager and len(grid) == 4
    keys = [t.cell_key for t in grid]
    assert keys == ['{"Q":1.0,"dtau":60.0}', '{"Q":1.0,"dtau":120.0}',
                    '{"Q":40.0,"dtau":60.0}', '{"Q":40.0,"dtau":120.0}']
    assert list(grid.keys()) == keys and grid[-1].cell_key == keys[-1]
    assert [t.cell_key for t in grid[1:3]] == keys[1:3]
    assert grid[0].scene["Q"] == 1.0 and grid[1].protocol["dtau"] == 120.0
    assert grid[1].cost == (120.0 + PROTOCOL.guard) * SETTINGS.max_symbols
    assert all(t.seed_key is None and t.rng_key == t.cell_key for t in grid)
    with pytest.raises(IndexError):
        grid[4]


def test_a_large_grid_is_built_lazily_with_the_same_keys():
    """Above EAGER_GRID_CELLS the cells are validated as they are taken; their keys do
    not need the models, and agree with the built tasks'."""
    n = EAGER_GRID_CELLS // 50 + 1
    q = ",".join(str(1 + k) for k in range(n))
    grid = cell_tasks(SCENE, PROTOCOL, parse_grid([f"Q={q}", "dtau=" + ",".join(
        str(60 + k) for k in range(51))]), SETTINGS)
    assert not grid.eager and len(grid) == n * 51 > EAGER_GRID_CELLS
    for i in (0, 51, len(grid) - 1):
        assert grid.key(i) == grid[i].cell_key
    assert json.loads(grid.key(52)) == {"Q": 2.0, "dtau": 61.0}
