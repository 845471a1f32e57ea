r"""Text through a network of gels: per receiving gel, relays, several senders.

:func:`send_network` encodes each sender's text with the protocol, plays it on the sender's
actuator, simulates the whole network once (:class:`~hgchan.channel.network.NetworkChannel`),
and decodes at every receiving gel with the registered receiver and decoder, exactly as the
two-gel link does (:func:`hgchan.link.send_symbols`). Each receiving gel listens to its
*source*: the held gel (sender or relay) nearest to it in the graph.

**Relays (decode and forward).** A relay gel is held in its own actuator. It watches its
``upstream`` gel, decodes each window as a receiver there would, and plays the decoded
symbol one slot later at its own strain levels (the known preamble it plays as it is).
Its decision for slot k depends only on the trajectory up to the end of slot k, which
depends only on its own strains up to slot k; so iterating "simulate, let the relays
decode, re-schedule them" from any start fixes one more slot per pass, and the causal
decode-and-forward run is the fixed point (reached when no relay changes a decision; at
most ``slots + 1`` passes, typically 2-3). A relay's errors and its one-slot latency reach
the receivers behind it: their text is compared with the *sender's*.

**Imperfect senders and preamble sync.** Each held gel plays on its own clock
(:func:`hgchan.link.sender_schedule`): its ``start_offset``, ``clock_error``,
``clock_drift`` and ``strain_jitter``, from its ``[[gels]]`` table (a sender's default to
the scene's fields, a relay's to 0).
With ``sync = "preamble"`` (the default when a held gel starts late or runs on a wrong
clock) every receiving gel finds the frame start and slot of its source from the
preamble's crossings in what it measures (:func:`hgchan.receiver.sync.locate_frame`), and
so does every relay at its upstream gel. A relay then plays one located slot after the
located frame start (plus its own ``start_offset``, and the wait that keeps it causal when
the frame it hears runs slower than its nominal slot), each slot on its own clock. The
preamble sent is the protocol's, or a de Bruijn sequence where that is too short to
synchronise (:func:`sync_protocol`). ``sync = "known"`` decodes the nominal windows, as
the two-gel link's ``--sync known`` does: an offset or a clock error then fools it.

**Several senders.** ``access = "joint"``: all senders play at once; a receiver learns the
period of every combination of their levels from a joint preamble (the product of the
level sets) and decides the combination by nearest log-period: a multiple-access channel,
decodable where the level sets make the combined periods distinct. ``access = "tdma"``:
the senders take turns slot by slot (the others hold their first level), each with its own
preamble: the receiver decodes each sender's slots with a calibration of its own.
"""

from __future__ import annotations

import itertools
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

from hgchan.decoder.base import LEVEL_SEPARATION
from hgchan.errors import InputError
from hgchan.transmitter import StrainSchedule

if TYPE_CHECKING:
    from hgchan.channel import ChannelTrace
    from hgchan.network.scene import NetworkScene
    from hgchan.protocols import Protocol

ACCESS = ("joint", "tdma")
MAX_RELAY_PASSES = 12
#: ``sync``: the nominal windows, or the frame each gel finds from the preamble; ``None``
#: chooses ``"preamble"`` when a held gel has a start offset or a clock error
SYNCS = ("known", "preamble")
#: a relay whose start moved by less than this fraction of a slot between two passes has
#: settled: the windows behind it move by less than 1 % of a slot. The located frame
#: itself moves by more than the search's final step (1/2000 of a slot) from pass to
#: pass, as the relay's own playing pulls on the gel it listens to, and its wait
#: (:func:`_frame_wait`) multiplies the located slot's changes by the frame's length: in
#: relay-row with every clock 2 % slow, two starts 0.7 % of a slot apart took turns
START_TOL = 1e-2
#: under joint access, two combinations whose learned periods are closer than this in
#: log T are reported as indistinguishable (the decoders' rule for two levels,
#: :data:`hgchan.decoder.base.LEVEL_SEPARATION`): a receiver's period jitter at Q = 40 is
#: below 1e-3 of log T, and two-senders' closest pair is 0.17 apart
JOINT_SEPARATION = LEVEL_SEPARATION
#: the weakest coupling on a relay's path back to its upstream gel above which a run warns
#: that the relay's re-play may pull that gel's period (:func:`relay_backflow`). Measured
#: on relay-row (PRR, paper-ternary, 2026-12-24) with its strong pairs at Q = 2, 10 and 40
#: and both weak links at q: every gel decoded PRR up to q = 0.01 and failed from 0.015
#: on ('ZSS' or 'ZSR' at f0 at each pair coupling; 'ZZZ' at 0.03): the threshold follows
#: q itself, not its ratio to the pairs' coupling
RELAY_BACK_COUPLING = 0.01


@dataclass
class GelLink:
    """What one receiving gel (or a relay) decoded.

    Attributes:
        gel, name, role: the gel.
        source: the held gel it listens to (index); sender: the sender whose text it
            decodes (index).
        hops: graph distance from the sender.
        periods: the receiver's period per window; decoded: symbols per message window.
        sent: the sender's message symbols; errors: decoded != sent.
        statuses: the receiver's status per message window.
    """

    gel: int
    name: str
    role: str
    source: int
    sender: int
    hops: int
    periods: np.ndarray
    decoded: np.ndarray
    sent: np.ndarray
    statuses: list[str]
    strain: np.ndarray
    reference_periods: np.ndarray
    text: str = ""
    decoded_text: str = ""
    frame: Any = None
    """The frame located from the preamble (:class:`hgchan.receiver.sync.Frame`), or None
    (``sync = "known"``)."""
    sync_error: str = ""
    source_frame: tuple[float, float] | None = None
    """``(t0, slot)`` the source actually played (its first preamble slot's start and
    its mean slot): the truth to compare ``frame`` with; the gel does not use it."""
    confidence: np.ndarray | None = None
    """Each decision's confidence in [0, 1] (0 for an erasure); a window below the
    protocol's ``uncertain_below`` has the status ``"uncertain"``."""

    @property
    def symbol_errors(self) -> int:
        return int(np.sum(self.decoded != self.sent))

    @property
    def ser(self) -> float:
        return self.symbol_errors / max(1, self.sent.size)

    @property
    def ok(self) -> bool:
        return self.symbol_errors == 0 and self.decoded_text == self.text

    def to_dict(self) -> dict[str, Any]:
        return {"gel": self.name, "role": self.role, "hops": self.hops,
                "sender": int(self.sender), "source": int(self.source),
                "text": self.text, "decoded_text": self.decoded_text, "ok": self.ok,
                "symbol_errors": self.symbol_errors, "symbols": int(self.sent.size),
                "ser": self.ser,
                "periods": [float(x) if np.isfinite(x) else None for x in self.periods],
                "decoded_symbols": [int(s) for s in self.decoded],
                "reference_periods": [float(x) if np.isfinite(x) else None
                                      for x in self.reference_periods],
                "statuses": list(self.statuses),
                "confidence": (None if self.confidence is None else
                               [round(float(c), 6) for c in self.confidence]),
                "sync": frame_record(self.frame, self.sync_error, self.source_frame)}


def frame_record(frame: Any, error: str = "", truth: tuple[float, float] | None = None
                 ) -> dict[str, Any] | None:
    """The ``--json`` record of a located frame (None without preamble sync)."""
    if frame is None:
        return None
    out = {**frame.record(), "failed": error or None}
    if truth is not None:
        out.update(source_t0=truth[0], source_slot=truth[1])
    return out


