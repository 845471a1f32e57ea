"""Every accepted input is bounded (issue 21, items 2, 3 and 5): the hostile cases that
allocated without bound, ran in silence or read a damaged file, each refused at once with
exit 2 and one line naming the field, what the run would take and the limit; and the
memory model those refusals rest on, against a measured peak.

Each case is a real ``hgchan`` process (the fork driver of conftest.py). Before these
checks existed the cases ended in exit 1 (MemoryError: 16 TiB for frame_interval=1e-9,
7.45 GiB for analyze --n 1e9), in the memory killer, or ran for minutes without output
(rtol 1e-20, dtau 1e6, repeat1000000); the issue lists them.
"""

from __future__ import annotations

import os

import pytest

#: (case id, argument list, words the one stderr line must contain)
REFUSED = [
    ("frame_interval=1e-9", ["send", "PRR", "--set", "frame_interval=1e-9"],
     ["frame_interval", "TiB", "limit"]),
    # PRR at dtau=1e6 (9e6 tau) now runs in bounded memory (the receiver's record): see
    # test_a_long_dtau_keeps_the_receivers_record_within_the_limit; 40 letters (1.2e8
    # tau, ~10 GiB even so) do not fit
    ("dtau=1e6, 40 letters", ["send", "A" * 40, "--set", "dtau=1000000"],
     ["duration", "GiB", "limit"]),
    ("repeat1000000", ["send", "PRR", "--set", "codec=letters+repeat1000000"],
     ["duration", "limit"]),
    ("compare-receivers -n 1e7", ["compare-receivers", "-n", "10000000"],
     ["limit"]),
    ("analyze --n 1e9", ["analyze", "stability", "--n", "1000000000"], ["--n", "2000"]),
    ("rtol 1e-20", ["send", "PRR", "--rtol", "1e-20"], ["rtol", "2.2e-14"]),
    ("/dev/zero", ["send", "--message", "/dev/zero"], ["message", "/dev/zero"]),
    # a fast gel switches more often: kappa = 1e3 recorded ~1000 times the default's rows
    # per tau (hgchan.budget.speed_factor); these ran before, estimated at the default's
    # rate: 7.7 GB resident (chain-3, 49 s) and, for the steps, 1.8e6 tau at kappa1 = 1e3
    # would be ~1.3e10 steps, hours
    ("network gels[rx].kappa=1e3", ["network", "send", "PRR", "--scene", "chain-3", "--set",
                                    "gels[rx].kappa=1e3"],
     ["duration", "GiB", "rows per tau", "kappa"]),
    ("kappa1=1e3, dtau=2e5", ["send", "PRR", "--set", "dtau=200000", "--set", "kappa1=1e3"],
     ["duration", "steps", "limit", "kappa"]),
    # chemical noise keeps every step at the noise's rate (~500 rows per tau at 0.1); the
    # estimate took the quiet 7.1 before, and a 96 kB noisy message ran for ~13 h
    ("noisy, dtau=1e6", ["send", "PRR", "--set", "chemical_noise=0.1", "--set",
                         "dtau=1000000"],
     ["duration", "steps", "limit", "chemical_noise"]),
    ("frame_interval=true", ["send", "PRR", "--set", "frame_interval=true"],
     ["frame_interval", "boolean"]),
    # a noisy full-model run's steps (hgchan.budget.check_steps): ~6.3e6 per tau at 1000
    # cells, 1.4e10 over PRR's 2250 tau, weeks of CPU
    ("noisy full model, 1000 cells", ["send", "PRR", "--scene", "paper-send-signal-full",
                                      "--set", "chemical_noise=0.01", "--cells", "1000"],
     ["duration", "steps", "limit", "1000 cells"]),
]


def test_each_unbounded_input_is_refused_at_once_naming_the_field(hgchan):
    results = hgchan.run_many([args for _, args, _ in REFUSED], timeout=60)
    for (name, _, words), (code, out, err) in zip(REFUSED, results):
        lines = [line for line in err.splitlines() if line.strip()]
        assert code == 2, (name, code, err[-400:])
        assert len(lines) == 1 and "Traceback" not in err, (name, err)
        for word in words:
            assert word in lines[0], (name, word, lines[0])


def test_a_long_dtau_keeps_the_receivers_record_within_the_limit():
    """``send PRR --set dtau=1000000`` (9e6 tau) was refused, its full record's estimate
    ~20 GiB: the link keeps the receiver's record for it, whose estimate is under 1 GiB
    (the same decision and estimate as the run's, before it starts)."""
    from hgchan import budget
    from hgchan.channel.reduced import ReducedChannel
    from hgchan.scenes import load_scene

    duration = 9 * 1e6  # 9 symbols, guard 0
    channel = ReducedChannel(load_scene("paper-send-signal"))
    full, _ = budget.record_bytes(duration, channel.rtol, channel.columns)
    assert full > 16 * 2**30
    channel.keep_for_receiver(duration)
    assert channel.record == "receiver"
    kept = channel.check_budget(duration, channel.columns, rtol=channel.rtol,
                                record=channel.record)
    assert kept < 2**30


