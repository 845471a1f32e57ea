"""``hgchan compare-receivers``: every receiver/decoder pair on the same channel output.

The rows come from :func:`hgchan.analysis.receivers.compare_receivers` (SER with its 95 %
interval, the flags against the errors, bits per tau and per hour at ``--t-react``, the
soft-output capacity, compute time); this module parses the options and prints them.
``--theory`` prints the Gaussian decision model's SER for the zero-crossing/formula pair
(:mod:`hgchan.analysis.theory`) beside the measured one; ``--theory-plot FILE.png`` draws
it against the measured SERs (:mod:`hgchan.plotting.theory`).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Any, Optional

import typer
from rich.table import Table

from hgchan.analysis.receivers import FLAG_TARGET, T_REACT_SECONDS, compare_receivers
from hgchan.cli.common import (DEFAULT_PROTOCOL, DEFAULT_SCENE, FlagsOpt, JsonOpt,
                               ProtocolOpt, SceneOpt, SetOpt, console, emit, fmt, fmt_pm,
                               fmt_share, reported, split_sets)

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
    flags: FlagsOpt = "status",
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
        missed = [r for r in rows if r["flag_target"]["reason"]]
        if missed:
            out.print(f"flag target (at most {100 * FLAG_TARGET:.0f} % of errors unflagged, "
                      f"at most {100 * FLAG_TARGET:.0f} % of flagged windows right) not met by "
                      f"{len(missed)} of {len(rows)} pairs:")
            for r in missed:
                out.print(f"  {r['receiver']}/{r['decoder']}: {r['flag_target']['reason']}")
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