@dataclass
class NetworkTransmission:
    """One network run: the schedules played, the trace, and every gel's decoding."""

    scene: NetworkScene
    protocol: Protocol
    texts: list[str]
    access: str
    schedules: dict[int, StrainSchedule]
    trace: ChannelTrace
    links: list[GelLink]
    relay_passes: int = 0
    relay_settled: bool = True
    timings: dict[str, float] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)
    receiver: str = "zero-crossing"
    decoder: str = "calibrated"
    sync: str = "known"
    nominal: dict[int, StrainSchedule] = field(default_factory=dict)
    """Each held gel's schedule on the ideal clock (``schedules``: what it played)."""
    relay_frames: dict[int, dict[str, Any]] = field(default_factory=dict)
    """Per relay (preamble sync): the frame it located at its upstream gel and when it
    started playing."""
    causal: bool = True
    """False where a relay played a symbol before it had decoded it (its clock ran faster
    than its wait allows for; the warnings say which): such a run is not physical, and
    nothing it decoded is ok."""

    def judged(self) -> list[GelLink]:
        """The links the verdict judges: the receivers' among those decoded, or, where
        ``at`` decoded no receiver, every decoded gel (a run that judged none would be
        "ok" by an empty ``all``: ``--at h1`` on passive-row was, with 6 of 9 wrong)."""
        receivers = [link for link in self.links if link.role == "receiver"]
        return receivers or list(self.links)

    @property
    def ok(self) -> bool:
        """Every judged link decoded its text, the relays settled (an unsettled run's
        schedules are not self-consistent: what it reports was never one simulation of
        the network) and no relay played before it had decided."""
        judged = self.judged()
        return (self.causal and self.relay_settled and bool(judged)
                and all(link.ok for link in judged))

    @property
    def slot(self) -> float:
        return self.protocol.dtau + self.protocol.guard

    def sum_rate(self) -> dict[str, float]:
        """Raw and error-free bits per tau over all senders, and one sender's raw rate: per
        message slot, so they leave out the preamble, the start offsets and the relays'
        latency. ``frame_bits_per_tau`` counts them: the message bits of every sender
        over the whole run, from t = 0 to the last held gel's last slot."""
        bits = self.protocol.bits_per_symbol
        per_slot = len(self.texts) if self.access == "joint" else 1
        raw = per_slot * bits / self.slot
        worst = max((link.ser for link in self.links if link.role == "receiver"),
                    default=0.0)
        sent = {link.sender: link.sent.size for link in self.links}
        end = max(float(s.switch_times[-1]) for s in self.schedules.values())
        return {"raw_bits_per_tau": raw, "single_sender_bits_per_tau": bits / self.slot,
                "worst_ser": worst, "good_bits_per_tau": raw * (1.0 - worst),
                "frame_bits_per_tau": bits * sum(sent.values()) / end}

    def preambles(self) -> dict[str, list[int]]:
        """The preamble each sender played (the protocol's, or the de Bruijn one of
        :func:`sync_protocol`; under joint access the combinations' column)."""
        out = {}
        for s in self.scene.senders:
            sched = self.nominal.get(s, self.schedules[s])
            n = sched.preamble or len(self.protocol.preamble_symbols)
            sym = sched.symbols[:n] if sched.preamble else self.protocol.preamble_symbols
            out[self.scene.names[s]] = [int(x) for x in sym]
        return out

    def verdict(self) -> str:
        """One line: the network's verdict (every receiver ok or not) and the run."""
        judged = self.judged()
        kind = ("receivers" if any(link.role == "receiver" for link in judged)
                else "decoded gels")
        bad = sum(not link.ok for link in judged)
        unsettled = "" if self.relay_settled else "; the relays did not settle"
        return (f"{'ok' if self.ok else 'not ok'}: {len(judged) - bad} of "
                f"{len(judged)} {kind} decoded their text{unsettled} (scene {self.scene.name}, "
                f"{self.access} access, {self.sync} sync, {self.receiver} receiver, "
                f"{self.decoder} decoder)")

    def _link_lines(self) -> list[tuple[str, str, str, str, str]]:
        return [(link.name, self.scene.names[link.sender],
                 f"{link.text!r} -> {link.decoded_text!r}",
                 f"{link.symbol_errors} of {link.sent.size}", "ok" if link.ok else "not ok")
                for link in self.links]

    def __repr__(self) -> str:
        """One line per decoded gel (gel, sender, decoded text, symbol errors, ok), then
        the verdict; not the dataclass's dump of every array (21.7k characters)."""
        rows = [f"  {gel} from {sender}: {texts}: {errors} symbol errors ({ok})"
                for gel, sender, texts, errors, ok in self._link_lines()]
        return "\n".join([f"<NetworkTransmission {self.verdict()}", *rows]) + ">"

    def _repr_html_(self) -> str:
        """A notebook's view: the verdict, then a table per decoded gel, one row per
        message window (as :meth:`hgchan.link.Transmission._repr_html_`)."""
        import html

        def row(cells: Sequence[Any], style: str = "", tag: str = "td") -> str:
            return (f"<tr{style}>" + "".join(f"<{tag}>{html.escape(str(c))}</{tag}>"
                                              for c in cells) + "</tr>")

        colour = "#070" if self.ok else "#b00"
        parts = [f'<p style="color:{colour}"><b>{html.escape(self.verdict())}</b></p>']
        head = row(("window", "sent", "decoded", "period", "status"), tag="th")
        for link, (gel, sender, texts, errors, ok) in zip(self.links, self._link_lines()):
            rows = [row((k, int(s), int(d), "-" if not np.isfinite(p) else f"{p:.4g}", st),
                        ' style="color:#b00"' if s != d else "")
                    for k, (s, d, p, st) in enumerate(zip(  # the message's windows
                        link.sent, link.decoded, link.periods[-link.sent.size:],
                        link.statuses or [""] * link.sent.size))]
            shade = "#070" if link.ok else "#b00"
            parts.append(f'<p style="color:{shade}">{html.escape(gel)} ({link.role}, '
                         f"from {html.escape(sender)}): {html.escape(texts)}, {errors} "
                         f"symbol errors ({ok})</p><table>{head}{''.join(rows)}</table>")
        return "".join(parts)

    def to_dict(self) -> dict[str, Any]:
        from hgchan.network.diagnostics import locking_table

        return {"scene": self.scene.name, "protocol": self.protocol.name,
                "texts": self.texts, "access": self.access, "ok": self.ok,
                "causal": self.causal,
                "receiver": self.receiver, "decoder": self.decoder,
                "kernel": self.trace.stats.get("kernel"),
                "links": [link.to_dict() for link in self.links],
                "relay_passes": self.relay_passes, "relay_settled": self.relay_settled,
                "sync": self.sync, "preamble": self.preambles(),
                "relays": [{"gel": self.scene.names[r], **rec}
                           for r, rec in self.relay_frames.items()],
                "rate": self.sum_rate(),
                "locking": locking_table(self.scene, self.trace),
                "solver": {k: v for k, v in self.trace.stats.items()},
                "wall_time": self.timings, "warnings": self.warnings}


# ------------------------------------------------------------------ schedules
def _slots(protocol: Protocol) -> float:
    return protocol.dtau + protocol.guard


