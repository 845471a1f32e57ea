"""The Python face (hgchan.api, re-exported lazily by ``import hgchan``).

Expected values: the sent text itself (a strongly coupled, noise-free link decodes it),
the fields given (routed to scene or protocol), and the sweep's stopping rule worked out
from its definition: a cell stops after the first batch that brings its errors to the
target, or at max_symbols.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

import hgchan
from hgchan.errors import InputError

from _tree import SRC


def test_import_hgchan_is_light_and_lists_its_names():
    code = ("import sys, hgchan\n"
            "print(sorted(m for m in ('numpy', 'pandas', 'numba', 'hgchan.api') "
            "if m in sys.modules))\n"
            "print(all(hasattr(hgchan, n) for n in hgchan.__all__))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env={**os.environ, "PYTHONPATH": str(SRC)}, timeout=60, check=True)
    loaded, every = out.stdout.split("\n")[:2]
    assert loaded == "[]" and every == "True"


def test_send_by_name_with_fields_routed_to_scene_and_protocol():
    tx = hgchan.send("PRR", Q=10, dtau=120)
    assert tx.scene.Q == 10 and tx.protocol.dtau == 120
    assert tx.ok and tx.decoded_text == "PRR" and tx.symbol_errors == 0


def test_send_takes_objects_and_replace():
    scene = hgchan.load_scene("paper-send-signal").replace(Q=20)
    protocol = hgchan.load_protocol(dtau=150)
    tx = hgchan.send("SOS", scene, protocol, receiver="crossing-times")
    assert tx.scene is scene and tx.protocol.dtau == 150 and tx.receiver == "crossing-times"
    assert tx.decoded_text == "SOS"


@pytest.mark.parametrize(("kwargs", "field"), [
    ({"colour": 1}, "colour"), ({"Q": -1}, "scene.Q"), ({"receiver": "nope"}, "receiver"),
    ({"decoder": "nope"}, "decoder"), ({"sync": "maybe"}, "sync")])
def test_bad_arguments_name_the_field(kwargs, field):
    with pytest.raises(InputError) as err:
        hgchan.send("A", **kwargs)
    assert err.value.field == field


BAD_VALUES = [  # every public entry point, one bad value: (call, field, value)
    (lambda: hgchan.send("PRR", Q=-1), "scene.Q", -1),
    (lambda: hgchan.send("PRR", dtau="x"), "protocol.dtau", "x"),
    (lambda: hgchan.load_scene(Q=-1), "scene.Q", -1),
    (lambda: hgchan.load_scene("paper-send-signal").replace(Q="x"), "scene.Q", "x"),
    (lambda: hgchan.load_scene(hgchan.load_scene(), B=-2), "scene.B", -2),
    (lambda: hgchan.load_protocol(dtau=-3), "protocol.dtau", -3),
    (lambda: hgchan.load_protocol(hgchan.load_protocol(), radix=4), "protocol.levels",
     [0.0, 0.2, 0.4]),
    (lambda: hgchan.load_protocol().replace(guard="x"), "protocol.guard", "x"),
    (lambda: hgchan.load_network("chain-3", Q=-1), "Q", -1),
    (lambda: hgchan.load_network("chain-3").replace(Q="x"), "Q", "x"),
    (lambda: hgchan.send_network("PRR", "chain-3", Q=-1), "Q", -1),
    (lambda: hgchan.send_network("PRR", "chain-3", dtau=-1), "protocol.dtau", -1),
    (lambda: hgchan.sweep({"Q": [40]}, Q=-1), "scene.Q", -1),
    (lambda: hgchan.sweep({"Q": [40]}, dtau=-1), "protocol.dtau", -1),
]


@pytest.mark.parametrize("k", range(len(BAD_VALUES)))
def test_a_bad_value_is_an_input_error_at_every_entry_point(k):
    """pydantic's ValidationError reached Python users raw (``send("PRR", Q=-1)``,
    ``Scene.replace(Q="x")``): every entry point raises InputError naming the field and
    the value, as the command line does."""
    call, field, value = BAD_VALUES[k]
    with pytest.raises(InputError) as err:
        call()
    assert (err.value.field, err.value.value) == (field, value), str(err.value)
    assert str(err.value).startswith(f"{field}: ") and "\n" not in str(err.value)


def test_load_scene_of_a_network_scene_points_to_the_python_calls():
    """``hgchan.load_scene("chain-3")`` suggested the CLI's ``hgchan network send``: from
    Python it names load_network and send_network, and the call it names works."""
    with pytest.raises(InputError) as err:
        hgchan.load_scene("chain-3")
    assert "hgchan.load_network('chain-3')" in str(err.value)
    assert "hgchan.send_network(text, 'chain-3')" in str(err.value)
    assert "hgchan network" not in str(err.value)
    assert hgchan.load_network("chain-3").n == 3
    with pytest.raises(InputError, match=r"hgchan\.load_network\('chain-3'\)"):
        hgchan.send("PRR", scene="chain-3")


def test_sweep_returns_a_table_with_the_grid_and_the_stopping_rule():
    pd = pytest.importorskip("pandas")
    table = hgchan.sweep({"Q": [0.0001, 40.0], "dtau": [120]}, target_errors=5,
                         max_symbols=200, batch=10)
    assert isinstance(table, pd.DataFrame) and list(table["Q"]) == [0.0001, 40.0]
    for column in ("dtau", "ser", "ser_low", "ser_high", "errors", "symbols"):
        assert column in table.columns
    weak, strong = table.iloc[0], table.iloc[1]
    # uncoupled: the receiver guesses, errors come fast: the cell stops at the first batch
    # of 10 that brings them to 5 or more, so before the budget, with errors >= 5 and
    # fewer than 5 + 10 (at most one batch past the one that was still short)
    assert 5 <= weak["errors"] < 5 + 10 and weak["symbols"] < 200
    assert weak["symbols"] % 10 == 0
    # strongly coupled: no error, so the full budget is sent
    assert strong["errors"] == 0 and strong["symbols"] == 200
    assert strong["ser_low"] == 0 <= strong["ser"] <= strong["ser_high"] < 0.05


def test_sweep_keeps_and_resumes_a_results_file(tmp_path):
    pytest.importorskip("pandas")
    path = tmp_path / "cells.sqlite"
    first = hgchan.sweep({"Q": [40.0]}, max_symbols=20, batch=10, results=path)
    again = hgchan.sweep({"Q": [40.0]}, max_symbols=20, batch=10, results=path)
    assert path.is_file() and first.equals(again)


@pytest.mark.parametrize("keep", [False, True])
def test_an_interrupted_sweep_says_what_was_kept(tmp_path, monkeypatch, keep):
    """The message said "the same command resumes" of a /tmp/hgchan-sweep-*/cells.sqlite
    already deleted: on a temporary store it says nothing was kept; with ``results`` it
    names the file, which holds the cells stored before the interruption."""
    pytest.importorskip("pandas")
    from hgchan.analysis.sweep import run
    from hgchan.analysis.store import ResultStore
    from hgchan.errors import Interrupted

    store_cell = run._store_cell

    def one_then_ctrl_c(store, summary, task, result):
        store_cell(store, summary, task, result)
        raise KeyboardInterrupt  # as Ctrl-C after the first cell

    monkeypatch.setattr(run, "_store_cell", one_then_ctrl_c)
    path = tmp_path / "kept.sqlite"
    with pytest.raises(Interrupted) as err:
        hgchan.sweep({"Q": [10.0, 40.0]}, max_symbols=10, batch=10,
                     results=path if keep else None)
    text = str(err.value)
    assert "1 of 2" in text
    if keep:
        assert str(path) in text and "resumes" in text
        with ResultStore(path) as store:
            assert len(store.cells()) == 1
    else:
        assert "nothing was kept" in text and "resumes" not in text
        temp = text.split(" in ", 1)[1].split(";")[0]  # the removed store, named
        assert temp.endswith("cells.sqlite") and not Path(temp).exists()


def test_the_network_call():
    result = hgchan.send_network("PRR", "chain-3")
    data = result.to_dict()
    assert data["links"] and all(link["decoded_text"] == "PRR" for link in data["links"])
    every = hgchan.send_network("PRR", "chain-3", at="all")
    assert [link.name for link in every.links] == ["g2", "rx"]  # the passive gel too


def test_a_transmission_shows_its_verdict_and_windows():
    tx = hgchan.send("PRR")
    text = repr(tx)
    assert "'PRR' -> 'PRR'" in text and f"0 of {tx.sent_symbols.size}" in text
    page = tx._repr_html_()
    assert page.count("<tr") == 1 + tx.sent_symbols.size  # a header and one row per window
    assert 'color:#b00"><td>' not in page  # no window marked wrong
    noisy = hgchan.send("PRR", Q=0.0001, dtau=60)  # uncoupled: windows go wrong
    assert noisy.symbol_errors > 0 and "not ok" in repr(noisy)
    assert noisy._repr_html_().count('<tr style="color:#b00">') == int(
        sum(w["error"] for w in noisy.to_dict()["windows"]))


def test_the_channel_extension_points_are_public_and_lazy():
    code = ("import sys, hgchan.channel as c\n"
            "before = 'numba' in sys.modules\n"
            "from hgchan.channel._rodas import specialise\n"
            "from hgchan.channel._ahead import compiling_ahead\n"
            "print(before, c.specialise is specialise, c.compiling_ahead is compiling_ahead)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env={**os.environ, "PYTHONPATH": str(SRC)}, timeout=120, check=True)
    assert out.stdout.split() == ["False", "True", "True"]


def test_the_paper_in_one_call(tmp_path):
    import json

    report = hgchan.paper(tmp_path / "p", quick=True, only="equations")
    md, js = report.files
    assert md.is_file() and js.is_file()
    data = json.loads(js.read_text())
    # the file holds the returned report's rows: the paper's claims, and the tally of
    # their verdicts adds up to them
    assert data["paper_claims"] == len(report.paper_claims()) > 0
    assert sum(data["verdicts"].values()) == data["paper_claims"]
    assert report.summary_lines()[0] in md.read_text()
    with pytest.raises(InputError):
        hgchan.paper("", quick=True, only="equations")


def test_send_network_and_load_network_take_every_key_set_takes():
    """A review: ``send_network("P", "chain-3", topology="pool")`` said "neither a scene nor a
    protocol field", and a loaded network refused ``gels[1].position``. chain-3's gels sit
    at 0, 26, 52 (1 a0 wide): g2 moved to 30 makes the gaps 29 and 21, so Q = 40*25/29 and
    40*25/21 (the scene's Q = 40 at the reference gap 25)."""
    import hgchan

    net = hgchan.load_network("chain-3")
    moved = hgchan.load_network(net, **{"gels[1].position": 30.0})
    M = moved.coupling_matrix()
    assert M[0, 1] == pytest.approx(40 * 25 / 29) and M[1, 2] == pytest.approx(40 * 25 / 21)
    assert moved.to_dict() == hgchan.load_network("chain-3", **{"gels[g2].position": 30.0}
                                                  ).to_dict()
    pooled = hgchan.load_network(net, topology="pool")      # the row's positions dropped
    assert pooled.topology == "pool" and pooled.conductances().tolist() == [40.0] * 3
    tx = hgchan.send_network("P", "chain-3", topology="pool", dtau=250)
    assert [link.decoded_text for link in tx.links] == ["P"]
    with pytest.raises(InputError, match="colour"):
        hgchan.send_network("P", "chain-3", colour=1)
