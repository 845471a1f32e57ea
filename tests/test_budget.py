"""The cost checks every simulating command runs first (hgchan.budget): sizes, the memory
model of a recorded run worked out by hand from the constants its docstring states, the
refusals naming the field, and the worker cap."""

import math

import pytest

import hgchan.processes
from hgchan.budget import (
    BASE_BYTES,
    MIN_RTOL,
    WORKER_BYTES,
    cap_workers,
    check_rtol,
    check_run,
    human,
    memory_limit,
    parse_bytes,
    record_bytes,
)
from hgchan.errors import InputError


@pytest.mark.parametrize("text,value", [
    ("4G", 4 * 2**30), ("500M", 500 * 2**20), ("64KiB", 64 * 2**10), ("1.5k", 1536),
    ("123", 123), (" 2gb ", 2 * 2**30), ("1T", 2**40),
])
def test_parse_bytes(text, value):
    assert parse_bytes(text) == value


@pytest.mark.parametrize("text", ["lots", "0", "-1G", "inf", "G"])
def test_bad_sizes_name_the_environment_variable(text):
    with pytest.raises(InputError) as info:
        parse_bytes(text)
    assert info.value.field == "HGCHAN_MEMORY_LIMIT"


def test_human():
    assert (human(1023), human(1024), human(1.5 * 2**30)) == ("1023 B", "1 KiB", "1.5 GiB")


def test_the_memory_limit_comes_from_the_environment_first(monkeypatch):
    monkeypatch.setenv("HGCHAN_MEMORY_LIMIT", "2G")
    assert memory_limit() == 2 * 2**30
    monkeypatch.delenv("HGCHAN_MEMORY_LIMIT")
    assert 0 < memory_limit() <= 8 * 2**30


@pytest.mark.parametrize("rtol,ok", [(1e-5, True), (MIN_RTOL, True), (0.999, True),
                                     (1e-20, False), (1.0, False), (True, False),
                                     ("1e-5", False), (math.nan, False)])
def test_check_rtol(rtol, ok):
    if ok:
        assert check_rtol(rtol) == rtol
    else:
        with pytest.raises(InputError) as info:
            check_rtol(rtol, field="--rtol")
        assert info.value.field == "--rtol"


def test_record_bytes_by_hand():
    """rows = 3 copies x 8 bytes x (duration x 7.1 (1e-5/rtol)^0.27 rows per tau) x
    (columns + 6): 1000 tau at rtol 1e-5 with 8 columns is 24 x 7100 x 14 = 2 385 600;
    at rtol 1e-7 the rows grow by 100^0.27 = 3.467. Frames: 3 x 8 x duration / interval x
    gels = 24 x 2000 x 2 = 96 000. A run keeping its final state only records no rows."""
    rows, frames = record_bytes(1000.0, 1e-5, 8, frame_interval=0.5)
    assert rows == pytest.approx(2_385_600) and frames == pytest.approx(96_000)
    assert record_bytes(1000.0, 1e-7, 8)[0] == pytest.approx(2_385_600 * 100 ** 0.27)
    assert record_bytes(1000.0, 1e-3, 8)[0] == pytest.approx(2_385_600)  # never below 7.1
    assert record_bytes(1000.0, 1e-5, None) == (0.0, 0.0)


def test_the_receivers_record_is_bounded():
    """compact: at most 0.25 rows per tau plus 2 x 2^16 rows. For 1e6 tau that is
    250 000 + 131 072 = 381 072 rows, not 7.1e6: 24 x 381 072 x 14 bytes."""
    assert record_bytes(1e6, 1e-5, 8, compact=True)[0] == pytest.approx(24 * 381_072 * 14)
    assert record_bytes(1000.0, 1e-5, 8, compact=True)[0] == pytest.approx(2_385_600)


def test_check_run_refuses_naming_what_dominates(monkeypatch):
    """Limit 300 MiB less the process's own 200 MiB: 100 MiB. 1e5 tau of 8 columns is
    24 x 7.1e5 x 14 = 239 MB of rows: refused on the duration. 100 tau with a frame every
    1e-5 tau is 24 x 1e7 x 2 = 480 MB of frames: refused on frame_interval."""
    monkeypatch.setenv("HGCHAN_MEMORY_LIMIT", "300M")
    assert memory_limit() - BASE_BYTES == 100 * 2**20
    assert check_run(1000.0, 1e-5, 8, what="x") == pytest.approx(2_385_600)
    with pytest.raises(InputError) as info:
        check_run(1e5, 1e-5, 8, what="the reduced model")
    assert info.value.field == "duration" and "HGCHAN_MEMORY_LIMIT" in info.value.message
    with pytest.raises(InputError) as info:
        check_run(100.0, 1e-5, 8, what="the reduced model", frame_interval=1e-5)
    assert info.value.field == "frame_interval"


def test_workers_are_capped_by_cores_and_by_memory(monkeypatch):
    monkeypatch.setattr(hgchan.processes, "usable_cores", lambda: 2)
    monkeypatch.setenv("HGCHAN_MEMORY_LIMIT", "64G")
    assert cap_workers(2) == (2, None)
    n, note = cap_workers(5)
    assert n == 2 and note == "-j 5 capped to 2 (2 usable cores)"
    monkeypatch.setattr(hgchan.processes, "usable_cores", lambda: 8)
    # (700 MiB - 200 MiB) / 250 MiB per worker = 2 workers
    monkeypatch.setenv("HGCHAN_MEMORY_LIMIT", str(BASE_BYTES + 2 * WORKER_BYTES + 1))
    n, note = cap_workers(4, field="--workers")
    assert n == 2 and "memory for 2 workers" in note and note.startswith("--workers 4")
    for bad in (0, -1, 2.0, True):
        with pytest.raises(InputError) as info:
            cap_workers(bad)
        assert info.value.field == "-j"