def sender_schedules(net: NetworkScene, protocol: Protocol, messages: Sequence[np.ndarray],
                     access: str, preamble: list[int], min_preamble: int = 0
                     ) -> tuple[dict[int, StrainSchedule], dict[int, np.ndarray]]:
    """Each sender's schedule and the slots that carry its symbols, in window indices of
    its own schedule (``owned[s]``: indices of the windows that are sender s's symbols,
    preamble first). The joint preamble holds every combination once (what decoding
    needs). Preamble sync (``min_preamble`` > 0) needs more: the frame search fits one
    rate per combination, so a combination played once fits at any shift. Each must then
    recur with other neighbours, so that no shift relabels the sequence consistently:

    - fewer combinations than ``min_preamble``: the shortest de Bruijn sequence over them
      of at least ``min_preamble`` slots (17 for two binary senders: every ordered pair of
      combinations once);
    - otherwise every combination forward and then backward, c_0 .. c_{n-1}, c_{n-1} ..
      c_0 (2n slots; 18 for two ternary senders, where a de Bruijn sequence takes 82):
      c_m sits at slots m and 2n - 1 - m, and a shift by k would need c_{m+k} = c_{m-k}.
    """
    senders = net.senders
    slot = _slots(protocol)
    if len(senders) == 1 or access == "joint":
        n_pre = len(preamble) if len(senders) == 1 else 0
        if len(senders) == 1:
            pre = {senders[0]: list(preamble)}
        else:  # joint preamble: every combination of the senders' symbols once
            combos = list(itertools.product(range(protocol.radix), repeat=len(senders)))
            if 0 < min_preamble and len(combos) < min_preamble:  # de Bruijn over them
                from hgchan.decoder.template import de_bruijn

                order = 2
                while len(de_bruijn(len(combos), order)) < min_preamble:
                    order += 1
                combos = [combos[i] for i in de_bruijn(len(combos), order)]
            elif min_preamble > 0:  # forward, then backward
                combos = combos + combos[::-1]
            pre = {s: [c[k] for c in combos] for k, s in enumerate(senders)}
            n_pre = len(combos)
        length = max(m.size for m in messages)
        out, owned = {}, {}
        for k, s in enumerate(senders):
            msg = np.r_[messages[k], np.zeros(length - messages[k].size, dtype=int)]
            levels = _levels(net, s, protocol)
            out[s] = _schedule(pre[s] + list(msg), levels, protocol, n_pre)
            owned[s] = np.arange(n_pre + length)
        return out, owned
    # tdma: sender k owns slots k, k + S, ...; its preamble first, then its message
    S = len(senders)
    streams = [list(preamble) + list(m) for m in messages]
    length = max(len(st) for st in streams)
    total = S * length
    out, owned = {}, {}
    for k, s in enumerate(senders):
        symbols = np.zeros(total, dtype=int)
        mine = np.arange(k, total, S)[:len(streams[k])]
        symbols[mine] = streams[k]
        levels = _levels(net, s, protocol)
        out[s] = _schedule(list(symbols), levels, protocol, 0)
        owned[s] = mine
    return out, owned


def _levels(net: NetworkScene, gel: int, protocol: Protocol) -> np.ndarray:
    own = net.gels[gel].levels
    levels = np.asarray(protocol.levels if own is None else own, dtype=float)
    if levels.size != protocol.radix:
        raise InputError(f"gels[{gel}].levels", [float(x) for x in levels],
                         f"protocol {protocol.name!r} has {protocol.radix} symbols, one level "
                         f"each: choose a protocol of radix {levels.size} (--protocol)")
    return levels


def _schedule(symbols: list[int], levels: np.ndarray, protocol: Protocol,
              n_pre: int) -> StrainSchedule:
    from hgchan.transmitter import transmit

    sym = np.asarray(symbols, dtype=int)
    return transmit(sym[n_pre:], levels, protocol.dtau, guard=protocol.guard,
                    preamble=sym[:n_pre])


def delayed(symbols: np.ndarray, lead: int, n_pre: int, levels: np.ndarray,
            protocol: Protocol) -> StrainSchedule:
    """A relay's schedule: ``lead`` idle slots at its first level, then ``symbols`` (the
    known preamble of ``n_pre`` symbols and its decisions; an erasure is sent as symbol 0),
    so that each symbol is played ``lead`` slots after the sender played it."""
    sym = np.r_[np.zeros(lead, dtype=int), np.where(symbols < 0, 0, symbols)].astype(int)
    return _schedule(list(sym), levels, protocol, lead + n_pre)


# ------------------------------------------------------------------ decoding
def _nearest_source(net: NetworkScene, gel: int, candidates: list[int]) -> int:
    """The held gel ``gel`` hears: the nearest in hops; of several as near, the one whose
    weakest link on the best shortest path is strongest (:func:`_path_widths`), then the
    first in scene order. By hops alone a review's ``relay-row`` with the relay h1 listed
    before the sender gave f0 (one hop from tx at Q 40, one from h1 at Q 0.003) h1 as its
    source: 'JA ' for 'PRR'."""
    hops = net.hops(gel)
    width = _path_widths(net, gel)
    return min(candidates, key=lambda s: (hops.get(s, 10**9), -width.get(s, 0.0), s))


def _path_widths(net: NetworkScene, gel: int) -> dict[Any, float]:
    """Per node, the largest over the shortest paths from ``gel`` of the path's weakest
    coupling (the graph's edge weights: Q, or a pool's G).

    >>> from hgchan.network import load_network
    >>> w = _path_widths(load_network("relay-row"), 0)       # tx =40= f0 -0.003- h1 ...
    >>> [w[k] for k in range(4)]
    [inf, 40.0, 0.003, 0.003]
    """
    import networkx as nx

    g = net.graph()
    dist = nx.single_source_shortest_path_length(g, gel)
    width: dict[Any, float] = {gel: float("inf")}
    for v in sorted(dist, key=dist.get):
        if v == gel:
            continue
        width[v] = max(min(width[u], g[u][v]["weight"]) for u in g.neighbors(v)
                       if dist.get(u) == dist[v] - 1)
    return width


def played_schedule(net: NetworkScene, gel: int, schedule: StrainSchedule,
                    start: float | None = None) -> StrainSchedule:
    """What held gel ``gel`` plays of its nominal ``schedule``: its own start, clock and
    strain jitter (:func:`hgchan.link.sender_schedule`; the jitter seeded by the scene's
    seed plus the gel's index). ``start`` replaces its start offset (a relay's start,
    from the frame it located). Unchanged for a gel with no imperfection."""
    from hgchan.link import sender_schedule

    timing = net.timing(gel)
    if start is not None:
        timing["start_offset"] = float(start)
    return sender_schedule(schedule, **timing, seed=net.physics.seed + gel)


def played_frame(played: StrainSchedule, n_slots: int) -> tuple[float, float]:
    """``(t0, slot)`` of the last ``n_slots`` slots of a played schedule: when its
    preamble began and its mean slot (what a located frame is compared with)."""
    t0 = float(played.switch_times[played.n_slots - n_slots])
    return t0, (float(played.switch_times[-1]) - t0) / n_slots


def sync_protocol(protocol: Protocol) -> Protocol:
    """The protocol with a preamble that can synchronise: its own if it is long enough
    (:func:`hgchan.receiver.sync.check_sync_preamble`), else the shortest de Bruijn
    sequence over its symbols (every pair, or every triple for two symbols) of at least
    :data:`~hgchan.receiver.sync.MIN_PREAMBLE` symbols: 10 for paper-ternary's 0, 1, 2."""
    from hgchan.decoder.template import de_bruijn
    from hgchan.receiver.sync import MIN_PREAMBLE, check_sync_preamble

    try:
        check_sync_preamble(protocol.preamble_symbols, protocol.radix)
        return protocol
    except InputError:
        pass
    order = 2
    while len(de_bruijn(protocol.radix, order)) < MIN_PREAMBLE:
        order += 1
    return protocol.model_copy(update={"preamble": de_bruijn(protocol.radix, order)})


