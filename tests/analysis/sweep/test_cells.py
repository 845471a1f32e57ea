"""The full model in sweeps: a full-model scene goes through the per-message path, and its
grid can be set (``cells``).

Reference for the grid: the accuracy ladder on ``short-gap-full`` (``hgchan accuracy
--scene short-gap-full --set dtau=500 --decoder calibrated --quick``) gives window-period
errors of 2.2e-5 at 8 cells and 4.7e-6 at 16 against 32 cells per subdomain, while the
steady periods of the three levels (134.5, 119.5, 100.7 tau) lie 11-16 % apart: the
decisions at 8 and 16 cells must be the same, and the mean periods within 1e-4.
"""

from __future__ import annotations

import math

import pytest

from hgchan.analysis.sweep import SweepSettings, cell_tasks, parse_grid, run_cell
from hgchan.errors import InputError
from hgchan.protocols import load_protocol
from hgchan.scenes import load_scene

SCENE = load_scene("short-gap-full")
PROTOCOL = load_protocol("paper-ternary")


def _cell(cells: int) -> dict:
    settings = SweepSettings(max_symbols=6, batch=6, decoder="calibrated", cells=cells)
    (task,) = cell_tasks(SCENE, PROTOCOL, parse_grid(["dtau=500"]), settings)
    return run_cell(task)


def test_a_full_model_cell_decides_the_same_at_8_and_16_cells():
    coarse, fine = _cell(8), _cell(16)
    assert coarse["symbols"] == fine["symbols"] == 6
    assert coarse["confusion"] == fine["confusion"]
    assert coarse["errors"] == 0                  # PRR decodes here (the scene's purpose)
    assert math.isclose(coarse["mean_period"], fine["mean_period"], rel_tol=1e-4)
    assert coarse["mean_period"] != fine["mean_period"]      # the grid was applied


def test_cells_on_a_reduced_scene_is_an_input_error():
    settings = SweepSettings(cells=8)
    with pytest.raises(InputError, match="cells"):
        settings.channel_options(load_scene("paper-send-signal"))
    with pytest.raises(InputError, match="cells"):
        SweepSettings(cells=4)