def test_a_noisy_full_model_run_is_refused_or_run_by_its_record_estimate(hgchan):
    """``send PRR --scene paper-send-signal-full --set chemical_noise=0.01`` kept every
    step (~3-5e3 per tau) and grew past a 500M limit; its record is now one row per 0.01
    tau, ~110 MB estimated (hgchan.budget.full_rows_per_tau: 2250 tau x 102 rows x 3
    copies x 8 x (14 + 6) bytes). A limit that leaves 20 MB above the process's own
    200 MB refuses it at once, one line naming the duration and the rows per tau; under
    the 500M limit a short noisy run (1 tau, 8 cells) runs and keeps ~100 rows."""
    from tests.faults.conftest import ENV

    refused = hgchan.run("send", "PRR", "--scene", "paper-send-signal-full", "--set",
                         "chemical_noise=0.01", timeout=60,
                         env={**ENV, "HGCHAN_MEMORY_LIMIT": "220M"})
    lines = [line for line in refused.stderr.splitlines() if line.strip()]
    assert refused.returncode == 2 and len(lines) == 1, refused.stderr
    for word in ("duration", "102 rows per tau", "MiB", "limit is 20 MiB"):
        assert word in lines[0], (word, lines[0])
    fits = hgchan.run("simulate", "--scene", "short-gap-full", "--set", "chemical_noise=0.01",
                      "--set", "X0=1", "--set", "Y0=4", "--duration", "1", "--cells", "8",
                      "--json", timeout=120, env={**ENV, "HGCHAN_MEMORY_LIMIT": "500M"})
    assert fits.returncode == 0, fits.stderr


def test_workers_are_capped_by_the_usable_cores(hgchan, tmp_path):
    from hgchan.processes import usable_cores

    done = hgchan.run("sweep", "--grid", "dtau=120", "-n", "10", "--batch", "10", "-j",
                      "1000", "--no-progress", "--results", str(tmp_path / "j.sqlite"))
    assert done.returncode == 0, done.stderr
    assert f"-j 1000 capped to {usable_cores()}" in done.stderr