@dataclass
class GelReception:
    """What one gel measured of one source's frame: the window periods and the decoded
    symbols; with preamble sync, the frame it located (or why none: then every symbol is
    an erasure)."""

    periods: Any
    decoded: Any
    frame: Any = None
    sync_error: str = ""


def receive_gel(trace: ChannelTrace, gel: int, schedule: StrainSchedule,
                net: NetworkScene, protocol: Protocol, receiver: str, decoder: str,
                seed: int, settle_periods: int = 1, lead: int = 0, sync: str = "known"
                ) -> GelReception:
    """Decode one gel's observed width. ``sync = "known"``: the windows of the source's
    nominal ``schedule`` less the ``lead`` idle slots of a relay's. ``"preamble"``: the
    windows of the frame located from the preamble's crossings (``schedule`` gives only
    the preamble and the number of slots; the two-gel link's
    ``hgchan.link.synchronised_windows``, the search of :mod:`hgchan.receiver.sync`)."""
    from hgchan.decoder import ERASURE, DecodedSymbols
    from hgchan.receiver import make_receiver
    from hgchan.receiver.sensor import Sensor

    observed = Sensor.of_scene(net.physics, seed).observe(trace.t, trace.width[:, gel])
    rx = make_receiver(receiver, settle_periods=settle_periods)
    windows = schedule.windows()[lead:]
    frame, failed = None, ""
    if sync == "preamble":
        from hgchan.link import synchronised_windows
        from hgchan.receiver.sync import SyncError

        try:
            windows, frame = synchronised_windows(
                observed, schedule, [int(b) for b in schedule.symbols[:schedule.preamble]],
                protocol)
        except SyncError as err:  # no frame: every symbol erased, and it says so
            frame, failed = err.frame, str(err)
    periods = rx.receive(*observed, windows)
    d = network_decoder(decoder, net, protocol, gel)
    dec = d.decode(periods, schedule.preamble - lead)
    from hgchan.link import erased, judged

    if failed:
        dec = erased(dec)
    periods, dec = judged(d, periods, dec, protocol, schedule.preamble - lead)
    return GelReception(periods, dec, frame, failed)


def decode_gel(trace: ChannelTrace, gel: int, schedule: StrainSchedule, net: NetworkScene,
               protocol: Protocol, receiver: str, decoder: str, seed: int,
               settle_periods: int = 1, lead: int = 0) -> tuple:
    """``(WindowPeriods, DecodedSymbols)`` of one gel's observed width against the windows
    of its source's ``schedule``, less the ``lead`` idle slots of a relay's (the known
    windows: :func:`receive_gel`)."""
    got = receive_gel(trace, gel, schedule, net, protocol, receiver, decoder, seed,
                      settle_periods, lead)
    return got.periods, got.decoded


def network_decoder(name: str, net: NetworkScene, protocol: Protocol, gel: int) -> Any:
    """A registered decoder for one gel of a network. ``formula`` and ``formula-volume``
    invert the N-gel strong-coupling period (:func:`hgchan.network.formula.network_period`,
    the volume-weighted rate over every gel, the first sender's strain varied); the
    decoders that learn from the preamble work on any gel as they are."""
    from hgchan.decoder import make_decoder

    dec = make_decoder(name, net.physics, protocol)
    if name in ("formula", "formula-volume"):
        from hgchan.network.formula import network_period

        sender = net.senders[0]
        dec.period_of_strain = lambda E: network_period(net, {sender: E})
    elif name == "formula-storage":
        raise InputError("decoder", name, "the network model has no gap storage; use "
                         "formula or calibrated")
    return dec


def send_network(texts: str | Sequence[str], net: NetworkScene, protocol: Protocol, *,
                 receiver: str = "zero-crossing", decoder: str = "calibrated",
                 access: str = "joint", at: Sequence[str] | None = None,
                 settle_periods: int = 1, progress: Any = None, sync: str | None = None,
                 **channel_options: Any) -> NetworkTransmission:
    """Send one text per sender through ``net`` and decode it at every receiving gel.

    Args:
        texts: one text per sender, in scene order (a single text with several senders
            is sent by each of them).
        net: the network scene; protocol: codec, levels, timing.
        receiver, decoder: registered names, as for the two-gel link.
        access: ``"joint"`` or ``"tdma"`` with several senders (module docstring).
        at: names of the gels to decode (default: every receiver; ``["all"]``: every free
            gel, passive ones included, to see how far a message carries).
        sync: ``"known"`` (the nominal windows) or ``"preamble"`` (each receiving gel and
            relay finds the frame from the preamble); default ``"preamble"`` when a held
            gel has a start offset or a clock error, else ``"known"``.
        channel_options: passed to the network channel (``rtol``, ``kernel``, ...).

    >>> from hgchan.network import load_network
    >>> from hgchan.protocols import load_protocol
    >>> tx = send_network("PRR", load_network("chain-3"), load_protocol("paper-ternary"))
    >>> [(link.name, link.decoded_text) for link in tx.links]
    [('rx', 'PRR')]
    """
    senders = net.senders
    if isinstance(texts, str):
        texts = [texts] * len(senders)
    from hgchan.link import carried_texts

    texts, notes = carried_texts(protocol, list(texts))  # the codec's, as hgchan.link.send
    if len(texts) != len(senders):
        raise InputError("text", texts, f"one text per sender: this network has "
                         f"{len(senders)} ({', '.join(net.names[s] for s in senders)})")
    messages = [protocol.encode(t) for t in texts]
    tx = send_network_symbols(messages, net, protocol, receiver=receiver, decoder=decoder,
                              access=access, at=at, settle_periods=settle_periods,
                              progress=progress, texts=texts, sync=sync, **channel_options)
    tx.warnings[:0] = notes
    return tx


def choose_sync(net: NetworkScene, sync: str | None) -> str:
    """``sync`` checked, or its default (:func:`send_network`)."""
    if sync is None:
        return "preamble" if net.clocks_imperfect else "known"
    if sync not in SYNCS:
        raise InputError("sync", sync, f"must be one of {', '.join(SYNCS)}")
    return sync


