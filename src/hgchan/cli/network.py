"""``hgchan network``: messages through networks of gels (:mod:`hgchan.network`).

``list`` and ``show`` the built-in network scenes, ``send`` text through one (a decode table
per receiving gel, a verdict per link, the locking table), ``reach`` how far a message
carries along a passive chain as it grows longer and its coupling weaker.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any, Optional

import typer
from rich.table import Table
from rich.text import Text

from hgchan.cli.common import (DEFAULT_PROTOCOL, JsonOpt, NameArg, PlotOpt, ProtocolOpt,
                               ReceiverOpt, RtolOpt, SetOpt, check_plot, console, emit, fmt,
                               reported, split_sets, warn)

app = typer.Typer(name="network", no_args_is_help=True,
                  help="Networks of gels: chains, broadcast, a shared pool, relays, several "
                       "senders.")

DEFAULT_NETWORK = "chain-3"
#: the largest run a command accepts: gels x slots (a chain of 64 gels over 3000 slots)
MAX_GEL_SLOTS = 200_000

NetSceneOpt = Annotated[str, typer.Option(
    "--scene", "-s", metavar="NAME|FILE",
    help="Built-in network scene (see [bold]hgchan network list[/bold]) or a TOML file.")]
TextsArg = Annotated[Optional[list[str]], typer.Argument(
    metavar="TEXT...", show_default=False,
    help="One text per sender, in the scene's order (one text for several senders: each "
         "sends it).")]
NetDecoderOpt = Annotated[str, typer.Option(
    "--decoder", "-d", metavar="NAME",
    help="calibrated (default: learn each level's period at each gel from the preamble) or "
         "formula (the N-gel strong-coupling period, one sender).")]
AccessOpt = Annotated[str, typer.Option(
    "--access", metavar="joint|tdma",
    help="Several senders: joint (all at once, decoded jointly) or tdma (turns).")]
NetSyncOpt = Annotated[Optional[str], typer.Option(
    "--sync", metavar="known|preamble", show_default="preamble if a held gel starts late "
    "or runs on a wrong clock, else known",
    help="known: decode the nominal windows (the ideal clock); preamble: every receiving "
         "gel and relay finds its source's frame start and slot from the preamble it "
         "measures (the protocol's preamble, or the shortest de Bruijn one of at least 8 "
         "symbols where the protocol's is shorter than 8 symbols or misses a level).")]
AtOpt = Annotated[Optional[str], typer.Option(
    "--at", metavar="GEL,...|all",
    help="Decode at these gels (default: the receivers; all: every free gel).")]
#: a sweep decodes at every free gel unless told otherwise (its default is "all"; it shared
#: send's help, which said "default: the receivers" beside "[default: all]")
SweepAtOpt = Annotated[str, typer.Option(
    "--at", metavar="GEL,...|all",
    help="Decode at these gels, comma-separated, or all: every gel that is not held "
         "(passive gels and receivers; not senders or relays), one row each.")]


def _sets(set_: list[str] | None) -> tuple[dict[str, Any], dict[str, Any]]:
    """``--set`` of a network command: physics, network (``topology``, ``gels[1].position``,
    ...: :func:`hgchan.network.scene.with_changes`) and protocol fields."""
    return split_sets(set_, network=True)


def _targets(at: str | None) -> list[str] | None:
    """``--at``: gel names, comma-separated, or ``all`` alone; None for the default. An
    empty list, a name given twice or ``all`` among names is refused (an empty ``--at``
    decoded nothing and exited 0; ``all,rx`` said that 'all' names no gel)."""
    from hgchan.errors import InputError

    if at is None:
        return None
    names = [a.strip() for a in at.split(",") if a.strip()]
    if not names:
        raise InputError("at", at, "give the gels to decode at (names, comma-separated), or "
                         "all")
    if "all" in names and len(names) > 1:
        raise InputError("at", at, "all means every free gel: give it alone, or names")
    twice = sorted({a for a in names if names.count(a) > 1})
    if twice:
        raise InputError("at", at, f"names {', '.join(twice)} twice")
    return names


def _check_frames(net: Any, dtaus: Any) -> None:
    """The camera's frame interval against every symbol duration a sweep's grid uses,
    before any point runs (send and reach: :func:`hgchan.network.link.send_network`
    checks its one dtau): as in the two-gel link
    (:func:`hgchan.receiver.sensor.check_frame_interval`), every symbol needs frames inside
    it (a network ran frame_interval = 1e5 and decoded 9 of 9 wrong)."""
    from hgchan.receiver.sensor import check_frame_interval

    for dtau in dtaus:
        check_frame_interval(net.physics.frame_interval, float(dtau))


def _bounded(net: Any, protocol: Any, n_symbols: int) -> None:
    from hgchan.errors import InputError

    slots = n_symbols + len(protocol.preamble_symbols) + 2
    if net.n * slots > MAX_GEL_SLOTS:
        raise InputError("text", f"{n_symbols} symbols x {net.n} gels",
                         f"more than {MAX_GEL_SLOTS} gel-slots in one run (memory and time "
                         "grow with both); send a shorter text")


@app.command("list")
@reported
def list_() -> None:
    """The built-in network scenes."""
    from hgchan.network.scene import load_network, network_names

    table = Table(title="network scenes")
    for col in ("name", "gels", "topology", "roles", "description"):
        table.add_column(col)
    for name in network_names():
        net = load_network(name)
        roles = ", ".join(f"{r} {len(net.with_role(r))}" for r in
                          ("sender", "relay", "receiver", "passive") if net.with_role(r))
        table.add_row(name, str(net.n), net.topology, roles, net.physics.description)
    console().print(table)


@app.command()
@reported
def show(name: NameArg) -> None:
    """Print a network scene as TOML (copy, edit, pass with --scene FILE)."""
    from hgchan.network.scene import builtin_network_dir, load_network

    net = load_network(name)
    path = builtin_network_dir() / f"{name}.toml"
    if path.is_file():
        typer.echo(path.read_text(encoding="utf-8"), nl=False)
    else:
        typer.echo(Path(name).read_text(encoding="utf-8"), nl=False)
    del net


@app.command()
@reported
def send(
    texts: TextsArg = None,
    scene: NetSceneOpt = DEFAULT_NETWORK,
    protocol: ProtocolOpt = DEFAULT_PROTOCOL,
    set_: SetOpt = None,
    decoder: NetDecoderOpt = "calibrated",
    receiver: ReceiverOpt = "zero-crossing",
    access: AccessOpt = "joint",
    at: AtOpt = None,
    sync: NetSyncOpt = None,
    rtol: RtolOpt = None,
    plot: PlotOpt = None,
    json_: JsonOpt = False,
) -> None:
    """Send TEXT from the sender gel(s) through a network and decode it at every receiver.

    Prints one decode table per receiving gel, a verdict per link (hops from the sender, symbol errors) and the locking table (period of every gel, ratio to the sender's, phase lag, cluster, order parameter). [bold]--plot[/bold] draws the gel widths along the network over time (a kymograph) and every gel's period over time. Exit 0 even when symbols are decoded wrong; 2 on bad input; 3 on a numerical failure.

    Imperfect held gels: [bold]--set start_offset=40 --set clock_error=0.03[/bold] (also clock_drift, strain_jitter) sets the senders' timing; the scene file's table of a held gel (sender or relay) may give it its own. With a start offset or a clock error every receiving gel and relay synchronises on the preamble (each decode table's title gives the located t0 and slot), and a relay plays one located slot later on its own clock. Several senders share one start and one clock (a sender's own is refused), and are found from their joint or interleaved preambles; relays work with one sender only (with several they would hear the combination, which one strain cannot re-play: refused). A held gel's preamble must start within 8 slots (its offset plus the relays' latency, whatever the sync), and under preamble sync every clock within +-3.5 % (the search's range): else exit 2 naming the field.
    """
    from hgchan.decoder import check_decoder_name
    from hgchan.network.link import send_network
    from hgchan.network.scene import load_network
    from hgchan.protocols import load_protocol
    from hgchan.receiver import make_receiver

    check_decoder_name(decoder)
    make_receiver(receiver)
    check_plot(plot)
    scene_over, protocol_over = _sets(set_)
    net = load_network(scene, scene_over)
    pr = load_protocol(protocol, protocol_over)
    texts = list(texts) if texts else ["PRR"]
    for t in texts:
        _bounded(net, pr, len(pr.encode(t)))
    targets = _targets(at)
    if access == "tdma" and len(net.senders) == 1:  # accepted, and the same as joint
        from hgchan.errors import InputError

        raise InputError("access", access, f"tdma takes turns between several senders; "
                         f"scene {net.name!r} has one ({net.names[net.senders[0]]})")
    options: dict[str, Any] = {}
    if rtol is not None:
        options.update(rtol=rtol, atol=rtol * 1e-3)
    from hgchan.cli.common import progress_callback

    options["progress"] = progress_callback(f"network of {net.n} gels")
    if net.n >= 16:  # decoding takes seconds at every gel of a large network (~22 s at 64)
        _status(f"simulating {net.n} gels, then decoding at each gel asked for (--at)")
    tx = send_network(texts if len(texts) > 1 else texts[0], net, pr, receiver=receiver,
                      decoder=decoder, access=access, at=targets, sync=sync, **options)
    warn(tx.warnings)

    def render() -> None:
        out = console()
        for link in tx.links:
            out.print(_link_table(tx, link))
        out.print(_locking_table(tx))
        for link in tx.links:
            hops = f"{link.hops} hop{'s' * (link.hops != 1)}"
            verdict = (f"{net.names[link.sender]} -> {link.name} ({hops}): "
                       f"{link.text!r} -> {link.decoded_text!r}  {link.symbol_errors} of "
                       f"{link.sent.size} symbol errors")
            out.print(Text(verdict, style="bold green" if link.ok else "bold red"))
        if not tx.causal:
            out.print(Text("not causal: a relay played a symbol before it had decoded it "
                           "(the warning says which): the run is not ok", style="bold red"))
        for r, rec in tx.relay_frames.items():
            out.print(f"relay {net.names[r]} synchronised at {rec['upstream']}: "
                      f"{_frame_text(rec['frame'])}; plays from t = {rec['start']:.2f} tau")
        rate = tx.sum_rate()
        passes = f"{tx.relay_passes} pass{'' if tx.relay_passes == 1 else 'es'}"
        extra = ((f", relays settled in {passes}" if tx.relay_settled
                  else f", relays not settled after {passes}") if net.relays else "")
        if tx.sync == "preamble":
            extra += ", preamble sync"
        out.print(f"scene {net.name} ({net.n} gels, {net.topology}), {tx.decoder} decoder, "
                  f"{tx.receiver} receiver, {tx.trace.stats.get('kernel')} kernel, channel "
                  f"{tx.timings.get('channel', float('nan')):.2g} s; "
                  f"{rate['raw_bits_per_tau']:.3g} bits/tau raw per message slot, "
                  f"{rate['frame_bits_per_tau']:.3g} over the whole run (preamble, start "
                  f"offsets, relays' latency){extra}")

    def draw(path: Path) -> None:
        from hgchan.plotting.network import plot_network

        plot_network(tx, path)

    emit(json_=json_, data=tx.to_dict, render=render, plot=plot, draw=draw)


def _frame_text(frame: dict[str, Any] | None) -> str:
    """A located frame in a few words (the ``sync`` record of a link or a relay)."""
    if frame is None:
        return "known frame"
    if frame["failed"]:
        return f"no frame ({frame['failed']})"
    def pm(key: str) -> str:
        u = frame.get(f"{key}_uncertainty")
        return "" if u is None else f" +- {u:.2g}"

    drift = (f", drift {frame['drift']:+.3g} tau/slot{pm('drift')}"
             if frame.get("drift") else "")
    return (f"t0 = {frame['t0']:.2f}{pm('t0')} tau, slot = {frame['slot']:.2f}{pm('slot')} "
            f"tau{drift} (rms phase residual {frame['residual']:.2g})")


def _link_table(tx: Any, link: Any) -> Table:
    net = tx.scene
    title = (f"{link.text!r} from {net.names[link.sender]} at {link.name} "
             f"({link.role}, {link.hops} hop{'s' * (link.hops != 1)})")
    if tx.sync == "preamble" and link.sync_error:
        title += "; no frame found: every symbol erased"
    elif tx.sync == "preamble":
        whose = (f"{net.names[link.source]}'s preamble" if len(net.senders) == 1 else
                 "the senders' joint preamble" if tx.access == "joint" else
                 "the senders' preambles")
        title += f"; synchronised on {whose}: " + _frame_text(link.to_dict()["sync"])
    table = Table(title=Text(title), title_justify="left")
    for name in ("win", "sent", "period", "status", "conf", "got", ""):
        table.add_column(name, justify="right" if name != "status" else "left")
    n_pre = len(link.periods) - link.sent.size
    for k, (sent, got) in enumerate(zip(link.sent, link.decoded)):
        T = link.periods[n_pre + k] if n_pre + k < len(link.periods) else float("nan")
        status = link.statuses[k] if k < len(link.statuses) else ""
        conf = (link.confidence[k] if link.confidence is not None
                and k < len(link.confidence) else float("nan"))
        good = int(sent) == int(got)
        table.add_row(str(k), str(int(sent)), fmt(T, ".2f"), status, fmt(conf, ".2f"),
                      "?" if int(got) < 0 else str(int(got)),
                      Text("✓", style="green") if good else Text("✗", style="red"))
    return table


def _locking_table(tx: Any) -> Table:
    from hgchan.network.diagnostics import locking_table, order_parameter

    rows = locking_table(tx.scene, tx.trace)
    _, R = order_parameter(tx.scene, tx.trace)
    import numpy as np

    Rm = float(np.nanmean(R)) if np.any(np.isfinite(R)) else float("nan")
    table = Table(title=Text(f"locking over the last half of the run (order parameter "
                             f"R = {Rm:.3f})"), title_justify="left")
    for col in ("gel", "role", "cycles", "period", "ratio", "locked", "phase lag",
                "cluster"):
        table.add_column(col, justify="left" if col in ("gel", "role") else "right")
    for r in rows:
        table.add_row(r["gel"], r["role"], str(r["cycles"]), fmt(r["period"], ".4g"),
                      fmt(r["ratio"], ".4f"), "yes" if r["locked"] else "no",
                      fmt(r["phase_lag"], ".3f"), str(r["cluster"]))
    return table


@app.command()
@reported
def reach(
    lengths: Annotated[str, typer.Option(
        "--lengths", help="Chain lengths N (gels, the sender included), comma-separated.")
    ] = "3,5,8",
    couplings: Annotated[str, typer.Option(
        "--couplings", help="Coupling Q of each gap, comma-separated.")] = "40,0.01,0.004",
    text: Annotated[str, typer.Option("--text", help="The message.")] = "PRR",
    protocol: ProtocolOpt = DEFAULT_PROTOCOL,
    set_: SetOpt = None,
    receiver: ReceiverOpt = "zero-crossing",
    json_: JsonOpt = False,
) -> None:
    """How far a message carries along a passive chain: the symbol errors at every gel,
    for each length N and coupling Q (one row each), and whether each gel stays locked to
    the sender. A relay restores what a weak link loses: see [bold]hgchan network send
    --scene relay-row[/bold] against [bold]--scene passive-row[/bold]."""
    from hgchan.errors import InputError
    from hgchan.network.diagnostics import locking_table
    from hgchan.network.link import send_network
    from hgchan.network.scene import MAX_GELS, network_from_dict
    from hgchan.protocols import load_protocol
    from hgchan.scenes import Scene

    def numbers(raw: str, field: str, cast: Any) -> list[Any]:
        try:
            values = [cast(x) for x in raw.split(",") if x.strip()]
        except ValueError:
            raise InputError(field, raw, "expected comma-separated numbers") from None
        if not values:
            raise InputError(field, raw, "give at least one value")
        return values

    from hgchan.errors import checked
    from hgchan.network.scene import MAX_COUPLING

    Ns = numbers(lengths, "lengths", int)
    Qs = [checked("couplings", q, low=0, high=MAX_COUPLING, low_open=True,
                  why="the coupling of each gap, bounded as the scene's Q")
          for q in numbers(couplings, "couplings", float)]
    if len(Ns) * len(Qs) > 64:
        raise InputError("lengths", lengths, "at most 64 chains in one call")
    for N in Ns:
        if not 2 <= N <= MAX_GELS:
            raise InputError("lengths", N, f"a chain has 2 to {MAX_GELS} gels")
    scene_over, protocol_over = split_sets(set_, network=True)
    for key in scene_over:  # reach builds its chains: these would be overwritten, unused
        if key in ("Q", "kappa1", "kappa2", "E") or key not in Scene.model_fields:
            raise InputError("set", f"{key}={scene_over[key]!r}", "reach builds its own "
                             "chains (one sender, passive gels, one receiver, 25 a0 apart, "
                             "each gap coupled with a Q of --couplings): set the shared "
                             "physics and the protocol only, or use network send --scene")
    pr = load_protocol(protocol, protocol_over)
    from hgchan import signals
    from hgchan.cli.common import progress_callback
    from hgchan.errors import Interrupted

    results = []
    total = len(Ns) * len(Qs)
    for N in Ns:
        _bounded(type("n", (), {"n": N})(), pr, len(pr.encode(text)))
    for N in Ns:
        for Q in Qs:
            where = f"chain {len(results) + 1} of {total}: N = {N}, Q = {Q:g}"
            signals.progress(f"in reach, at {where}")
            gels = [{"name": f"g{i}", "position": 26.0 * i,
                     "role": "sender" if i == 0 else ("receiver" if i == N - 1 else "passive")}
                    for i in range(N)]
            # the reference gap is the chain's gap, so that each gap couples with Q
            # whatever ell the --set gives (before, --set ell=2.5 made every Q ten times
            # weaker than the table said)
            net = network_from_dict({"A": 1.0, "B": 15.0, "Y_star": 5.0, "Phi_inf": 1.5,
                                     "ell": 25.0, **scene_over, "Q": Q, "topology": "row",
                                     "reference_gap": 25.0, "gels": gels}, scene_over)
            _status(f"{where}: simulating {N} gels, then decoding at {N - 1}")
            try:
                tx = send_network(text, net, pr, receiver=receiver, at=["all"],
                                  progress=progress_callback(where))
            except KeyboardInterrupt as exc:  # say which chain, not only scene 'custom'
                line, note = signals.stopped_line(exc), f"in reach, at {where}"
                line += "" if note in line else f"; {note}"
                raise Interrupted(f"{line}; {len(results)} of {total} chains done",
                                  signals.code_of(exc)) from None
            locks = {r["gel"]: r["locked"] for r in locking_table(net, tx.trace)}
            results.append({"N": N, "Q": Q, **reach_record(tx.links),
                            "locked": [locks[link.name] for link in tx.links],
                            "symbols": int(tx.links[0].sent.size)})

    def render() -> None:
        table = Table(title=Text(f"{text!r} along passive chains (symbol errors at gel 2, "
                                 "3, ...)"), title_justify="left",
                      caption=REACH_LEGEND, caption_justify="left")
        for col in ("N", "Q", "errors per gel", "reach (gels decoded in a row)"):
            table.add_column(col, justify="right" if col != "errors per gel" else "left")
        for r in results:
            cells = " ".join(f"{e}{'' if lk else '*'}{'?' if fl == n else ''}"
                             f"{'=' if ind else ''}" for e, lk, fl, n, ind in zip(
                                 r["errors"], r["locked"], r["flagged"], r["decisions"],
                                 r["indistinct"]))
            table.add_row(str(r["N"]), f"{r['Q']:g}", cells, f"{r['reach']} of {r['N'] - 1}")
        console().print(table)

    emit(json_=json_, data=lambda: {"text": text, "chains": results}, render=render)


def _status(line: str) -> None:
    """One dim status line on stderr where it is a terminal (nothing elsewhere): the
    progress bar covers the simulation, not the decoding after it."""
    status = console(stderr=True)
    if status.is_terminal:
        status.print(line, style="dim")


#: the marks of reach's table
REACH_LEGEND = ("* not locked to the sender; ? every decision flagged; = two levels "
                "indistinguishable there (every decision uncertain). A gel marked ? or = "
                "is not reached, even with 0 errors.")


def reach_record(links: list[Any]) -> dict[str, Any]:
    """Per receiving gel (in the order of ``links``): symbol errors, flagged decisions
    (status not ``"ok"``), decisions, whether its levels are indistinguishable (learned
    periods closer than :data:`hgchan.network.link.JOINT_SEPARATION` in log T: what the
    run's warning says), whether it is reached; and ``reach``, how many gels from the
    sender on are reached in a row.

    A gel is reached when it decodes every symbol right, tells the levels apart and
    vouches for at least one decision. Before, 0 errors sufficed: at N = 3, Q = 0.004 the
    middle gel's nine decisions were right by chance (all "uncertain", two levels' learned
    periods closer than the decoders can tell apart: the run's warning said the message
    does not reach it) and counted as reached, while Q = 0.006 (2 errors) did not, so
    reach was not monotone in Q.
    """
    from hgchan.network.link import JOINT_SEPARATION, joint_separation

    errors = [int(link.symbol_errors) for link in links]
    flagged = [int(sum(s != "ok" for s in link.statuses)) for link in links]
    decisions = [int(link.sent.size) for link in links]
    indistinct = [bool(joint_separation(link.reference_periods) < JOINT_SEPARATION)
                  for link in links]
    reached = [e == 0 and not ind and f < n
               for e, f, n, ind in zip(errors, flagged, decisions, indistinct)]
    n = 0
    for k in sorted(range(len(links)), key=lambda i: links[i].hops):
        if not reached[k]:
            break
        n += 1
    return {"errors": errors, "flagged": flagged, "decisions": decisions,
            "indistinct": indistinct, "reached": reached, "reach": n}


@app.command()
@reported
def sweep(
    out: Annotated[Path, typer.Option("--out", "-o", metavar="FILE.sqlite",
                                      help="Results file (created; a rerun resumes it).")],
    grid: Annotated[Optional[list[str]], typer.Option(
        "--grid", "-g", metavar="KEY=V1,V2",
        help="An axis: N (length of a plain row: one sender, passive gels, one "
             "receiver), Q, gap (the first gap of a row or of the edges; the others "
             "scale with it, every gel kept), dtau, chemical_noise, measurement_noise; "
             "repeatable.")] = None,
    scene: NetSceneOpt = DEFAULT_NETWORK,
    protocol: ProtocolOpt = DEFAULT_PROTOCOL,
    set_: SetOpt = None,
    symbols: Annotated[int, typer.Option("-n", "--symbols",
                                         help="Symbols per grid point.")] = 300,
    batch: Annotated[int, typer.Option("--batch", help="Symbols per message.")] = 30,
    seed: Annotated[int, typer.Option("--seed", help="Seed of the random messages.")] = 0,
    receiver: ReceiverOpt = "zero-crossing",
    at: SweepAtOpt = "all",
    workers: Annotated[int, typer.Option(
        "--workers", "-j", help="Local worker processes (capped by the usable cores).")] = 1,
    scheduler: Annotated[Optional[str], typer.Option(
        "--scheduler", metavar="ADDRESS",
        help="A Dask scheduler (tcp://host:port) computes the points instead.")] = None,
    json_: JsonOpt = False,
) -> None:
    """Symbol error rate per link over a grid of N, Q, gap, dtau and noise, stored in FILE
    (one row per grid point and gel; rerunning the command skips the finished points)."""
    from hgchan.network.scene import load_network
    from hgchan.network.sweep import NetworkSweep, parse_axes, run_sweep, sweep_table
    from hgchan.protocols import load_protocol
    import sys

    scene_over, protocol_over = _sets(set_)
    net = load_network(scene, scene_over)
    pr = load_protocol(protocol, protocol_over)
    names = _targets(at)
    targets = None if names is None else tuple(names)
    axes = parse_axes(grid or [])
    _check_frames(net, axes.get("dtau", [pr.dtau]))
    spec = NetworkSweep(net, pr, axes, symbols=symbols, batch=batch,
                        seed=seed, receiver=receiver, at=targets)
    points = spec.points()
    err = console(stderr=True)

    def progress(point: dict[str, Any], records: dict[str, Any]) -> None:
        worst = max(r["errors"] / max(1, r["symbols"]) for r in records.values())
        err.print(f"point {point}: worst SER {worst:.3g}")

    from hgchan.budget import cap_workers

    workers, capped = cap_workers(workers)
    if capped:
        err.print(f"warning: {capped}")
    counts = run_sweep(spec, out, command=" ".join(sys.argv), on_point=progress,
                       workers=workers, scheduler=scheduler)
    rows = sweep_table(out, spec)

    def render() -> None:
        table = Table(title=Text(f"SER per link, {net.name} / {pr.name} ({counts['computed']} "
                                 f"of {len(points)} points computed, {counts['skipped']} "
                                 f"resumed) -> {out}"), title_justify="left")
        keys = list(spec.grid)
        for col in (*keys, "gel", "symbols", "errors", "SER", "95 % interval"):
            table.add_column(col, justify="left" if col == "gel" else "right")
        for r in rows:
            table.add_row(*(f"{r[k]:g}" for k in keys), str(r["gel"]), str(r["symbols"]),
                          str(r["errors"]), f"{r['ser']:.3g}",
                          f"[{r['ser_low']:.2g}, {r['ser_high']:.2g}]")
        console().print(table)

    emit(json_=json_, data=lambda: {"file": str(out), **counts, "rows": rows}, render=render)
