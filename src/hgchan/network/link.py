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

**Several senders.** ``access = "joint"``: all senders play at once; a receiver learns the
period of every combination of their levels from a joint preamble (the product of the
level sets) and decides the combination by nearest log-period: a multiple-access channel,
decodable where the level sets make the combined periods distinct. ``access = "tdma"``:
the senders take turns slot by slot (the others hold their first level), each with its own
preamble: the receiver decodes each sender's slots with a calibration of its own.
"""

from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

from hgchan.errors import InputError
from hgchan.transmitter import StrainSchedule

if TYPE_CHECKING:
    from hgchan.channel import ChannelTrace
    from hgchan.network.scene import NetworkScene
    from hgchan.protocols import Protocol

ACCESS = ("joint", "tdma")
MAX_RELAY_PASSES = 12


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
                                      for x in self.reference_periods]}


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

    @property
    def ok(self) -> bool:
        return all(link.ok for link in self.links if link.role == "receiver")

    @property
    def slot(self) -> float:
        return self.protocol.dtau + self.protocol.guard

    def sum_rate(self) -> dict[str, float]:
        """Raw and error-free bits per tau over all senders, and one sender's raw rate."""
        bits = self.protocol.bits_per_symbol
        per_slot = len(self.texts) if self.access == "joint" else 1
        raw = per_slot * bits / self.slot
        worst = max((link.ser for link in self.links if link.role == "receiver"),
                    default=0.0)
        return {"raw_bits_per_tau": raw, "single_sender_bits_per_tau": bits / self.slot,
                "worst_ser": worst, "good_bits_per_tau": raw * (1.0 - worst)}

    def to_dict(self) -> dict[str, Any]:
        from hgchan.network.diagnostics import locking_table

        return {"scene": self.scene.name, "protocol": self.protocol.name,
                "texts": self.texts, "access": self.access, "ok": self.ok,
                "receiver": self.receiver, "decoder": self.decoder,
                "kernel": self.trace.stats.get("kernel"),
                "links": [link.to_dict() for link in self.links],
                "relay_passes": self.relay_passes, "relay_settled": self.relay_settled,
                "rate": self.sum_rate(),
                "locking": locking_table(self.scene, self.trace),
                "solver": {k: v for k, v in self.trace.stats.items()},
                "wall_time": self.timings, "warnings": self.warnings}


# ------------------------------------------------------------------ schedules
def _slots(protocol: Protocol) -> float:
    return protocol.dtau + protocol.guard


def sender_schedules(net: NetworkScene, protocol: Protocol, messages: Sequence[np.ndarray],
                     access: str, preamble: list[int]) -> tuple[dict[int, StrainSchedule],
                                                                dict[int, np.ndarray]]:
    """Each sender's schedule and the slots that carry its symbols, in window indices of
    its own schedule (``owned[s]``: indices of the windows that are sender s's symbols,
    preamble first)."""
    senders = net.senders
    slot = _slots(protocol)
    if len(senders) == 1 or access == "joint":
        n_pre = len(preamble) if len(senders) == 1 else 0
        if len(senders) == 1:
            pre = {senders[0]: list(preamble)}
        else:  # joint preamble: every combination of the senders' symbols once
            combos = list(itertools.product(range(protocol.radix), repeat=len(senders)))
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
        raise InputError(f"gels[{gel}].levels", list(levels),
                         f"needs {protocol.radix} levels, one per symbol of the protocol")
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
    hops = net.hops(gel)
    return min(candidates, key=lambda s: (hops.get(s, 10**9), s))


def decode_gel(trace: ChannelTrace, gel: int, schedule: StrainSchedule, net: NetworkScene,
               protocol: Protocol, receiver: str, decoder: str, seed: int,
               settle_periods: int = 1, lead: int = 0) -> tuple:
    """``(WindowPeriods, DecodedSymbols)`` of one gel's observed width against the windows
    of its source's ``schedule``, less the ``lead`` idle slots of a relay's."""
    from hgchan.receiver import make_receiver
    from hgchan.receiver.sensor import Sensor

    observed = Sensor.of_scene(net.physics, seed).observe(trace.t, trace.width[:, gel])
    rx = make_receiver(receiver, settle_periods=settle_periods)
    periods = rx.receive(*observed, schedule.windows()[lead:])
    dec = network_decoder(decoder, net, protocol, gel)
    return periods, dec.decode(periods, schedule.preamble - lead)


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
                 settle_periods: int = 1, progress: Any = None,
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
    texts = list(texts)
    if len(texts) != len(senders):
        raise InputError("text", texts, f"one text per sender: this network has "
                         f"{len(senders)} ({', '.join(net.names[s] for s in senders)})")
    messages = [protocol.encode(t) for t in texts]
    return send_network_symbols(messages, net, protocol, receiver=receiver, decoder=decoder,
                                access=access, at=at, settle_periods=settle_periods,
                                progress=progress, texts=texts, **channel_options)