def check_relays(net: NetworkScene) -> dict[int, int]:
    """Each relay's source (:func:`_relay_source`), or :class:`InputError` where relays
    cannot work: with several senders (a relay decodes and re-plays one sender's frame; what
    it hears under several senders is their combination, which its one strain cannot
    re-play), where the sources form a loop (two relays that hear each other's frames
    never reach a sender's), where a relay's upstream gel is held (its width follows its
    actuator, as ``--at`` says of a held gel: a relay of a weak-link chain listening to
    the sender itself decoded 5 of 9 symbols wrong where the free gel beside the sender
    decoded all), and where the upstream gel lies behind the relay: every path from the
    sender to it passes through the relay, so it hears the sender only through the relay's
    own re-play. Such a relay decodes itself, never the message (a chain tx =40= f0 -0.003-
    h1 =40= f1 =40= rx with h1 listening to f1: 'ZZZ' for 'PRR', 6 of 9 wrong at f1 and rx;
    listening to f0, no error). A gel further from the sender by hops that also hears it by
    another path is no such case, and is kept; but a gel that hears the relay itself best
    (:func:`_nearest_source` over every held gel) is refused too: a review's 1e-9 edge from
    the sender to f1 got past the graph test and gave 'ZZZ'. So is a tie
    (:func:`_hears_relay_as_well`): a relay in a pool listening to another receiver."""
    if not net.relays:
        return {}
    if len(net.senders) > 1:
        k = net.relays[0]
        raise InputError(f"gels[{k}].role", "relay",
                         f"relay {net.names[k]!r} with {len(net.senders)} senders: a relay "
                         "decodes and re-plays one sender's frame, and with several it "
                         "hears their combination (relays with several senders are not "
                         "built; use one sender, or no relay)")
    sources = {r: _relay_source(net, r) for r in net.relays}
    for r in net.relays:
        chain = [r]
        s = sources[r]
        while s in sources:
            if s in chain:
                names = " -> ".join(net.names[g] for g in chain[chain.index(s):] + [s])
                raise InputError(f"gels[{r}].upstream", net.gels[r].upstream,
                                 f"the relays' sources form a loop ({names}): each relay "
                                 "re-plays the frame of the held gel nearest its upstream "
                                 "gel, and this chain never reaches a sender")
            chain.append(s)
            s = sources[s]
    for r in net.relays:
        up = net.index(net.gels[r].upstream)
        if net.gels[up].held:
            raise InputError(f"gels[{r}].upstream", net.names[up],
                             f"gel {net.names[up]!r} is held ({net.gels[up].role}): its "
                             f"width follows its actuator, so relay {net.names[r]!r} cannot "
                             "decode it; name a free gel between the sender and the relay")
        _check_behind(net, r, up)
        if _hears_relay_as_well(net, up, r):
            raise InputError(f"gels[{r}].upstream", net.names[up],
                             f"gel {net.names[up]!r} hears relay {net.names[r]!r} itself "
                             "as well as any other held gel or better (none is nearer, or "
                             "as near by a stronger path), so the relay would decode its "
                             "own re-play; name a gel between the sender and the relay")
    return sources


def _hears_relay_as_well(net: NetworkScene, up: int, r: int) -> bool:
    """Whether gel ``up`` hears relay ``r`` at least as well as every other held gel, by
    :func:`_nearest_source`'s order (hops, then the path's weakest link) without its
    tie-break by listing order. A tie counts: in a pool whose gels share one G, a relay
    listening to another receiver is as near to it as the sender (two hops through the
    water, the same links), and it decoded its own re-play there ('ZZZ' at both
    receivers for 'PRR', measured before this refusal)."""
    hops = net.hops(up)
    width = _path_widths(net, up)

    def key(s: int) -> tuple[int, float]:
        return hops.get(s, 10**9), -width.get(s, 0.0)

    others = [s for s in net.senders + net.relays if s != r]
    return not others or key(r) <= min(key(s) for s in others)


def relay_backflow(net: NetworkScene) -> list[str]:
    """A warning for each relay whose path back to its upstream gel is strongly coupled:
    its weakest link (the best shortest path's, :func:`_path_widths`) above
    :data:`RELAY_BACK_COUPLING`. A relay re-plays one slot late, and through such a path
    it pulls the period of the gel it decodes, like a second sender (relay-row's weak
    links at 0.03: f0 'ZZZ'; star-1-4 with a receiver as a relay listening to another,
    every link Q = 40: 'ZVV' at every receiver).

    >>> from hgchan.network import load_network
    >>> relay_backflow(load_network("relay-row"))
    []
    >>> edges = [{"a": "tx", "b": "f0", "Q": 40.0}, {"a": "f0", "b": "h1", "Q": 0.03},
    ...          {"a": "h1", "b": "f1", "Q": 40.0}, {"a": "f1", "b": "h2", "Q": 0.003},
    ...          {"a": "h2", "b": "rx", "Q": 40.0}]
    >>> print(relay_backflow(load_network("relay-row", {"edges": edges}))[0][:60])
    relay h1 couples back to its upstream gel f0 at Q = 0.03 (th
    """
    out = []
    for r in net.relays:
        up = net.index(net.gels[r].upstream)
        back = _path_widths(net, up).get(r, 0.0)
        if back > RELAY_BACK_COUPLING:
            out.append(f"relay {net.names[r]} couples back to its upstream gel "
                       f"{net.names[up]} at Q = {back:.3g} (the weakest link between them): "
                       "its re-play, one slot late, may pull the period that gel and the "
                       "gels it drives decode. Relays were measured to work across links "
                       f"up to Q = {RELAY_BACK_COUPLING:g} and to fail from 0.015 "
                       "(docs/networks.md §4)")
    return out


def _check_behind(net: NetworkScene, r: int, up: int) -> None:
    """Refuse relay ``r`` if its free upstream gel ``up`` lies behind it
    (:func:`check_relays`): with the relay taken out of the graph, no sender reaches it."""
    import networkx as nx

    behind = net.graph()
    behind.remove_node(r)
    if not any(nx.has_path(behind, up, s) for s in net.senders):
        raise InputError(f"gels[{r}].upstream", net.names[up],
                         f"gel {net.names[up]!r} lies behind relay {net.names[r]!r}: every "
                         "path from the sender to it passes through the relay, so it hears "
                         "only the relay's own re-play, and the relay would decode itself, "
                         "never the message; name a gel on the sender's side")


def _check_reach(net: NetworkScene, protocol: Protocol, n_slots: int, sync: str,
                 sources: dict[int, int], order: list[int]) -> None:
    """Every held gel's preamble must start within the stated bound of
    :data:`~hgchan.receiver.sync.MAX_OFFSET_SLOTS` slots, whatever the sync: under preamble
    sync it is what the frame search covers; under ``known`` sync the same bound keeps a
    start offset (which only fools the nominal windows there) from stretching the run
    without limit. Under preamble sync every held gel's clock must also lie within the
    slot search (:func:`hgchan.link.check_sync_clock`). A relay starts (preamble sync)
    at its source's start plus one slot of its source's clock, the wait for a slow frame
    (:func:`_frame_wait` of the source's clock, its error and drift, over the frame's
    ``n_slots``) and its own
    offset; (known sync) at its own offset plus its idle slots on its own clock. The
    refusal names the largest start offset on the way (the sender's, or a relay's own)
    with its value and states the latency added."""
    from hgchan.link import check_sync_clock
    from hgchan.receiver.sync import MAX_OFFSET_SLOTS

    slot = _slots(protocol)
    bound = MAX_OFFSET_SLOTS * slot
    if sync == "preamble":
        for g in net.with_role("sender", "relay"):
            clock = net.timing(g)
            check_sync_clock(clock["clock_error"], clock["clock_drift"],
                             field=net.timing_field(g, "clock_error"),
                             drift_field=net.timing_field(g, "clock_drift"))
    offset = {g: net.timing(g)["start_offset"] for g in net.with_role("sender", "relay")}
    start = {s: offset[s] for s in net.senders}
    latency = {s: 0.0 for s in net.senders}  # slots and waits, no offsets
    path = {s: [s] for s in net.senders}  # the held gels whose offsets add up
    lead = {s: 0 for s in net.senders}
    for r in order:  # the relays in decoding order (_relay_order), with their sources
        src = sources[r]
        lead[r] = lead[src] + 1
        if sync == "preamble":
            heard = _played_frame_model(net.timing(src), slot, n_slots)
            latency[r] = latency[src] + float(heard.boundary(1)) \
                + _frame_wait(heard, n_slots, slot)
            path[r] = path[src] + [r]
        else:
            latency[r] = lead[r] * slot * (1 + net.timing(r)["clock_error"])
            path[r] = [r]
        start[r] = sum(offset[g] for g in path[r]) + latency[r]
    for g, t in start.items():
        if t > bound:
            worst = max(path[g], key=lambda h: (offset[h], h == path[g][0]))
            field = net.timing_field(worst, "start_offset")
            added = [f"{latency[g]:.4g} tau of relay latency (one located slot per relay"
                     + (", and the wait for a slow frame)" if sync == "preamble" else ")")
                     ] if latency[g] else []
            others = sum(offset[h] for h in path[g]) - offset[worst]
            added += [f"{others:.4g} tau of other start offsets"] if others else []
            whose = (f"{net.gels[worst].role} {net.names[worst]}'s start offset"
                     + "".join(f" plus {x}" for x in added))
            target = ("its" if g == worst else
                      f"{net.gels[g].role} {net.names[g]}'s")
            why = ("beyond what the preamble search covers" if sync == "preamble" else
                   "beyond the bound on start offsets (the preamble search's reach; with "
                   "sync = 'known' an offset only fools the nominal windows and lengthens "
                   "the run)")
            raise InputError(field, offset[worst],
                             f"{whose} puts {target} preamble at {t:.4g} tau, {why} "
                             f"({MAX_OFFSET_SLOTS:g} slots = {bound:g} tau): at most "
                             f"{max(0.0, offset[worst] - (t - bound)):.4g} tau here")


