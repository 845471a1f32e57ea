"""The cost checks every simulating command runs first (hgchan.budget): sizes, the memory
model of a recorded run worked out by hand from the constants its docstring states, the
refusals naming the field, and the worker cap."""

import json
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


def _row(n, Q=40.0):
    """A row of n gels 25 a0 apart at Q: sender first, receiver last, passive gels."""
    from hgchan.network.scene import network_from_dict

    return network_from_dict({"Q": Q, "ell": 25.0, "topology": "row", "gels": [
        {"name": f"g{i}", "position": 26.0 * i,
         "role": "sender" if i == 0 else "receiver" if i == n - 1 else "passive"}
        for i in range(n)]})


def test_a_networks_rows_per_tau_grow_with_its_gels_as_measured():
    """The rows a network run records, counted, against :func:`rows_per_tau`: above the
    count (an upper bound, as a refusal needs) and within 25 % of it, at 3 and 12 gels,
    and its growth from 3 to 12 gels at least the measured growth. Before, the estimate
    took the two-gel 7.1 rows per tau at every N (found by review: row64 estimated at 762
    MiB peaked at 2.45 GB); this test failed then at N = 3 already (7.63 counted). The
    one-letter message is the hardest case measured: more of its 1500 tau is the start's
    transient (module docstring of hgchan.budget)."""
    from hgchan.budget import rows_per_tau
    from hgchan.network.link import send_network
    from hgchan.protocols import load_protocol

    counted = {}
    for n in (3, 12):
        tr = send_network("P", _row(n), load_protocol("paper-ternary")).trace
        counted[n] = tr.t.size / (tr.t[-1] - tr.t[0])
        assert counted[n] <= rows_per_tau(1e-5, n) <= 1.25 * counted[n], (n, counted)
    grown = rows_per_tau(1e-5, 12) - rows_per_tau(1e-5, 3)
    assert counted[12] - counted[3] <= grown <= 1.5 * (counted[12] - counted[3]), counted
    # weak links unlock the gels, and each gel's switches restart the step on their own:
    # at Q = 0.03 the rows per tau of 6 gels were twice those at Q = 40 (17.9 and 8.9 with
    # PRR); the estimate takes the weakest coupling, and must stay above
    weak = _row(6, 0.03)
    tr = send_network("P", weak, load_protocol("paper-ternary")).trace
    count = tr.t.size / (tr.t[-1] - tr.t[0])
    estimate = rows_per_tau(1e-5, 6, weak.weakest_coupling())
    assert count > 1.5 * rows_per_tau(1e-5, 6) and count <= estimate <= 1.5 * count, count
    # the network's columns and gels reach the estimate: 12 gels cost more than 3 per row
    # and per tau (the network kernel records 1 + 6 N columns)
    small = record_bytes(1000.0, 1e-5, 1 + 6 * 3, gels=3)[0]
    large = record_bytes(1000.0, 1e-5, 1 + 6 * 12, gels=12)[0]
    assert large / small == pytest.approx(rows_per_tau(1e-5, 12) * (73 + 6)
                                          / (rows_per_tau(1e-5, 3) * (19 + 6)))


def _network_peak(n, text):
    """Peak resident bytes of a fresh process that sends ``text`` through ``_row(n)``, and
    the memory estimate its channel checked."""
    from _memory import peak_after  # tests/helpers/_memory.py

    peak, (need,) = peak_after(
        "from hgchan import budget\n"
        "from hgchan.network.link import send_network\n"
        "from hgchan.protocols import load_protocol\n"
        "from hgchan.network.scene import network_from_dict\n"
        "import json\n"
        f"net = network_from_dict(json.loads({json.dumps(_row(n).to_dict())!r}))\n"
        "seen = []\n"
        "real = budget.check_run\n"
        "budget.check_run = lambda *a, **k: seen.append(real(*a, **k)) or seen[-1]\n"
        f"send_network({text!r}, net, load_protocol('paper-ternary'))\n"
        "print(max(seen))\n")
    return peak, need


@pytest.mark.slow  # ~30 s and 1 GB: a row of 64 gels sends 15 letters
def test_the_network_estimate_bounds_the_peak_of_a_row_of_64():
    """The reviewer's case: row64 with "HELLO WORLD ABC" was estimated at 762 MiB (under
    HGCHAN_MEMORY_LIMIT=1G: accepted) and peaked at 2.45 GB (CLI, /usr/bin/time -v). Now
    the estimate plus the process's own (BASE_BYTES) must bound the peak, and not exceed
    it more than 3x (a bound that refuses runs that fit is no use). Measured while
    writing (load average ~12): a peak of 2387 MiB in process (2.45 GB under the CLI)
    against an estimate of 4.65 GiB + 200 MiB, 2.1x."""
    peak, need = _network_peak(64, "HELLO WORLD ABC")
    assert peak <= need + BASE_BYTES, (peak, need)
    assert need + BASE_BYTES <= 3 * peak, (peak, need)


