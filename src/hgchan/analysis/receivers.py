r"""Every receiver/decoder pair on the same channel output (``hgchan compare-receivers``).

For each decoder the channel runs once (decoders differ in the preamble they need); every
receiver then measures that one observed width and the decoder decides. Per pair
:func:`compare_receivers` gives the symbol error rate with its 95 % Wilson interval
(:func:`hgchan.analysis.statistics.wilson_interval`), the bit rate

.. math::

    R = \frac{\log_2 M\,(1 - \mathrm{SER})}{(\Delta\tau + \mathrm{guard})
        \,(n + n_\mathrm{tail})/n}

in bits per tau (an upper bound: errors still carry some information, a code costs some;
the decoder's tail slots are counted, the run's one preamble is not), the same in bits per
hour at a reaction time :math:`t_\mathrm{react} = 1/r_0` (default 60 s: the paper puts the
reaction timescale of millimetre-scale gels at minutes; docs/design.md, notation and §8),
the compute time per symbol, how well the per-window flags track the errors against the
sent symbols (:func:`flag_shares`), and the soft-output capacity from sent level to window
period (:func:`hgchan.analysis.capacity.soft_capacity`).
"""

from __future__ import annotations

import math
import time
from typing import Any

__all__ = ["FLAG_TARGET", "T_REACT_SECONDS", "compare_receivers", "flag_shares",
           "flag_target"]


#: the default reaction time t_react = 1/r0 in seconds (module docstring)
T_REACT_SECONDS = 60.0


def flag_shares(wrong: Any, flagged: Any) -> dict[str, Any]:
    """How well the per-window flags track the errors: ``unflagged_errors`` (wrong
    decisions reported ``"ok"``) and their share of the wrong ones, ``flagged_right``
    (windows not reported ``"ok"`` whose decision was right) and their share of the
    flagged ones; a share is ``None`` where its denominator is 0.

    >>> flag_shares([True, True, False, False], [True, False, True, False])["unflagged_error_share"]
    0.5
    """
    import numpy as np

    wrong = np.asarray(wrong, dtype=bool)
    flagged = np.asarray(flagged, dtype=bool)
    n_wrong, n_flag = int(wrong.sum()), int(flagged.sum())
    missed = int(np.sum(wrong & ~flagged))
    right = int(np.sum(~wrong & flagged))
    return {"flagged": n_flag, "unflagged_errors": missed, "flagged_right": right,
            "unflagged_error_share": missed / n_wrong if n_wrong else None,
            "flagged_right_share": right / n_flag if n_flag else None}



#: issue 20's target for the flags: at most this share of the wrong decisions left "ok",
#: and at most this share of the flagged windows decided right
FLAG_TARGET = 0.10


def flag_target(errors: int, erasures: int, shares: dict[str, Any], radix: int
                ) -> dict[str, Any]:
    """Whether a pair's flags (:func:`flag_shares`) meet :data:`FLAG_TARGET`, each half,
    and why not, in words (``reason``, ``None`` where both halves hold).

    A share of unflagged errors above the target is given with its count and Wilson 95 %
    interval; where that interval still holds the target, the reason says that the
    errors are too few to tell (at dtau 250 and 10 % noise 3 of 26 unflagged, 12 % [4,
    29], was such a miss).

    Where the errors are mostly substitutions (wrong levels, not erasures), the second
    half cannot hold for a calibrated flag: among the flagged windows the share decided
    right is their mean posterior of the decided level, at least 1/M
    (:mod:`hgchan.decoder.posterior`); the reason then says so.

    >>> shares = flag_shares([True] * 10 + [False] * 20, [True] * 20 + [False] * 10)
    >>> flag_target(10, 0, shares, 3)["reason"].split(": ")
    ['flagged right 50 % > 10 %', 'the errors are wrong levels, where a calibrated flag \
leaves at least 1/3 of its flagged windows right']
    """
    from hgchan.analysis.statistics import wilson_interval

    missed, right = shares["unflagged_error_share"], shares["flagged_right_share"]
    caught = missed is None or missed <= FLAG_TARGET
    precise = right is None or right <= FLAG_TARGET
    why = []
    if not caught:
        ci = wilson_interval(shares["unflagged_errors"], errors)
        text = (f"{100 * missed:.0f} % of errors unflagged ({shares['unflagged_errors']} of "
                f"{errors}, 95 % interval [{100 * ci.low:.0f}, {100 * ci.high:.0f}] %) > "
                f"{100 * FLAG_TARGET:.0f} %")
        if ci.low <= FLAG_TARGET:
            text += ": too few errors to tell, the interval holds the target"
        why.append(text)
    if not precise:
        text = f"flagged right {100 * right:.0f} % > {100 * FLAG_TARGET:.0f} %"
        if errors and erasures < errors / 2:
            text += (": the errors are wrong levels, where a calibrated flag leaves at "
                     f"least 1/{radix} of its flagged windows right")
        elif errors:
            text += (": the errors are mostly erasures; the right windows flagged are "
                     "the receiver's not-ok windows or low confidences (the posterior "
                     "rule ignores the receiver's status)")
        why.append(text)
    return {"errors_flagged": caught, "flagged_wrong": precise,
            "reason": "; ".join(why) or None}