def _relay_source(net: NetworkScene, r: int) -> int:
    """The held gel whose frame a relay hears at its upstream gel."""
    up = net.index(net.gels[r].upstream)
    return _nearest_source(net, up, [h for h in net.senders + net.relays if h != r])


def send_network_symbols(messages: Sequence[Any], net: NetworkScene, protocol: Protocol, *,
                         receiver: str = "zero-crossing", decoder: str = "calibrated",
                         access: str = "joint", at: Sequence[str] | None = None,
                         settle_periods: int = 1, progress: Any = None,
                         texts: Sequence[str] | None = None, sync: str | None = None,
                         **channel_options: Any) -> NetworkTransmission:
    """:func:`send_network` for symbol streams (one per sender, no text codec): what the
    network sweep calls. ``texts``, if given, are the texts the streams encode."""
    from hgchan.channel import channel_for

    t0 = time.perf_counter()
    if access not in ACCESS:
        raise InputError("access", access, f"must be one of {', '.join(ACCESS)}")
    from hgchan.receiver.sensor import check_frame_interval

    check_frame_interval(net.physics.frame_interval, protocol.dtau)
    senders = net.senders
    messages = [np.asarray(m, dtype=int).reshape(-1) for m in messages]
    if len(messages) != len(senders):
        raise InputError("messages", len(messages), f"one stream per sender ({len(senders)})")
    texts = list(texts) if texts is not None else [""] * len(senders)
    for k, m in enumerate(messages):
        if m.size == 0:
            raise InputError("text", texts[k], "nothing to send")
    if decoder != "calibrated" and (len(senders) > 1):
        raise InputError("decoder", decoder, "several senders decode with 'calibrated' "
                         "(learned per sender or per combination)")
    sources = check_relays(net)
    order = _relay_order(net, sources)
    sync = choose_sync(net, sync)
    if sync == "preamble":
        protocol = sync_protocol(protocol)
    else:  # a decoder with a preamble of its own (template, viterbi) gets it played
        own = network_decoder(decoder, net, protocol, net.senders[0])
        if own.needs_preamble and own.preamble_symbols() != protocol.preamble_symbols:
            protocol = protocol.model_copy(update={"preamble": own.preamble_symbols()})
    preamble = list(protocol.preamble_symbols)
    from hgchan.receiver.sync import MIN_PREAMBLE

    nominal, owned = sender_schedules(net, protocol, messages, access, preamble,
                                      min_preamble=MIN_PREAMBLE if sync == "preamble" else 0)
    _check_reach(net, protocol, nominal[senders[0]].n_slots, sync, sources, order)
    schedules = {s: played_schedule(net, s, nominal[s]) for s in senders}
    decode_at = decode_targets(net, at)
    channel = channel_for(net, progress=progress, **channel_options)
    timings = {"encode": time.perf_counter() - t0}
    stream = nominal[senders[0]]  # the frame: preamble and message, on the ideal clock
    from hgchan import budget

    budget.check_receiver(receiver, float(stream.duration), speed=budget.scene_speed(net))
    n_pre, first = stream.preamble, stream.symbols
    relay_nominal: dict[int, StrainSchedule] = {}
    relay_sched: dict[int, StrainSchedule] = {}
    relay_start: dict[int, float] = {}
    relay_frames: dict[int, dict[str, Any]] = {}
    lead = {s: 0 for s in senders}
    for r in order:  # first guess: the sender's symbols, one slot per relay late
        lead[r] = lead.get(sources[r], 0) + 1
        levels = _levels(net, r, protocol)
        if sync == "known":
            relay_nominal[r] = delayed(first, lead[r], n_pre, levels, protocol)
            relay_sched[r] = played_schedule(net, r, relay_nominal[r])
        else:  # nominal: one slot per relay from t = 0 (the passes use the located frames)
            relay_start[r] = relay_start.get(sources[r], 0.0) + _slots(protocol) \
                + net.timing(r)["start_offset"]
            relay_nominal[r] = _schedule(list(first), levels, protocol, n_pre)
            relay_sched[r] = played_schedule(net, r, relay_nominal[r], relay_start[r])
    passes, settled = 0, True
    waits = {r: 0.0 for r in net.relays}  # the largest wait a relay's frames called for
    t1 = time.perf_counter()
    while True:
        passes += 1
        # what this pass plays: the trace, the frames located in it and everything
        # reported describe these schedules, not the ones re-scheduled after it
        played_sched, played_nominal = dict(relay_sched), dict(relay_nominal)
        played_start = dict(relay_start)
        trace = channel.transmit({**schedules, **played_sched})
        if not net.relays:
            break
        changed = False
        for r in order:
            up = net.index(net.gels[r].upstream)
            src = sources[r]
            levels = _levels(net, r, protocol)
            seed = net.physics.seed + up
            if sync == "known":
                src_sched = nominal.get(src, played_nominal.get(src))
                got = receive_gel(trace, up, src_sched, net, protocol, receiver, decoder,
                                  seed, settle_periods, lead=lead[src])
                new_nom = delayed(np.r_[first[:n_pre], got.decoded.symbols], lead[r], n_pre,
                                  levels, protocol)
                moved = False
                start = None
            else:
                got = receive_gel(trace, up, stream, net, protocol, receiver, decoder, seed,
                                  settle_periods, sync="preamble")
                start = played_start[r]  # no frame: it keeps its start
                if not got.sync_error:
                    frame = got.frame
                    waits[r] = max(waits[r], _frame_wait(frame, stream.n_slots,
                                                         _slots(protocol)))
                    start = float(frame.boundary(1)) + waits[r] \
                        + net.timing(r)["start_offset"]
                decided = np.where(got.decoded.symbols < 0, 0, got.decoded.symbols)
                new_nom = _schedule(list(np.r_[first[:n_pre], decided]), levels, protocol,
                                    n_pre)
                moved = abs(start - played_start[r]) > START_TOL * _slots(protocol)
            if moved or not np.array_equal(new_nom.symbols, played_nominal[r].symbols):
                changed = True
                relay_nominal[r] = new_nom
                if start is not None:
                    relay_start[r] = start
                relay_sched[r] = played_schedule(net, r, new_nom, start)
            if sync == "preamble":  # the frame located in this pass, the start it played
                relay_frames[r] = {"upstream": net.gels[r].upstream,
                                   "frame": frame_record(got.frame, got.sync_error),
                                   "start": played_start[r], "wait": waits[r]}
        if not changed:
            break
        if passes >= min(MAX_RELAY_PASSES, stream.n_slots + 2):
            settled = False
            break
    timings["channel"] = time.perf_counter() - t1
    t2 = time.perf_counter()
    all_sched = {**schedules, **played_sched}
    links = []
    for g in decode_at:
        links.extend(_decode_links(net, protocol, trace, g, {**nominal, **played_nominal},
                                   all_sched, owned, messages, texts, access, receiver,
                                   decoder, settle_periods, lead, sync))
    timings["decode"] = time.perf_counter() - t2
    timings["total"] = time.perf_counter() - t0
    warnings = []
    if not settled:
        warnings.append(f"the relays did not settle in {passes} passes (a receiver whose "
                        "decision depends on later windows): the last pass is reported, "
                        "its relays' schedules as played (their decisions from it differ)")
    noncausal = (_causality(net, relay_frames, played_sched, stream,
                            START_TOL * _slots(protocol)) if sync == "preamble" else [])
    warnings += noncausal
    failed = {link.name: link.sync_error for link in links if link.sync_error}
    warnings += [f"gel {name}: sync failed, every symbol erased: {why}"
                 for name, why in failed.items()]
    close = {link.name: joint_separation(link.reference_periods) for link in links}
    if access == "joint" and len(senders) > 1:  # combinations the receiver cannot tell apart
        warnings += [f"gel {name}: two combinations of the senders' symbols have periods "
                     f"{gap:.2%} apart in log T (the joint channel cannot tell them apart: "
                     "give the senders different levels)"
                     for name, gap in close.items() if gap < JOINT_SEPARATION]
    else:
        warnings += [f"gel {name}: two levels' periods learned from the preamble are "
                     f"{gap:.2%} apart in log T: it cannot tell them apart, and every "
                     "decision is uncertain (the message does not reach it)"
                     for name, gap in close.items() if gap < JOINT_SEPARATION]
    warnings += relay_backflow(net)
    warnings += [f"relay {net.names[r]}: sync failed at {rec['upstream']}, it plays "
                 f"erasures as symbol 0: {rec['frame']['failed']}"
                 for r, rec in relay_frames.items() if rec["frame"]["failed"]]
    return NetworkTransmission(net, protocol, texts, access, all_sched, trace, links,
                               relay_passes=passes, relay_settled=settled, timings=timings,
                               warnings=warnings, receiver=receiver, decoder=decoder,
                               sync=sync, nominal={**nominal, **played_nominal},
                               relay_frames=relay_frames, causal=not noncausal)