def test_the_speed_factor_is_the_ratio_of_free_periods_by_hand():
    """:func:`speed_factor` against the single-oscillator period (1+B)^2/(4 kappa A^2),
    worked out by hand: the default scene's is 16^2/4 = 64 tau; kappa = 10 gives 6.4 tau,
    a factor 10; A = 2, B = 7 gives 64/(4*4) = 4 tau, a factor 16; B = 100 is slower than
    the default and stays at 1 (never below: the rates were measured there)."""
    from hgchan.budget import speed_factor

    assert speed_factor(1.0, 15.0, [1.0, 1.0]) == 1.0
    assert speed_factor(1.0, 15.0, [1.0, 10.0]) == pytest.approx(10.0)
    assert speed_factor(2.0, 7.0, [1.0]) == pytest.approx(16.0)
    assert speed_factor(1.0, 100.0, [1.0]) == 1.0
    assert speed_factor(1.0, 15.0, [0.1, 0.2]) == 1.0


@pytest.mark.parametrize("kappa1,kappa2", [(10.0, 1.0), (100.0, 1.0), (1.0, 30.0)])
def test_a_fast_gels_rows_per_tau_stay_near_the_speeded_estimate(kappa1, kappa2):
    """The rows a recorded send keeps, counted, against the estimate times
    :func:`hgchan.budget.scene_speed`. Before the factor the estimate stayed at 7.1 rows
    per tau whatever kappa: kappa1 = 100 recorded 360 per tau (counted while writing,
    load 1), and kappa1 = 1e3 peaked at 4.3 GB against an estimate under 100 MB. The
    estimate may be low by up to 1.5 times (a squeezed fast sender: 1.44 measured at
    kappa2 = 100; the run's own guard, ChunkedRun.max_bytes, covers that) and may not be
    more than 3 times high."""
    from hgchan.budget import rows_per_tau, scene_speed
    from hgchan.link import send
    from hgchan.protocols import load_protocol
    from hgchan.scenes import load_scene

    scene = load_scene("paper-send-signal").replace(kappa1=kappa1, kappa2=kappa2)
    tr = send("PRR", scene, load_protocol("paper-ternary"), record=True).trace
    counted = tr.t.size / (tr.t[-1] - tr.t[0])
    estimate = rows_per_tau(1e-5) * scene_speed(scene)
    assert counted > 4 * rows_per_tau(1e-5), counted  # the factor is needed at all
    assert counted / 1.5 <= estimate <= 3 * counted, (counted, estimate)


@pytest.mark.parametrize("scene_name, sigma", [("paper-send-signal", 0.01),
                                               ("paper-send-signal", 0.1),
                                               ("chain-3", 0.01)])
def test_a_noisy_runs_rows_per_tau_are_estimated_from_the_noise(scene_name, sigma):
    """With chemical noise every step is kept, at the noise's rate: counted while writing,
    288 and 500 rows per tau at 0.01 and 0.1 (two gels, "P"... "PRR"), 361 on chain-3 at
    0.01, against the quiet 7.1 the estimate took before (a review: a 96 kB noisy message
    accepted for ~13 h). The estimate (hgchan.budget.rows_per_tau with ``noise``) must
    bound the count and not exceed it more than 1.5 times."""
    from hgchan.budget import rows_per_tau
    from hgchan.protocols import load_protocol

    pr = load_protocol("paper-ternary")
    if scene_name == "chain-3":
        from hgchan.network import load_network
        from hgchan.network.link import send_network

        tr = send_network("P", load_network("chain-3", {"chemical_noise": sigma}), pr).trace
        gels = 3
    else:
        from hgchan.link import send
        from hgchan.scenes import load_scene

        scene = load_scene(scene_name).replace(chemical_noise=sigma)
        tr = send("P", scene, pr, record=True).trace
        gels = 2
    counted = tr.t.size / (tr.t[-1] - tr.t[0])
    estimate = rows_per_tau(1e-5, gels, noise=sigma)
    assert counted > 20 * rows_per_tau(1e-5, gels), counted  # the quiet rate is far off
    assert counted <= estimate <= 1.5 * counted, (counted, estimate)


def test_the_steps_limit_refuses_more_than_the_limit_not_the_limit():
    """check_fast_steps refuses work *above* MAX_FAST_STEPS two-gel steps: a run of
    exactly the limit is accepted, one step more is not; a row of 8 counts 4 two-gel
    steps per step (gels / 2)."""
    from hgchan.budget import MAX_FAST_STEPS, check_fast_steps

    assert check_fast_steps(MAX_FAST_STEPS / 10.0, 10.0, what="x") == pytest.approx(
        MAX_FAST_STEPS)
    with pytest.raises(InputError):
        check_fast_steps(MAX_FAST_STEPS / 10.0 + 1.0, 10.0, what="x")
    check_fast_steps(MAX_FAST_STEPS / 40.0, 10.0, what="x", gels=8)
    with pytest.raises(InputError):
        check_fast_steps(MAX_FAST_STEPS / 40.0 + 1.0, 10.0, what="x", gels=8)


def test_a_weak_three_gel_network_gets_the_unlocked_factor_by_hand():
    """rows_per_tau's docstring: (7.1 + 0.6 (N - 2)) rows per tau, times 1 + (2.3 - 1)(1 -
    ln q / ln 40) for the weakest coupling q clipped to [1, 40], for any network of more
    than two gels. N = 3, q = 0.003 (clipped to 1): 7.7 * 2.3 = 17.71; q = 40: 7.7."""
    from hgchan.budget import rows_per_tau

    assert rows_per_tau(1e-5, 3, 0.003) == pytest.approx(17.71)
    assert rows_per_tau(1e-5, 3, 40.0) == pytest.approx(7.7)
    assert rows_per_tau(1e-5, 2, 0.003) == pytest.approx(7.1)  # two gels: no factor