def _damage(path):
    size = path.stat().st_size
    with open(path, "r+b") as f:  # over the middle half: tables and indexes, not only free
        f.seek(size // 4)
        f.write(os.urandom(size // 2))


def test_a_damaged_results_file_is_refused_by_every_command_and_left_alone(hgchan,
                                                                           tmp_path):
    db = tmp_path / "d.sqlite"
    sweep = ["sweep", "--grid", "Q=0.1,1,10,40", "--grid", "dtau=120", "-n", "10",
             "--batch", "10", "-j", "1", "--no-progress", "--results", str(db)]
    assert hgchan.run(*sweep).returncode == 0
    _damage(db)
    before = db.read_bytes()
    results = hgchan.run_many([["report", str(db)], ["export", str(db), "--csv"], sweep])
    for code, out, err in results:
        assert code == 2, err
        assert "is damaged" in err and ".recover" in err and "Traceback" not in err, err
    assert db.read_bytes() == before  # nothing wrote into it


def _peak(text, options=""):
    """Peak resident bytes of a fresh process that sends ``text`` (keyword ``options`` of
    send, as source text), and the record's tau."""
    from _memory import peak_after  # tests/helpers/_memory.py

    peak, (duration,) = peak_after(
        "from hgchan.link import send\n"
        "from hgchan.scenes import load_scene\n"
        "from hgchan.protocols import load_protocol\n"
        "sc, pr = load_scene('paper-send-signal'), load_protocol('paper-ternary')\n"
        f"tx = send({text!r}, sc, pr{options})\n"
        "print(tx.trace.t[-1] - tx.trace.t[0])\n", timeout=300)
    return peak, duration


@pytest.mark.slow
@pytest.mark.parametrize("record", ["every step", "receiver"])
def test_the_memory_estimate_bounds_a_measured_peak(record):
    """The estimate a refusal rests on (hgchan.budget) against the peak resident memory
    of real runs: the growth from a one-letter message to a 300-letter one must not be
    above the estimate (a refusal would let through runs that do not fit) nor far below
    it (it would refuse runs that fit). Measured while writing: 300 letters, 2.25e5 tau,
    grew 334 MB against an estimate of 537 MB keeping every step (``record=True``), and
    32 MB against 63 MB keeping the receiver's record (what send keeps for a run this
    long)."""
    from hgchan import budget

    options = ", record=True" if record == "every step" else ""
    small, _ = _peak("A", options)
    large, duration = _peak("SOFT MATTER " * 25, options)
    grown = large - small
    rows, _ = budget.record_bytes(duration, 1e-5, 8, compact=record == "receiver")
    assert grown <= rows, (grown, rows)
    assert rows <= 3 * grown, (grown, rows)


# ----------------------------------------------------------------- the small ones (item 5)
SMALL = [
    ("logspace overflow", ["sweep", "--grid", "Q=logspace(1,400,3)", "-n", "10"],
     ["grid", "+-300"]),
    ("soft codec echo", ["send", "PRR", "--set", "codec=bytes+bch31_26:soft"],
     ["'bch31_26:soft'"]),
    ("paper --out ''", ["paper", "--out", "", "--only", "equations"], ["--out"]),
]


def test_the_small_ones_are_one_line_each(hgchan, tmp_path):
    results = hgchan.run_many([args for _, args, _ in SMALL], timeout=60, cwd=tmp_path)
    for (name, _, words), (code, out, err) in zip(SMALL, results):
        lines = [line for line in err.splitlines() if line.strip()]
        assert code == 2 and len(lines) == 1, (name, code, err)
        assert "RuntimeWarning" not in err and ":soft:soft" not in err, (name, err)
        for word in words:
            assert word in lines[0], (name, word, lines[0])
    assert not list(tmp_path.iterdir()), "paper --out '' wrote into the current directory"


def test_a_bad_eye_cells_selector_fails_before_any_plot(hgchan, tmp_path):
    db = tmp_path / "e.sqlite"
    assert hgchan.run("sweep", "--grid", "Q=10,40", "-n", "10", "--batch", "10",
                      "--no-progress", "-o", str(db)).returncode == 0
    figs = tmp_path / "figs"
    done = hgchan.run("report", str(db), "--plot-dir", str(figs), "--eye-cells", "999")
    assert done.returncode == 2 and "eye_cells" in done.stderr
    assert not figs.exists() or not list(figs.iterdir())


def test_compare_receivers_refuses_an_empty_list_and_merges_repeats(hgchan):
    from hgchan.cli.receivers import _names

    assert _names("pll, pll,hilbert", ["hilbert", "pll"], "receivers") == ["pll", "hilbert"]
    (code, out, err), = hgchan.run_many([["compare-receivers", "--decoders", "", "-n", "10"]])
    assert code == 2 and "decoders" in err and len(err.strip().splitlines()) == 1, err


def test_a_noisy_sensor_without_a_camera_counts_its_frames():
    """With measurement noise and no frame_interval the sensor samples every NOISE_FRAME
    tau (0.05): the estimate must count those frames as it counts a camera set to 0.05
    (it did not: ~600 MB per array at 5 000 characters went uncounted, found by review)."""
    from hgchan.channel.reduced import ReducedChannel
    from hgchan.receiver.sensor import NOISE_FRAME
    from hgchan.scenes import load_scene

    base = load_scene("paper-send-signal")
    noisy = ReducedChannel(base.replace(measurement_noise=0.05))
    camera = ReducedChannel(base.replace(measurement_noise=0.05, frame_interval=NOISE_FRAME))
    quiet = ReducedChannel(base)
    duration = 3.0e6
    est = [ch.check_budget(duration, 8, rtol=1e-5, record="receiver")
           for ch in (noisy, camera, quiet)]
    assert est[0] == est[1] > est[2]


def test_a_receivers_own_memory_is_estimated_before_the_channel_runs(monkeypatch):
    """hilbert and pll keep an analytic signal on a grid of T_lo/32 and T_lo/64 over the
    whole record (since their grid stopped coarsening with the record's length): 475 and
    656 MB peak on 5040 letters, measured. Under HGCHAN_MEMORY_LIMIT=300M (100 MiB after
    the process's own) a 1008-letter message (7.56e5 tau; pll ~170 bytes per tau: ~123
    MiB) is refused naming the receiver, before anything is simulated; zero-crossing keeps
    nothing beside the trace and is not refused by this check."""
    from hgchan import budget
    from hgchan.errors import InputError
    from hgchan.link import send
    from hgchan.protocols import load_protocol
    from hgchan.scenes import load_scene

    monkeypatch.setenv("HGCHAN_MEMORY_LIMIT", "300M")
    ran = []
    monkeypatch.setattr("hgchan.channel.reduced.ReducedChannel.transmit",
                        lambda self, schedule: ran.append(1))
    with pytest.raises(InputError) as err:
        send("HELLO WORLD " * 84, load_scene("paper-send-signal"),
             load_protocol("paper-ternary"), receiver="pll")
    assert err.value.field == "receiver" and "MiB" in err.value.message and not ran
    assert budget.check_receiver("zero-crossing", 7.56e5) == 0.0
