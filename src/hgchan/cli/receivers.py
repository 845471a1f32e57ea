"""``hgchan compare-receivers``: every receiver/decoder pair on the same channel output.

For each decoder the channel runs once (decoders differ in the preamble they need); every
receiver then measures that one observed width and the decoder decides. Per pair it prints
the symbol error rate with its 95 % Wilson interval
(:func:`hgchan.analysis.statistics.wilson_interval`), the bit rate
:math:`\\log_2(\\mathrm{radix})\\,(1 - \\mathrm{SER}) / (\\Delta\\tau + \\mathrm{guard})`
in bits per tau (an upper bound: errors still carry some information, a code costs some),
the same in bits per hour at a stated reaction time :math:`t_\\mathrm{react} = 1/r_0`
(``--t-react``, seconds; default 60 s: the paper puts the reaction timescale of
millimetre-scale gels at minutes, and its Da = t_pore/t_react = 1 with t_pore of the order
of minutes; docs/design.md, notation and §8), bits/h = bits/tau * 3600 / t_react, and the
receiver's and decoder's compute time per symbol. It also counts how well the per-window
flags track the errors against the sent symbols (:func:`flag_shares`: wrong decisions
reported ``"ok"``, and flagged windows that were right; a window is flagged when its status
is not ``"ok"``, ``"uncertain"`` below the protocol's ``uncertain_below``), and gives the
soft-output capacity from sent level to window period
(:func:`hgchan.analysis.capacity.soft_capacity`) in bits per symbol with its bootstrap
deviation and in bits per tau; the bit rate counts the decoder's tail slots.
``--theory`` prints the Gaussian
decision model's SER for the zero-crossing/formula pair
(:mod:`hgchan.analysis.theory`) beside the measured one; ``--theory-plot FILE.png`` draws
it against the measured SERs (:mod:`hgchan.plotting.theory`).
"""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Annotated, Any, Optional

import typer
from rich.table import Table

from hgchan.cli.common import (DEFAULT_PROTOCOL, DEFAULT_SCENE, JsonOpt, ProtocolOpt,
                               SceneOpt, SetOpt, console, emit, fmt, fmt_pm, fmt_share,
                               reported, split_sets)

app = typer.Typer()

__all__ = ["app", "compare_receivers"]


def _names(value: str | None, known: list[str], field: str) -> list[str]:
    from hgchan.errors import InputError

    if value is None:
        return list(known)
    # a name given twice is one column (dict keeps the first order)
    names = list(dict.fromkeys(v.strip() for v in value.split(",") if v.strip()))
    for name in names:
        if name not in known:
            raise InputError(field, name, f"unknown name; known: {', '.join(known)}")
    if not names:
        raise InputError(field, value, "must name at least one")
    return names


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


#: the flag rules of ``--flags``
FLAG_RULES = ("status", "posterior")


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
    from hgchan.link import decision_status, send_symbols
    from hgchan.receiver import make_receiver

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
                **flag_shares(wrong, flagged), "flag_rule": flags,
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