def send_network_symbols(messages: Sequence[Any], net: NetworkScene, protocol: Protocol, *,
                         receiver: str = "zero-crossing", decoder: str = "calibrated",
                         access: str = "joint", at: Sequence[str] | None = None,
                         settle_periods: int = 1, progress: Any = None,
                         texts: Sequence[str] | None = None,
                         **channel_options: Any) -> NetworkTransmission:
    """:func:`send_network` for symbol streams (one per sender, no text codec): what the
    network sweep calls. ``texts``, if given, are the texts the streams encode."""
    from hgchan.channel import channel_for

    t0 = time.perf_counter()
    if access not in ACCESS:
        raise InputError("access", access, f"must be one of {', '.join(ACCESS)}")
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
    preamble = list(protocol.preamble_symbols)
    schedules, owned = sender_schedules(net, protocol, messages, access, preamble)
    decode_at = decode_targets(net, at)
    channel = channel_for(net, progress=progress, **channel_options)
    timings = {"encode": time.perf_counter() - t0}
    held = senders + net.relays
    n_pre = schedules[senders[0]].preamble
    first = schedules[senders[0]].symbols  # preamble and message, as the sender plays them
    relay_sched: dict[int, StrainSchedule] = {}
    lead = {s: 0 for s in senders}
    sources: dict[int, int] = {}
    for r in _relay_order(net):  # first guess: the sender's symbols, one slot per relay late
        up = net.index(net.gels[r].upstream)
        sources[r] = _nearest_source(net, up, [h for h in held if h != r])
        lead[r] = lead.get(sources[r], 0) + 1
        relay_sched[r] = delayed(first, lead[r], n_pre, _levels(net, r, protocol), protocol)
    passes, settled = 0, True
    t1 = time.perf_counter()
    while True:
        passes += 1
        trace = channel.transmit({**schedules, **relay_sched})
        if not net.relays:
            break
        changed = False
        for r in _relay_order(net):
            up = net.index(net.gels[r].upstream)
            src = sources[r]
            src_sched = schedules.get(src, relay_sched.get(src))
            _, dec = decode_gel(trace, up, src_sched, net, protocol, receiver, decoder,
                                seed=net.physics.seed + up, settle_periods=settle_periods,
                                lead=lead[src])
            new = delayed(np.r_[first[:n_pre], dec.symbols], lead[r], n_pre,
                          _levels(net, r, protocol), protocol)
            if not np.array_equal(new.symbols, relay_sched[r].symbols):
                changed = True
                relay_sched[r] = new
        if not changed:
            break
        if passes >= min(MAX_RELAY_PASSES, schedules[senders[0]].n_slots + 2):
            settled = False
            break
    timings["channel"] = time.perf_counter() - t1
    t2 = time.perf_counter()
    all_sched = {**schedules, **relay_sched}
    links = []
    for g in decode_at:
        links.extend(_decode_links(net, protocol, trace, g, all_sched, owned, messages,
                                   texts, access, receiver, decoder, settle_periods, lead))
    timings["decode"] = time.perf_counter() - t2
    timings["total"] = time.perf_counter() - t0
    warnings = []
    if not settled:
        warnings.append(f"the relays did not settle in {passes} passes (a receiver whose "
                        "decision depends on later windows): the last pass is reported")
    return NetworkTransmission(net, protocol, texts, access, all_sched, trace, links,
                               relay_passes=passes, relay_settled=settled, timings=timings,
                               warnings=warnings, receiver=receiver, decoder=decoder)