def compare_receivers(scene: Any, protocol: Any, receivers: list[str], decoders: list[str],
                      n_symbols: int, seed: int = 0, t_react: float = T_REACT_SECONDS,
                      flags: str = "status") -> list[dict[str, Any]]:
    """One row per (receiver, decoder): errors, SER and its interval, how well the flags
    track the errors (:func:`flag_shares`), bit rate (per tau and per hour at ``t_react``
    seconds, with the decoder's tail slots counted), time.

    ``flags``: ``"status"`` (a window is flagged when its status is not ``"ok"``,
    ``"uncertain"`` below the protocol's ``uncertain_below``: what ``send`` reports) or
    ``"posterior"`` (:func:`hgchan.decoder.posterior.posterior_flags`: the posterior of
    the decided level given the window period, learned from the preamble or by EM on the
    message's windows, replaces the receiver's window status). The row also holds the
    other rule's counts (``posterior_flags`` or ``status_flags``)."""
    import numpy as np

    from hgchan.analysis.capacity import soft_capacity
    from hgchan.analysis.statistics import wilson_interval
    from hgchan.decoder import make_decoder
    from hgchan.decoder.posterior import posterior_flags
    from hgchan.errors import InputError
    from hgchan.link import FLAG_RULES, decision_status, send_symbols
    from hgchan.receiver import make_receiver

    if flags not in FLAG_RULES:
        raise InputError("flags", flags, f"must be one of {', '.join(FLAG_RULES)}")
    symbols = np.random.default_rng(seed).integers(0, protocol.radix, n_symbols)
    rows = []
    for decoder in decoders:
        tx = send_symbols(symbols, scene, protocol, decoder=decoder, receiver=receivers[0])
        pre = tx.schedule.preamble
        for receiver in receivers:
            t0 = time.perf_counter()
            periods = make_receiver(receiver).receive(*tx.observed, tx.schedule.windows())
            t1 = time.perf_counter()
            dec = make_decoder(decoder, tx.scene, protocol)
            decoded = (dec.decode(periods, pre, tx.tail) if tx.tail
                       else dec.decode(periods, pre))
            t2 = time.perf_counter()
            confidence = dec.confidences(decoded)
            judged = decision_status(periods, decoded.symbols, confidence,
                                     protocol.uncertain_below, pre,
                                     window_status=not dec.decides_from_events)
            status = [wp.status for wp in judged.windows[pre:pre + n_symbols]]
            by_status = np.array([s != "ok" for s in status], dtype=bool)
            by_posterior = posterior_flags(
                decoded, confidence, protocol.uncertain_below, protocol.radix,
                from_events=dec.decides_from_events,
                preamble_periods=np.asarray(periods.periods, dtype=float)[:pre],
                preamble_symbols=tx.schedule.symbols[:pre])
            flagged = by_posterior if flags == "posterior" else by_status
            other = "status" if flags == "posterior" else "posterior"
            wrong = decoded.symbols != symbols
            errors = int(np.sum(wrong))
            ci = wilson_interval(errors, n_symbols)
            slots = (n_symbols + tx.tail) / n_symbols
            rate = math.log2(protocol.radix) * (1 - ci.estimate) / (
                (protocol.dtau + protocol.guard) * slots)
            soft = soft_capacity(decoded.periods, symbols, protocol.radix)
            slot_tau = (protocol.dtau + protocol.guard) * slots
            rows.append({
                "receiver": receiver, "decoder": decoder, "symbols": n_symbols,
                "errors": errors,
                "erasures": int(np.sum(decoded.symbols < 0)),
                "ser": ci.estimate, "ser_low": ci.low, "ser_high": ci.high,
                **(shares := flag_shares(wrong, flagged)), "flag_rule": flags,
                "flag_target": flag_target(errors, int(np.sum(decoded.symbols < 0)),
                                           shares, protocol.radix),
                f"{other}_flags": flag_shares(wrong, by_status if other == "status"
                                              else by_posterior),
                "uncertain": status.count("uncertain"),
                "uncertain_below": protocol.uncertain_below,
                "tail_slots": tx.tail,
                "bits_per_tau": rate, "bits_per_hour": rate * 3600.0 / t_react,
                "soft_capacity": soft.capacity, "soft_capacity_std": soft.std,
                "soft_capacity_bias": soft.bias, "soft_mutual_information":
                soft.mutual_information, "soft_bins": soft.bins,
                "soft_bits_per_tau": soft.capacity / slot_tau,
                "rate_to_soft_capacity": (rate / (soft.capacity / slot_tau)
                                          if soft.capacity > 0 else None),
                "t_react_s": t_react,
                "receive_s_per_symbol": (t1 - t0) / n_symbols,
                "decode_s_per_symbol": (t2 - t1) / n_symbols,
                "dtau": protocol.dtau, "measurement_noise": scene.measurement_noise,
            })
    return rows
