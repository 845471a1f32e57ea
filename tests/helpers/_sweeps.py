"""Shared by the sweep tests (on pytest's path): a tiny grid on the paper's scene and the
table of a run without the fields that legitimately differ between runs."""

from __future__ import annotations

from hgchan.analysis.store import ResultStore
from hgchan.analysis.sweep import SweepSettings
from hgchan.protocols import load_protocol
from hgchan.scenes import load_scene

SCENE = load_scene("paper-send-signal")
PROTOCOL = load_protocol("paper-ternary")
TINY = ["Q=0.01,40", "dtau=60,120"]
SETTINGS = SweepSettings(max_symbols=20, batch=10)
VOLATILE = ("wall_time", "worker", "finished")


def table(store: ResultStore, key: str) -> dict[str, dict]:
    """The cells of a run without the fields that legitimately differ between runs."""
    return {c["cell_key"]: {k: v for k, v in c.items() if k not in VOLATILE}
            for c in store.cells(key)}