def _relay_order(net: NetworkScene) -> list[int]:
    """Relays nearest the first sender first (a relay behind a relay decodes after it)."""
    hops = net.hops(net.senders[0])
    return sorted(net.relays, key=lambda r: hops.get(r, 0))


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


def _decode_links(net, protocol, trace, g, schedules, owned, messages, texts, access,
                  receiver, decoder, settle_periods, lead) -> list[GelLink]:
    from hgchan.link import decode_text

    senders = net.senders
    hops_all = {s: net.hops(s) for s in senders}
    name, role = net.names[g], net.gels[g].role
    seed = net.physics.seed + g
    if len(senders) == 1:
        src = _nearest_source(net, g, senders + net.relays)
        periods, dec = decode_gel(trace, g, schedules[src], net, protocol, receiver,
                                  decoder, seed, settle_periods, lead=lead[src])
        msg = messages[0]
        got = dec.symbols[:msg.size]
        statuses = [w.status for w in periods.windows[schedules[src].preamble - lead[src]:]]
        return [GelLink(g, name, role, src, senders[0], hops_all[senders[0]].get(g, -1),
                        periods.periods, got, msg, statuses, dec.strain[:msg.size],
                        dec.reference_periods, texts[0],
                        decode_text(protocol, got, dec.strain[:msg.size]) if texts[0] else "")]
    sched0 = schedules[senders[0]]
    if access == "joint":
        periods, symbols, strain_ref = _joint_decode(trace, g, sched0, schedules, net,
                                                     protocol, receiver, seed,
                                                     settle_periods)
        out = []
        for k, s in enumerate(senders):
            msg = messages[k]
            got = symbols[k][:msg.size]
            out.append(GelLink(g, name, role, s, s, hops_all[s].get(g, -1), periods, got,
                               msg, [], np.full(msg.size, np.nan), strain_ref, texts[k],
                               decode_text(protocol, got) if texts[k] else ""))
        return out
    # tdma: each sender's slots decoded with its own calibration
    from hgchan.decoder import make_decoder
    from hgchan.receiver import make_receiver
    from hgchan.receiver.sensor import Sensor

    observed = Sensor.of_scene(net.physics, seed).observe(trace.t, trace.width[:, g])
    rx = make_receiver(receiver, settle_periods=settle_periods)
    all_periods = rx.receive(*observed, sched0.windows())
    out = []
    n_pre = len(protocol.preamble_symbols)
    for k, s in enumerate(senders):
        mine = owned[s]
        sub = type(all_periods)(windows=[all_periods.windows[i] for i in mine],
                                crossings=all_periods.crossings)
        dec = make_decoder("calibrated", net.physics, protocol).decode(sub, n_pre)
        msg = messages[k]
        got = dec.symbols[:msg.size]
        out.append(GelLink(g, name, role, s, s, hops_all[s].get(g, -1), sub.periods, got,
                           msg, [w.status for w in sub.windows[n_pre:]],
                           dec.strain[:msg.size], dec.reference_periods, texts[k],
                           decode_text(protocol, got, dec.strain[:msg.size]) if texts[k]
                           else ""))
    return out


def _joint_decode(trace, g, sched0, schedules, net, protocol, receiver, seed,
                  settle_periods):
    """Learn the period of each combination of the senders' symbols from the joint
    preamble, then decide each window's combination by nearest log-period."""
    from hgchan.receiver import make_receiver
    from hgchan.receiver.sensor import Sensor

    senders = net.senders
    observed = Sensor.of_scene(net.physics, seed).observe(trace.t, trace.width[:, g])
    rx = make_receiver(receiver, settle_periods=settle_periods)
    periods = rx.receive(*observed, sched0.windows()).periods
    n_pre = sched0.preamble
    combos = [tuple(int(schedules[s].symbols[i]) for s in senders) for i in range(n_pre)]
    learned = np.array([periods[i] for i in range(n_pre)], dtype=float)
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
    return periods, symbols, learned


def joint_separation(learned: np.ndarray) -> float:
    """The smallest relative gap between the learned periods of two combinations (0 where
    two coincide: the joint channel cannot tell them apart)."""
    v = np.sort(learned[np.isfinite(learned)])
    if v.size < 2:
        return math.nan
    return float(np.min(np.diff(np.log(v))))
