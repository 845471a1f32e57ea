"""The per-window sample a sweep keeps of each cell (``samples`` table, schema 4) and the
eye diagram and decision regions ``report --plot-dir`` draws from it.

What is checked, and against what:

- the stored sample of a small sweep equals what this file computes on its own: the
  cell's generator rebuilt here from the seed scheme of :mod:`hgchan.analysis.sweep`
  (``SeedSequence([seed, *sha256(cell key)[:16] as four little-endian uint32])``, and
  ``SeedSequence.spawn`` children for chunks), the messages drawn in the documented
  order (symbols, then the noise seeds), each sent through :func:`hgchan.link.send_symbols`;
  per window the sent and decided symbols, the strain estimate and the window period; the
  eye points are the differences of successive receiver crossings, placed in their slot
  by a plain loop over the slot edges;
- the decisions and window periods also equal those of the compiled batch path
  (:func:`hgchan.fastlink.batch.send_batch` with ``keep=True``) on the same messages:
  two independent implementations of the receiver agree;
- the sample is the same for ``-j 1`` and ``-j 2``, and for a chunked cell it comes from
  chunk 0; the counts of a cell do not depend on whether a sample is kept;
- ``report --plot-dir`` writes one eye and one decision PNG per sampled cell (valid PNG:
  read back by matplotlib with the figure's pixel size), ``--eye-cells`` selects;
- a file of schema 3 (no ``samples`` table) still reports, and gains the table when a
  sweep opens it.
"""

from __future__ import annotations

import hashlib
import sqlite3
import struct

import numpy as np
import pytest

from hgchan.analysis.report import build_report
from hgchan.plotting.sweep import write_plots
from hgchan.analysis.store import SCHEMA_VERSION, ResultStore
from hgchan.analysis.sweep import SweepSettings, parse_grid, run_sweep
from hgchan.errors import InputError
from hgchan.link import send_symbols
from hgchan.protocols import Protocol, load_protocol
from hgchan.scenes import load_scene

SCENE = load_scene("paper-send-signal")
PROTOCOL = load_protocol("paper-ternary")
#: dtau = 75: erasures and wrong symbols (sweep.DEFAULT_GRID's notes: SER 0.24-0.35), so
#: the sample holds erased windows (None) too; dtau = 250: clean
GRID = ["dtau=75,250"]
#: 2 messages of 10 symbols reach 15 windows: the sample is those 2 messages, whole
SETTINGS = SweepSettings(max_symbols=40, batch=10, target_errors=1000, sample_windows=15,
                         rtol=1e-4)


def cell_seed(seed: int, key: str, spawn: tuple[int, ...] = ()) -> np.random.SeedSequence:
    words = struct.unpack("<4I", hashlib.sha256(key.encode()).digest()[:16])
    return np.random.SeedSequence([seed, *words], spawn_key=spawn)


def sweep(path, settings=SETTINGS, workers=1, grid=GRID):
    with ResultStore(path) as store:
        key = run_sweep(store, SCENE, PROTOCOL, parse_grid(grid), settings,
                        workers=workers).run_key
        return key, store.samples(key), store.cells(key)


def expected(dtau: float, settings: SweepSettings, messages: int, spawn=()):
    """The sample recomputed from the seed scheme and send_symbols, plus the messages."""
    key = f'{{"dtau":{dtau!r}}}'
    rng = np.random.default_rng(cell_seed(settings.seed, key, spawn))
    protocol = Protocol.model_validate({**PROTOCOL.model_dump(), "dtau": dtau})
    out = {k: [] for k in ("sent", "decided", "strain", "period", "eye_phase",
                           "eye_period", "eye_symbol")}
    msgs = []
    for _ in range(messages):
        symbols = rng.integers(0, protocol.radix, settings.batch)
        rng.integers(0, 2**32, settings.noise_seeds)  # the noise seeds (no noise: unused)
        msgs.append(symbols)
        tx = send_symbols(symbols, SCENE, protocol, rtol=settings.rtol,
                          atol=settings.rtol * 1e-3)
        assert tx.sent_symbols.tolist() == symbols.tolist()
        out["sent"] += symbols.tolist()
        out["decided"] += tx.decoded.symbols.tolist()
        out["strain"] += [float(v) if np.isfinite(v) else None for v in tx.decoded.strain]
        out["period"] += [float(v) if np.isfinite(v) else None for v in tx.decoded.periods]
        crossings = list(tx.window_periods.crossings)
        edges = list(tx.schedule.switch_times)
        for a, b in zip(crossings[:-1], crossings[1:]):
            for k in range(len(edges) - 1):  # the slot the period ends in
                if edges[k] <= b < edges[k + 1]:
                    out["eye_phase"].append(b - edges[k])
                    out["eye_period"].append(b - a)
                    out["eye_symbol"].append(int(tx.schedule.symbols[k]))
    return out, msgs, protocol