@app.command("compare-receivers")
@reported
def compare_receivers_command(
    scene: SceneOpt = DEFAULT_SCENE,
    protocol: ProtocolOpt = DEFAULT_PROTOCOL,
    set_: SetOpt = None,
    receivers: Annotated[Optional[str], typer.Option(
        "--receivers", metavar="A,B,...", help="Receivers to compare (default: all).")] = None,
    decoders: Annotated[Optional[str], typer.Option(
        "--decoders", metavar="A,B,...",
        help="Decoders to compare (default: formula, calibrated, template, viterbi).")] = None,
    symbols: Annotated[int, typer.Option(
        "--symbols", "-n", min=1, help="Random symbols per pair (the same for all).")] = 600,
    seed: Annotated[int, typer.Option("--seed", help="Seed of the random symbols.")] = 0,
    t_react: Annotated[float, typer.Option(
        "--t-react", metavar="SECONDS",
        help="Reaction time t_react = 1/r0 for bits per hour (default 60 s: the paper's "
             "minutes for millimetre gels).")] = T_REACT_SECONDS,
    theory: Annotated[bool, typer.Option(
        "--theory", help="Also predict the zero-crossing/formula SER from the steady-state "
                         "period jitter and a Gaussian decision model.")] = False,
    theory_plot: Annotated[Optional[Path], typer.Option(
        "--theory-plot", metavar="FILE.png",
        help="Draw the theory against the measured SERs (implies --theory).")] = None,
    flags: Annotated[str, typer.Option(
        "--flags", metavar="status|posterior",
        help="Flag rule counted: the window status (default) or the posterior of the "
             "decided level given the window period (hgchan.decoder.posterior).")
    ] = "status",
    json_: JsonOpt = False,
) -> None:
    """Compare every receiver/decoder pair on the same channel output: SER with its 95 % interval, bit rate in bits per tau, compute time per symbol.

    The channel runs once per decoder; every receiver measures that output. Exit 2 on bad input.
    """
    from hgchan.decoder import decoder_names
    from hgchan.protocols import load_protocol
    from hgchan.receiver import receiver_names
    from hgchan.scenes import load_scene

    rx = _names(receivers, receiver_names(), "receivers")
    default = [d for d in ("formula", "calibrated", "template", "viterbi")
               if d in decoder_names()]
    # an empty --decoders "" names none (an error), it does not mean the defaults
    dec = _names(decoders, decoder_names(), "decoders") if decoders is not None else default
    scene_over, protocol_over = split_sets(set_)
    sc = load_scene(scene, scene_over)
    pr = load_protocol(protocol, protocol_over)
    if not (math.isfinite(t_react) and t_react > 0):
        from hgchan.errors import InputError

        raise InputError("t_react", t_react, "must be a positive number of seconds")
    from hgchan.analysis.sweep import check_seed
    from hgchan.errors import checked
    from hgchan.numeric import MAX_SYMBOLS

    checked("--symbols", symbols, low=1, high=MAX_SYMBOLS, integer=True)
    seed = check_seed(seed, "--seed")
    if theory_plot is not None:
        from hgchan.errors import InputError
        from hgchan.plotting.figure import check_path

        try:
            check_path(theory_plot)
        except InputError as exc:
            raise InputError("theory_plot", exc.value, exc.message) from None
        theory = True
    if flags not in FLAG_RULES:
        from hgchan.errors import InputError

        raise InputError("flags", flags, f"must be one of {', '.join(FLAG_RULES)}")
    rows = compare_receivers(sc, pr, rx, dec, symbols, seed, t_react, flags)
    prediction = None
    if theory:
        from hgchan.analysis.theory import predict_ser, verdict

        prediction = predict_ser(sc, pr, seed=seed)
        for r in rows:
            if (r["receiver"], r["decoder"]) == ("zero-crossing", "formula"):
                prediction["measured"] = {k: r[k] for k in ("ser", "ser_low", "ser_high")}
                prediction["verdict"] = verdict(prediction["ser"], r["ser_low"],
                                                r["ser_high"])
                prediction["verdict_std"] = verdict(prediction["ser_std"], r["ser_low"],
                                                    r["ser_high"])
                if prediction.get("ser_window") is not None:
                    prediction["verdict_window"] = verdict(prediction["ser_window"],
                                                           r["ser_low"], r["ser_high"])

    if theory_plot is not None and prediction is not None:
        from hgchan.plotting.theory import plot_theory

        plot_theory(prediction, rows, theory_plot, title=f"{sc.name}, {pr.name}, dtau = "
                    f"{pr.dtau:g}, measurement noise {sc.measurement_noise:g}, {symbols} "
                    "symbols")

    def render() -> None:
        table = Table(title=f"{sc.name}, {pr.name}, dtau = {pr.dtau:g}, Q = {sc.coupling:g}, "
                            f"measurement noise {sc.measurement_noise:g}, {symbols} symbols")
        for col in ("receiver", "decoder", "errors", "SER", "95 % interval",
                    "errors unflagged", "flagged right", "bits/tau",
                    "soft C bits/sym", "soft C bits/tau",
                    f"bits/h (t_react {t_react:g} s)", "ms/symbol"):
            table.add_column(col, justify="left" if col in ("receiver", "decoder")
                             else "right")

        for r in rows:
            table.add_row(r["receiver"], r["decoder"], str(r["errors"]), fmt(r["ser"], ".3g"),
                          f"[{fmt(r['ser_low'], '.2g')}, {fmt(r['ser_high'], '.2g')}]",
                          fmt_share(r["unflagged_errors"], r["unflagged_error_share"]),
                          fmt_share(r["flagged_right"], r["flagged_right_share"]),
                          fmt(r["bits_per_tau"], ".4f"),
                          fmt_pm(r["soft_capacity"], r["soft_capacity_std"]),
                          fmt(r["soft_bits_per_tau"], ".4f"), fmt(r["bits_per_hour"], ".3g"),
                          fmt(1e3 * (r["receive_s_per_symbol"] + r["decode_s_per_symbol"]),
                              ".3g"))
        console(min_width=160).print(table)
        out = console(min_width=120)
        rule = (f"its status is not 'ok' ('uncertain' below confidence "
                f"{pr.uncertain_below:g})" if flags == "status" else
                f"erased, its confidence is below {pr.uncertain_below:g} or (window-period "
                "decoders) the posterior of its level given its period is below 0.5")
        out.print(f"flags: a window is flagged when {rule}; 'errors unflagged' are wrong "
                  "decisions reported 'ok', 'flagged right' flagged windows decoded right. "
                  "soft C: Blahut-Arimoto capacity of sent level -> window period, "
                  "log T in equal-width cells (hgchan.analysis.capacity.soft_capacity), "
                  "± bootstrap std; bits/tau = log2(M) (1 - SER) over the message's and the decoder's "
                  "tail slots (the one preamble of the run not counted)")
        if prediction is not None:
            _render_theory(prediction)
        if theory_plot is not None:
            console().print(f"wrote {theory_plot}")

    emit(json_=json_, data=lambda: {"scene": sc.name, "protocol": pr.name, "rows": rows,
                                    "t_react_s": t_react, "theory": prediction,
                                    "theory_plot": None if theory_plot is None
                                    else str(theory_plot)},
         render=render)


