"""``hgchan compare-receivers``: every receiver/decoder pair on the same channel output.

For each decoder the channel runs once (decoders differ in the preamble they need); every
receiver then measures that one observed width and the decoder decides. Per pair it prints
the symbol error rate with its 95 % Wilson interval
(:func:`hgchan.analysis.statistics.wilson_interval`), the bit rate
:math:`\\log_2(\\mathrm{radix})\\,(1 - \\mathrm{SER}) / (\\Delta\\tau + \\mathrm{guard})`
in bits per tau (an upper bound: errors still carry some information, a code costs some),
and the receiver's and decoder's compute time per symbol.
"""

from __future__ import annotations

import math
import time
from typing import Annotated, Any, Optional

import typer
from rich.table import Table

from hgchan.cli.common import (DEFAULT_PROTOCOL, DEFAULT_SCENE, JsonOpt, ProtocolOpt,
                               SceneOpt, SetOpt, console, emit, fmt, reported, split_sets)

app = typer.Typer()

__all__ = ["app", "compare_receivers"]


def _names(value: str | None, known: list[str], field: str) -> list[str]:
    from hgchan.errors import InputError

    if value is None:
        return list(known)
    names = [v.strip() for v in value.split(",") if v.strip()]
    for name in names:
        if name not in known:
            raise InputError(field, name, f"unknown name; known: {', '.join(known)}")
    if not names:
        raise InputError(field, value, "must name at least one")
    return names


def compare_receivers(scene: Any, protocol: Any, receivers: list[str], decoders: list[str],
                      n_symbols: int, seed: int = 0) -> list[dict[str, Any]]:
    """One row per (receiver, decoder): errors, SER and its interval, bit rate, time."""
    import numpy as np

    from hgchan.analysis.statistics import wilson_interval
    from hgchan.decoder import make_decoder
    from hgchan.link import send_symbols
    from hgchan.receiver import make_receiver

    symbols = np.random.default_rng(seed).integers(0, protocol.radix, n_symbols)
    rows = []
    for decoder in decoders:
        tx = send_symbols(symbols, scene, protocol, decoder=decoder, receiver=receivers[0])
        for receiver in receivers:
            t0 = time.perf_counter()
            periods = make_receiver(receiver).receive(*tx.observed, tx.schedule.windows())
            t1 = time.perf_counter()
            decoded = make_decoder(decoder, tx.scene, protocol).decode(
                periods, tx.schedule.preamble)
            t2 = time.perf_counter()
            errors = int(np.sum(decoded.symbols != symbols))
            ci = wilson_interval(errors, n_symbols)
            rate = math.log2(protocol.radix) * (1 - ci.estimate) / (protocol.dtau
                                                                     + protocol.guard)
            rows.append({
                "receiver": receiver, "decoder": decoder, "symbols": n_symbols,
                "errors": errors,
                "erasures": int(np.sum(decoded.symbols < 0)),
                "ser": ci.estimate, "ser_low": ci.low, "ser_high": ci.high,
                "bits_per_tau": rate,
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
    dec = _names(decoders, decoder_names(), "decoders") if decoders else default
    scene_over, protocol_over = split_sets(set_)
    sc = load_scene(scene, scene_over)
    pr = load_protocol(protocol, protocol_over)
    rows = compare_receivers(sc, pr, rx, dec, symbols, seed)

    def render() -> None:
        table = Table(title=f"{sc.name}, {pr.name}, dtau = {pr.dtau:g}, Q = {sc.coupling:g}, "
                            f"measurement noise {sc.measurement_noise:g}, {symbols} symbols")
        for col in ("receiver", "decoder", "errors", "SER", "95 % interval", "bits/tau",
                    "ms/symbol"):
            table.add_column(col, justify="left" if col in ("receiver", "decoder")
                             else "right")
        for r in rows:
            table.add_row(r["receiver"], r["decoder"], str(r["errors"]), fmt(r["ser"], ".3g"),
                          f"[{fmt(r['ser_low'], '.2g')}, {fmt(r['ser_high'], '.2g')}]",
                          fmt(r["bits_per_tau"], ".4f"),
                          fmt(1e3 * (r["receive_s_per_symbol"] + r["decode_s_per_symbol"]),
                              ".3g"))
        console(min_width=120).print(table)

    emit(json_=json_, data=lambda: {"scene": sc.name, "protocol": pr.name, "rows": rows},
         render=render)