def _played_frame_model(timing: dict[str, float], slot: float, n_slots: int) -> Any:
    """The frame a held gel with ``timing`` plays, as a located frame would give it
    (:func:`hgchan.link.sender_schedule`: slot ``(1 + c0) slot`` at the start, growing by
    ``d slot / n_slots`` per slot), from t = 0."""
    from hgchan.receiver.sync import Frame

    return Frame(0.0, slot * (1 + timing["clock_error"]), 0.0, 0.0, 0.0, np.inf,
                 drift=timing.get("clock_drift", 0.0) * slot / n_slots)


def _frame_wait(frame: Any, n_slots: int, own: float) -> float:
    r"""How long a relay waits beyond its one-slot latency so that each of the frame's
    ``n_slots`` symbols is decided before it plays it, when it plays slots of ``own``
    (nominal: it does not know its clock's error) and hears ``frame``, whose slot may
    drift: it plays symbol k in its own slot k, from :math:`B_1 + w + k\,s_{own}` (one
    located slot after the frame start), and has decided it at the end of the heard
    window k, :math:`B_{k+1}`; so :math:`w = \max_k (B_{k+1} - B_1 - k\,s_{own})` over
    the frame's slots (with no drift, :math:`(n - 1)(s - s_{own})` for a slower frame)."""
    k = np.arange(n_slots)
    return max(0.0, float(np.max(frame.boundary(k + 1) - frame.boundary(1) - k * own)))


def _causality(net: NetworkScene, relay_frames: dict[int, dict[str, Any]],
               relay_sched: dict[int, StrainSchedule], stream: StrainSchedule,
               slack: float) -> list[str]:
    """A warning per relay that plays a message symbol more than ``slack`` before the end
    of the window it decided it from (its own clock runs faster than its wait allows
    for: :func:`_frame_wait` assumes its nominal slot). The slack is the relays' settling
    tolerance: the start played may come from the pass before the frame reported."""
    out = []
    for r, rec in relay_frames.items():
        frame = rec["frame"]
        if frame is None or frame["failed"]:
            continue
        played = relay_sched[r]
        n = stream.n_slots
        starts = played.switch_times[played.n_slots - n:-1]
        j = np.arange(stream.preamble, n)
        early = (frame["t0"] + (j + 1) * frame["slot"] + 0.5 * frame["drift"] * (j + 1) ** 2
                 - starts[j])
        if early.size and early.max() > slack:
            k = int(np.argmax(early))
            out.append(f"relay {net.names[r]} plays symbol {int(j[k]) - stream.preamble} "
                       f"{early[k]:.3g} tau before it has decoded it (its clock runs faster "
                       "than the frame it hears): the run is not causal; give it a "
                       "start_offset")
    return out


def _relay_order(net: NetworkScene, sources: dict[int, int]) -> list[int]:
    """Relays in the order they can decode: a relay after the relay whose frame it
    re-plays (its source, from :func:`check_relays`), then nearest the first sender first."""
    hops = net.hops(net.senders[0])

    def depth(r: int) -> int:
        return 1 + depth(sources[r]) if sources[r] in sources else 1

    return sorted(net.relays, key=lambda r: (depth(r), hops.get(r, 0), r))


def decode_targets(net: NetworkScene, at: Sequence[str] | None) -> list[int]:
    if at is None:
        return net.receivers
    if list(at) == ["all"]:
        return [i for i, g in enumerate(net.gels) if not g.held]
    out = []
    for name in at:
        if name not in net.names:
            raise InputError("at", name, f"names no gel; gels: {', '.join(net.names)}")
        i = net.index(name)
        if net.gels[i].held:
            raise InputError("at", name, "a held gel is not decoded (its width follows "
                             "its actuator)")
        out.append(i)
    return out


