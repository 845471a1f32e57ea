"""hgchan.analysis.receivers: the rows of ``compare-receivers``, called from Python."""

from __future__ import annotations

import math

import numpy as np

from hgchan.analysis.receivers import compare_receivers, flag_shares


def test_flag_shares_match_a_count_by_hand():
    """Against a plain loop over random windows (independent of the vectorised counts)."""
    rng = np.random.default_rng(3)
    for _ in range(20):
        wrong = rng.random(50) < 0.3
        flagged = rng.random(50) < 0.4
        missed = sum(1 for w, f in zip(wrong, flagged) if w and not f)
        right = sum(1 for w, f in zip(wrong, flagged) if f and not w)
        got = flag_shares(wrong, flagged)
        assert got["unflagged_errors"] == missed and got["flagged_right"] == right
        assert got["flagged"] == int(flagged.sum())
        n_wrong = int(wrong.sum())
        assert got["unflagged_error_share"] == (missed / n_wrong if n_wrong else None)
    none = flag_shares([False, False], [False, False])
    assert none["unflagged_error_share"] is None and none["flagged_right_share"] is None


def test_clean_channel_at_the_paper_slot_gives_the_full_rate():
    """Δτ = 250 without noise: every window holds several periods (T ≤ 56.6 τ), so every
    receiver decodes all symbols (the paper's operating point; docs/receivers.md). With
    SER 0 and no tail slot the rate is log2(3)/250 bit/τ, and 3600/60 times that per hour
    at t_react = 60 s."""
    from hgchan.protocols import load_protocol
    from hgchan.scenes import load_scene

    scene = load_scene("paper-send-signal")
    protocol = load_protocol("paper-ternary")
    rows = compare_receivers(scene, protocol, ["zero-crossing", "crossing-times"],
                             ["formula"], 12, seed=1)
    assert [(r["receiver"], r["decoder"]) for r in rows] == [
        ("zero-crossing", "formula"), ("crossing-times", "formula")]
    for r in rows:
        assert r["errors"] == 0 and r["erasures"] == 0 and r["tail_slots"] == 0
        assert math.isclose(r["bits_per_tau"], math.log2(3) / 250.0, rel_tol=1e-12)
        assert math.isclose(r["bits_per_hour"], r["bits_per_tau"] * 60.0, rel_tol=1e-12)
        assert r["unflagged_errors"] == 0


def test_a_transmission_flags_as_compare_receivers_counts():
    """compare_receivers computes the posterior rule's flags on its own (it measures every
    receiver on one channel output); Transmission.flags("posterior"), which the sweeps
    use, must give the same counts on the same message (Δτ 60, 5 % noise)."""
    from hgchan.link import send_symbols
    from hgchan.protocols import load_protocol
    from hgchan.scenes import load_scene

    scene = load_scene("paper-send-signal").replace(measurement_noise=0.05)
    protocol = load_protocol("paper-ternary", {"dtau": 60})
    (row,) = compare_receivers(scene, protocol, ["crossing-times"], ["formula"], 150, seed=2)
    symbols = np.random.default_rng(2).integers(0, 3, 150)
    tx = send_symbols(symbols, scene, protocol, receiver="crossing-times")
    wrong = tx.decoded.symbols != tx.sent_symbols
    assert int(wrong.sum()) == row["errors"] > 0
    assert flag_shares(wrong, tx.flags("posterior")) == row["posterior_flags"]
    assert flag_shares(wrong, tx.flags("status")) == {
        k: row[k] for k in row["posterior_flags"]}


def test_flag_target_says_which_half_fails_and_why():
    """Counts by hand against FLAG_TARGET = 10 %: 20 errors with 3 unflagged (15 %) fail
    the first half; 39 flagged of which 22 right (56 %) fail the second, with the 1/M
    reason when the errors are wrong levels (no erasures) and without it when most are
    erasures; 1 of 20 unflagged (5 %) and 1 right of 20 flagged (5 %) meet both."""
    from hgchan.analysis.receivers import flag_target
    from hgchan.analysis.statistics import wilson_interval

    wrong = np.r_[np.ones(20, bool), np.zeros(80, bool)]
    flagged = np.r_[np.ones(17, bool), np.zeros(3, bool), np.ones(22, bool), np.zeros(58, bool)]
    shares = flag_shares(wrong, flagged)
    got = flag_target(20, 0, shares, 3)
    assert (got["errors_flagged"], got["flagged_wrong"]) == (False, False)
    ci = wilson_interval(3, 20)       # [5, 36] %: it holds 10 %, too few errors to tell
    assert got["reason"].startswith(
        f"15 % of errors unflagged (3 of 20, 95 % interval [{100 * ci.low:.0f}, "
        f"{100 * ci.high:.0f}] %) > 10 %: too few errors to tell, the interval holds the "
        "target; flagged right 56 %")
    assert "at least 1/3" in got["reason"]
    assert "1/3" not in flag_target(20, 15, shares, 3)["reason"]
    assert "mostly erasures" in flag_target(20, 15, shares, 3)["reason"]
    flagged = np.r_[np.ones(19, bool), np.zeros(1, bool), np.ones(1, bool), np.zeros(79, bool)]
    good = flag_target(20, 0, flag_shares(wrong, flagged), 3)
    assert good == {"errors_flagged": True, "flagged_wrong": True, "reason": None}
    # 30 of 100 unflagged: 30 % [22, 40], whose interval excludes 10 %: no "too few"
    wrong = np.r_[np.ones(100, bool), np.zeros(100, bool)]
    flagged = np.r_[np.ones(70, bool), np.zeros(130, bool)]
    many = flag_target(100, 0, flag_shares(wrong, flagged), 3)["reason"]
    assert many.startswith("30 % of errors unflagged (30 of 100, 95 % interval [22, 40] %)")
    assert "too few" not in many
