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


def test_a_cell_counts_its_flags_under_the_rule_it_was_given():
    """One message of 200 symbols at Δτ 60 with 10 % camera noise (crossing-times/formula
    makes errors there, docs/receivers.md). The cell's flag counts under each rule must be
    those of the same message sent again here, with the cell's random stream
    (:func:`cell_rng`), and its flags taken under that rule from the Transmission; the two
    rules flag differently (189 against 105 of 300 windows when written), so a cell that
    ignored the rule fails one of the two."""
    import numpy as np

    from hgchan.analysis.sweep import cell_rng
    from hgchan.link import send_symbols

    scene = load_scene("paper-send-signal").replace(measurement_noise=0.1)
    counts = {}
    for rule in ("status", "posterior"):
        settings = SweepSettings(max_symbols=200, batch=200, target_errors=10**6,
                                 receiver="crossing-times", flags=rule)
        (task,) = cell_tasks(scene, PROTOCOL, parse_grid(["dtau=60"]), settings)
        record = run_cell(task)
        rng = cell_rng(settings.seed, task.rng_key)
        symbols = rng.integers(0, 3, 200)
        noise = rng.integers(0, 2**32, settings.noise_seeds)
        tx = send_symbols(symbols, scene, load_protocol("paper-ternary", {"dtau": 60}),
                          receiver="crossing-times", noise_seed=int(noise[0]),
                          rtol=settings.rtol, atol=settings.rtol * 1e-3)
        flagged = tx.flags(rule)
        wrong = tx.decoded.symbols != tx.sent_symbols
        assert record["errors"] == int(wrong.sum()) > 0
        assert record["flag_windows"] == 200
        assert record["flagged"] == int(flagged.sum())
        assert record["unflagged_errors"] == int(np.sum(wrong & ~flagged))
        assert record["flagged_right"] == int(np.sum(~wrong & flagged))
        counts[rule] = record["flagged"]
    assert counts["status"] != counts["posterior"]


def test_the_flag_rule_is_part_of_the_run_key_only_when_not_the_default():
    """A results file of the status rule keeps its run key (cells are not recomputed), and
    the posterior rule's cells are a run of their own (never mixed into it)."""
    from hgchan.analysis.sweep import run_key

    assert "flags" not in SweepSettings().to_dict()
    keys = {rule: run_key(SCENE, PROTOCOL, SweepSettings(flags=rule))
            for rule in ("status", "posterior")}
    assert keys["status"] == run_key(SCENE, PROTOCOL, SweepSettings())
    assert keys["status"] != keys["posterior"]
    with pytest.raises(InputError, match="flags"):
        SweepSettings(flags="bogus")


def test_a_compiled_call_holds_fewer_symbols_where_a_symbol_costs_more():
    """The batch path's symbols per call scale with the cost of a symbol
    (hgchan.budget.message_steps), so that a call lasts about as long as a default one:
    5000 at the default scene; kappa1 = 100 (speed 100) makes each symbol 100 times
    dearer, so 50; dtau = 25 000 (100 times the slot), 50; never below 1."""
    from types import SimpleNamespace

    from hgchan.analysis.sweep.cells import CALL_SYMBOLS, _call_symbols
    from hgchan.protocols import load_protocol
    from hgchan.scenes import load_scene

    st = SimpleNamespace(rtol=1e-5)
    scene, pr = load_scene("paper-send-signal"), load_protocol("paper-ternary")
    assert pr.dtau + pr.guard == 250.0
    plan = lambda sc, p: SimpleNamespace(scene=sc, protocol=p)  # noqa: E731
    assert _call_symbols(plan(scene, pr), st) == CALL_SYMBOLS == 5000
    assert _call_symbols(plan(scene.replace(kappa1=100.0), pr), st) == 50
    assert _call_symbols(plan(scene, pr.replace(dtau=25000.0)), st) == 50
    assert _call_symbols(plan(scene.replace(kappa1=1000.0), pr.replace(dtau=25000.0)),
                         st) == 1