def _decode_links(net, protocol, trace, g, schedules, played, owned, messages, texts,
                  access, receiver, decoder, settle_periods, lead, sync) -> list[GelLink]:
    """Every link decoded at gel ``g``: ``schedules`` nominal (the windows of ``"known"``
    sync), ``played`` what the held gels played (the truth a located frame is compared
    with)."""
    from hgchan.link import decode_text

    senders = net.senders
    hops_all = {s: net.hops(s) for s in senders}
    name, role = net.names[g], net.gels[g].role
    seed = net.physics.seed + g
    if len(senders) == 1:
        src = _nearest_source(net, g, senders + net.relays)
        stream = schedules[senders[0]]
        truth = None
        if sync == "known":
            rec = receive_gel(trace, g, schedules[src], net, protocol, receiver, decoder,
                              seed, settle_periods, lead=lead[src])
            first = schedules[src].preamble - lead[src]
        else:
            rec = receive_gel(trace, g, stream, net, protocol, receiver, decoder, seed,
                              settle_periods, sync="preamble")
            first = stream.preamble
            truth = played_frame(played[src], stream.n_slots)
        periods, dec = rec.periods, rec.decoded
        msg = messages[0]
        got = dec.symbols[:msg.size]
        statuses = [w.status for w in periods.windows[first:]]
        return [GelLink(g, name, role, src, senders[0], hops_all[senders[0]].get(g, -1),
                        periods.periods, got, msg, statuses, dec.strain[:msg.size],
                        dec.reference_periods, texts[0],
                        decode_text(protocol, got, dec.strain[:msg.size]) if texts[0] else "",
                        frame=rec.frame, sync_error=rec.sync_error, source_frame=truth,
                        confidence=dec.confidence[:msg.size])]
    from hgchan.receiver.sensor import Sensor

    sched0 = schedules[senders[0]]
    n_pre = len(protocol.preamble_symbols)
    observed = Sensor.of_scene(net.physics, seed).observe(trace.t, trace.width[:, g])
    windows, frame, failed, truth = sched0.windows(), None, "", None
    if sync == "preamble":  # one frame for all: the senders play on one clock
        frame_pre = sched0.preamble if access == "joint" else len(senders) * n_pre
        windows, frame, failed = joint_frame(observed, schedules, senders, frame_pre,
                                             protocol)
        truth = played_frame(played[senders[0]], sched0.n_slots)
    if access == "joint":
        from hgchan.link import decision_status

        n_pre_joint = sched0.preamble
        wp, symbols, strain_ref, conf = _joint_decode(observed, windows, sched0, schedules,
                                                      net, protocol, receiver,
                                                      settle_periods)
        periods = wp.periods
        if failed:
            symbols = [np.full(v.size, -1, dtype=int) for v in symbols]
            conf = np.zeros(conf.size)
        combo = np.where(symbols[0] < 0, -1, 0)
        wp = decision_status(wp, combo, conf, protocol.uncertain_below, n_pre_joint)
        statuses = [w.status for w in wp.windows[n_pre_joint:]]
        out = []
        for k, s in enumerate(senders):
            msg = messages[k]
            got = symbols[k][:msg.size]
            out.append(GelLink(g, name, role, s, s, hops_all[s].get(g, -1), periods, got,
                               msg, statuses[:msg.size], np.full(msg.size, np.nan),
                               strain_ref, texts[k],
                               decode_text(protocol, got) if texts[k] else "",
                               frame=frame, sync_error=failed, source_frame=truth,
                               confidence=conf[:msg.size]))
        return out
    # tdma: each sender's slots decoded with its own calibration
    from hgchan.decoder import make_decoder
    from hgchan.receiver import make_receiver
    from hgchan.link import erased, judged

    rx = make_receiver(receiver, settle_periods=settle_periods)
    all_periods = rx.receive(*observed, windows)
    out = []
    for k, s in enumerate(senders):
        mine = owned[s]
        sub = type(all_periods)(windows=[all_periods.windows[i] for i in mine],
                                crossings=all_periods.crossings)
        d = make_decoder("calibrated", net.physics, protocol)
        dec = d.decode(sub, n_pre)
        sub, dec = judged(d, sub, erased(dec) if failed else dec, protocol, n_pre)
        msg = messages[k]
        got = dec.symbols[:msg.size]
        out.append(GelLink(g, name, role, s, s, hops_all[s].get(g, -1), sub.periods, got,
                           msg, [w.status for w in sub.windows[n_pre:]],
                           dec.strain[:msg.size], dec.reference_periods, texts[k],
                           decode_text(protocol, got, dec.strain[:msg.size]) if texts[k]
                           else "", frame=frame, sync_error=failed, source_frame=truth,
                           confidence=dec.confidence[:msg.size]))
    return out


def joint_frame(observed: tuple[np.ndarray, np.ndarray], schedules: dict[int, StrainSchedule],
                senders: list[int], n_pre: int, protocol: Protocol
                ) -> tuple[np.ndarray, Any, str]:
    """The windows of the frame that several senders on one clock play, located from the
    first ``n_pre`` slots (their preambles: the joint one, or the interleaved preambles of
    tdma). The receiver knows which symbol every sender plays in each of those slots;
    each distinct combination is one label of the frame search
    (:func:`hgchan.receiver.sync.locate_frame`, with as many levels as combinations).
    Returns ``(windows, frame, "")``, or the nominal windows, the failed frame and why
    (every symbol is then an erasure)."""
    from hgchan.link import synchronised_windows
    from hgchan.receiver.sync import SyncError

    combos = [tuple(int(schedules[s].symbols[i]) for s in senders) for i in range(n_pre)]
    label = {c: k for k, c in enumerate(sorted(set(combos)))}
    sched0 = schedules[senders[0]]
    try:
        windows, frame = synchronised_windows(observed, sched0, [label[c] for c in combos],
                                              protocol, radix=len(label))
        return windows, frame, ""
    except SyncError as err:
        return sched0.windows(), err.frame, str(err)


def _joint_decode(observed, windows, sched0, schedules, net, protocol, receiver,
                  settle_periods):
    """Learn the period of each combination of the senders' symbols from the joint
    preamble (the geometric mean where it plays a combination more than once), then
    decide each window's combination by nearest log-period. Returns the window periods
    (``WindowPeriods``), the decided symbols per sender, the learned period per
    combination, in the order of :func:`itertools.product` over the senders' symbols, and
    each decision's confidence: the geometric margin of its log-period between the
    learned ones (:func:`hgchan.decoder.base.nearest_margin`: 1 at a learned period, 0
    half-way to the next), 0 for an erasure."""
    from hgchan.decoder.base import nearest_margin
    from hgchan.receiver import make_receiver

    senders = net.senders
    rx = make_receiver(receiver, settle_periods=settle_periods)
    wp = rx.receive(*observed, windows)
    periods = wp.periods
    n_pre = sched0.preamble
    played = [tuple(int(schedules[s].symbols[i]) for s in senders) for i in range(n_pre)]
    combos = sorted(set(played))
    logs = np.log(np.asarray(periods[:n_pre], dtype=float))
    learned = np.array([np.exp(np.nanmean(v)) if np.isfinite(v).any() else np.nan
                        for v in ([logs[i] for i in range(n_pre) if played[i] == c]
                                  for c in combos)])
    ok = np.isfinite(learned)
    message = periods[n_pre:]
    symbols = [np.full(message.size, -1, dtype=int) for _ in senders]
    if ok.sum() >= 2:
        known = np.flatnonzero(ok)
        good = np.isfinite(message)
        dist = np.abs(np.log(message[good, None]) - np.log(learned[None, known]))
        pick = known[np.argmin(dist, axis=1)]
        for k in range(len(senders)):
            symbols[k][good] = [combos[i][k] for i in pick]
    with np.errstate(divide="ignore", invalid="ignore"):
        conf = nearest_margin(np.log(message), np.log(learned[ok]))
    conf = np.where(symbols[0] >= 0, conf, 0.0) if ok.sum() >= 2 else np.zeros(message.size)
    return wp, symbols, learned, conf


def joint_separation(learned: np.ndarray) -> float:
    """The smallest relative gap between the learned periods of two combinations (0 where
    two coincide: the joint channel cannot tell them apart):
    :func:`hgchan.decoder.base.level_separation`."""
    from hgchan.decoder.base import level_separation

    return level_separation(learned)