def test_stored_sample_is_the_first_messages_through_send_symbols(tmp_path):
    key, samples, cells = sweep(tmp_path / "r.sqlite")
    assert len(samples) == 2
    erased = 0
    for cell in cells:
        dtau = cell["params"]["dtau"]
        got = samples[cell["cell_key"]]
        want, msgs, protocol = expected(dtau, SETTINGS, 2)
        assert (got["windows"], got["messages"]) == (20, 2)
        assert got["message"] == [0] * 10 + [1] * 10
        for k in ("sent", "decided", "eye_symbol"):
            assert got[k] == want[k], k
        for k in ("strain", "period", "eye_phase", "eye_period"):
            assert [v is None for v in got[k]] == [v is None for v in want[k]], k
            a = np.array([np.nan if v is None else v for v in got[k]])
            b = np.array([np.nan if v is None else v for v in want[k]])
            np.testing.assert_allclose(a, b, rtol=1e-12, err_msg=k)
        erased += sum(v is None for v in got["strain"])
        # the compiled batch path decides the same windows with the same periods
        from hgchan.fastlink.batch import batch_plan, send_batch

        plan = batch_plan(SCENE, protocol, "formula", rtol=SETTINGS.rtol,
                          atol=SETTINGS.rtol * 1e-3)
        res = send_batch(plan, msgs, keep=True)
        assert res.decided.tolist() == got["decided"]
        period = np.array([np.nan if v is None else v for v in got["period"]])
        np.testing.assert_allclose(res.periods, period, rtol=1e-6)
    assert erased > 0  # dtau = 75 has erased windows: the None path is exercised


def test_samples_are_the_same_for_one_and_two_workers_and_come_from_chunk_zero(tmp_path):
    chunked = SweepSettings(**{**SETTINGS.__dict__, "chunk_symbols": 20})
    assert chunked.chunks == 2
    _, one, cells1 = sweep(tmp_path / "a.sqlite", chunked, workers=1)
    _, two, cells2 = sweep(tmp_path / "b.sqlite", chunked, workers=2)
    assert one == two and len(one) == 2
    for key, sample in one.items():
        dtau = next(c["params"]["dtau"] for c in cells1 if c["cell_key"] == key)
        want, _, _ = expected(dtau, chunked, 2, spawn=(0,))
        assert sample["sent"] == want["sent"] and sample["decided"] == want["decided"]


def test_a_sample_changes_no_count_and_zero_keeps_none(tmp_path):
    volatile = ("wall_time", "worker", "finished")
    off = SweepSettings(**{**SETTINGS.__dict__, "sample_windows": 0})
    key_on, samples_on, on = sweep(tmp_path / "on.sqlite")
    key_off, samples_off, off_cells = sweep(tmp_path / "off.sqlite", off)
    assert key_on == key_off and samples_off == {} and samples_on
    strip = [{k: v for k, v in c.items() if k not in volatile} for c in on]
    assert strip == [{k: v for k, v in c.items() if k not in volatile} for c in off_cells]
    with pytest.raises(InputError, match="sample_windows"):
        SweepSettings(sample_windows=-1)


#: the names of the per-cell pictures begin so
CELL_PNG = ("eye_", "decisions_")


def png_size(path) -> tuple[int, int]:
    """(width, height) from the PNG header, after checking the signature."""
    raw = path.read_bytes()
    assert raw[:8] == b"\x89PNG\r\n\x1a\n" and raw[12:16] == b"IHDR"
    return struct.unpack(">II", raw[16:24])


def test_report_draws_eye_and_decisions_per_sampled_cell(tmp_path):
    import matplotlib.image

    path = tmp_path / "r.sqlite"
    sweep(path)
    with ResultStore(path, create=False) as store:
        rep = build_report(store)
    written = write_plots(rep, tmp_path / "plots")
    names = sorted(p.name for p in written)
    for kind in ("eye", "decisions"):
        for dtau in (75, 250):
            assert f"{kind}_dtau{dtau}.png" in names
    for p in written:
        w, h = png_size(p)
        assert matplotlib.image.imread(p).shape[:2] == (h, w)
    picked = write_plots(rep, tmp_path / "one", eye_cells="dtau=250")
    assert sorted(p.name for p in picked if p.name.startswith(CELL_PNG)) == [
        "decisions_dtau250.png", "eye_dtau250.png"]
    none = write_plots(rep, tmp_path / "none", eye_cells="none")
    assert not [p for p in none if p.name.startswith(CELL_PNG)]
    for bad in ("Q=40", "dtau=60", "dtau"):
        with pytest.raises(InputError, match="eye_cells"):
            write_plots(rep, tmp_path / "bad", eye_cells=bad)


def test_cli_report_eye_cells_bad_value_is_one_line_exit_2(tmp_path):
    from typer.testing import CliRunner

    from hgchan.cli import app

    path = tmp_path / "r.sqlite"
    sweep(path)
    res = CliRunner().invoke(app, ["report", str(path), "--plot-dir", str(tmp_path / "p"),
                                   "--eye-cells", "Q=1"])
    assert res.exit_code == 2
    assert "eye_cells" in res.output and len(res.output.strip().splitlines()) == 1


def test_a_file_without_the_samples_table_still_reports(tmp_path):
    path = tmp_path / "old.sqlite"
    sweep(path)
    with sqlite3.connect(path) as conn:                     # back to schema 3
        conn.execute("DROP TABLE samples")
        conn.execute("PRAGMA user_version = 3")
    with ResultStore(path, create=False) as store:
        assert store.samples(store.run()["run_key"]) == {}
        rep = build_report(store)
    written = write_plots(rep, tmp_path / "plots")
    assert written and not [p for p in written if p.name.startswith(CELL_PNG)]
    with ResultStore(path) as store:                        # a sweep opening it adds it
        assert "samples" in store._columns()
        assert store._conn.execute("PRAGMA user_version").fetchone()[0] == SCHEMA_VERSION


def test_the_per_message_path_keeps_the_same_sample(tmp_path):
    # batched = False: every message through send_symbols, the sample taken from the
    # transmissions the cell tallies (not re-sent); same messages, so the same sample
    per_message = SweepSettings(**{**SETTINGS.__dict__, "batched": False})
    _, batched, _ = sweep(tmp_path / "a.sqlite")
    _, plain, _ = sweep(tmp_path / "b.sqlite", per_message)
    assert plain == batched