def _render_theory(prediction: dict[str, Any]) -> None:
    table = Table(title="theory (zero-crossing/formula): steady-state jitter, Gaussian "
                        f"decision model, {prediction['windows_per_level']} windows a level")
    for col in ("level", "median T", "sigma (MAD)", "sigma (std)", "erasures",
                "periods used", "decision interval", "P(error) core", "P(error) std"):
        table.add_column(col, justify="right")
    for r in prediction["levels"]:
        table.add_row(fmt(r["level"], ".3g"), fmt(r["mean_period"], ".4g"),
                      fmt(r["sigma"], ".3g"), fmt(r["sigma_std"], ".3g"),
                      fmt(r["erasures"], ".3g"), fmt(r["used_periods"], ".3g"),
                      f"({fmt(r['threshold_low'], '.4g')}, {fmt(r['threshold_high'], '.4g')})",
                      fmt(r["p_error"], ".3g"), fmt(r["p_error_std"], ".3g"))
    out = console(min_width=120)
    out.print(table)
    measured = prediction.get("measured")
    if measured:
        out.print(f"SER theory {prediction['ser']:.3g} (core width; {prediction['verdict']}) "
                  f"and {prediction['ser_std']:.3g} (full spread; "
                  f"{prediction['verdict_std']}) against measured {measured['ser']:.3g} "
                  f"[{measured['ser_low']:.2g}, {measured['ser_high']:.2g}]")
    if "window_reason" in prediction:
        if prediction.get("ser_window") is None:
            out.print("steady-state window model (erasures and the observed noise): no "
                      f"number: {prediction['window_reason']}")
        else:
            tail = (f" against measured ({prediction['verdict_window']})"
                    if measured and "verdict_window" in prediction else "")
            out.print("steady-state window model (erasures and the observed noise, "
                      f"{prediction['window_windows_per_level']} windows a level): SER "
                      f"{prediction['ser_window']:.3g}{tail}")
