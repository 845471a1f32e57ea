"""Error budget (hgchan.analysis.accuracy.budget) and its figure."""

import json

import numpy as np
import pytest

from hgchan.analysis import accuracy as acc
from hgchan.protocols import load_protocol
from hgchan.scenes import load_scene

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def budget():
    return acc.error_budget(load_scene("paper-send-signal"), load_protocol("paper-ternary"),
                            "PRR", quick=True)


def test_error_budget_splits_the_decode_error(budget):
    row = budget.row
    paper = row("formula (paper)").rel
    assert np.all((paper > 0.03) & (paper < 0.09))  # docs/design.md §5.5: 4-8 % at Q = 40
    assert np.all(row("model: reduced vs full").rel > 0.9)
    assert np.all(row("model: reduced + storage vs full").rel < 0.03)
    assert np.all(row("discretisation / tolerance").rel < 1e-4)
    for settle in (0, 1, 2):
        assert np.all(row(f"transient, settle_periods={settle}").rel < 1e-5)
    assert np.all(row("formula (storage)").rel < 0.06)  # against the full model
    assert budget.half_spacing == pytest.approx(0.1)
    assert all(np.all(np.isfinite(r.strain)) for r in budget.rows)


def test_budget_plot_and_json(budget, tmp_path):
    from hgchan.plotting.accuracy import plot_budget

    path = plot_budget(budget, tmp_path / "budget.png")
    assert path.read_bytes()[:8] == PNG_MAGIC
    from hgchan.cli.common import json_ready

    json.dumps(json_ready(budget.to_dict()), allow_nan=False)


# --- commands ----------------------------------------------------------------------------

