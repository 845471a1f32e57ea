"""The whole link: text -> encoder -> transmitter -> channel -> receiver -> decoder -> text.

:func:`send` runs one message through the stages; each stage only sees its neighbours'
data types (symbols, :class:`~hgchan.transmitter.StrainSchedule`,
:class:`~hgchan.channel.ChannelTrace`, :class:`~hgchan.receiver.WindowPeriods`,
:class:`~hgchan.decoder.DecodedSymbols`). The CLI, sweeps and benchmarks all call it.
The receiver and the decoder are chosen by registered name
(:func:`~hgchan.receiver.receiver_names`, :func:`~hgchan.decoder.decoder_names`), so a new
one needs no edit here.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

from hgchan.decoder import DecodedSymbols, make_decoder
from hgchan.errors import InputError
from hgchan.receiver import WindowPeriods, make_receiver
from hgchan.transmitter import StrainSchedule, transmit

if TYPE_CHECKING:
    from hgchan.channel import ChannelTrace
    from hgchan.protocols import Protocol
    from hgchan.scenes import Scene


@dataclass
class Transmission:
    """Everything one message went through, stage by stage."""

    text: str
    decoded_text: str
    scene: Scene
    protocol: Protocol
    decoder: str
    schedule: StrainSchedule
    trace: ChannelTrace
    observed: tuple[np.ndarray, np.ndarray]
    window_periods: WindowPeriods
    decoded: DecodedSymbols
    timings: dict[str, float] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)
    receiver: str = "zero-crossing"
    frame: Any = None
    """The frame the preamble sync located (:class:`hgchan.receiver.sync.Frame`), or None."""
    tail: int = 0
    """Known slots sent after the message for the decoder's termination
    (:meth:`hgchan.decoder.Decoder.tail_symbols`); not part of the message."""

    @property
    def sent_symbols(self) -> np.ndarray:
        sym = self.schedule.message_symbols
        return sym[:sym.size - self.tail]

    @property
    def status(self) -> list[str]:
        """The status of each message window's decision (:func:`decision_status`):
        ``"uncertain"`` where its confidence is below the protocol's ``uncertain_below``,
        else the receiver's (or ``"ok"`` for a decoder that decides from events)."""
        pre = self.schedule.preamble
        return [wp.status for wp in self.window_periods.windows[pre:pre + self.sent_symbols.size]]

    @property
    def flagged(self) -> np.ndarray:
        """Message windows not reported ``"ok"``."""
        return np.array([s != "ok" for s in self.status], dtype=bool)

    def flags(self, rule: str = "status") -> np.ndarray:
        """The message windows flagged under ``rule``: ``"status"`` (:attr:`flagged`, what
        ``send`` reports) or ``"posterior"`` (:func:`hgchan.decoder.posterior.posterior_flags`:
        an erasure, a confidence below ``uncertain_below``, or, for a decoder that decides
        from the window period, a posterior of the decided level given that period below
        one half; the posteriors learned from this message's preamble, else by EM on its
        windows)."""
        if rule == "status":
            return self.flagged
        if rule != "posterior":
            raise InputError("flags", rule, f"must be one of {', '.join(FLAG_RULES)}")
        from hgchan.decoder import registered_decoders
        from hgchan.decoder.posterior import posterior_flags

        pre = self.schedule.preamble
        confidence = (np.zeros(self.decoded.symbols.size) if self.decoded.confidence is None
                      else self.decoded.confidence)
        return posterior_flags(
            self.decoded, confidence, self.protocol.uncertain_below, self.protocol.radix,
            from_events=registered_decoders()[self.decoder].decides_from_events,
            preamble_periods=np.asarray(self.window_periods.periods, dtype=float)[:pre],
            preamble_symbols=self.schedule.symbols[:pre])

    @property
    def symbol_errors(self) -> int:
        return int(np.sum(self.decoded.symbols != self.sent_symbols))

    @property
    def ok(self) -> bool:
        """No symbol error, and the text came back as it was sent (a codec that cannot
        carry it, or a decoding that loses it, is never ok)."""
        return self.symbol_errors == 0 and self.decoded_text == self.text

    def verdict(self) -> str:
        """One line: the text both ways and the symbol errors (the CLI's last line)."""
        return (f"{self.text!r} -> {self.decoded_text!r}: {self.symbol_errors} of "
                f"{self.sent_symbols.size} symbol errors ({'ok' if self.ok else 'not ok'}; "
                f"scene {self.scene.name}, {self.receiver} receiver, {self.decoder} decoder, "
                f"{self.trace.model} model)")

    def __repr__(self) -> str:
        return f"<Transmission {self.verdict()}>"

    def _repr_html_(self) -> str:
        """A notebook's view: the verdict and one row per message window."""
        import html

        data = self.to_dict()
        head = ("<tr>" + "".join(f"<th>{h}</th>" for h in (
            "window", "sent", "decoded", "period", "strain", "status")) + "</tr>")
        rows = []
        for k, w in enumerate(data.get("windows", [])):
            period = w.get("period")
            strain = w.get("strain_estimate")
            cells = (k, w.get("symbol"), w.get("decoded"),
                     "-" if period is None else f"{period:.4g}",
                     "-" if strain is None else f"{strain:.3g}", w.get("status", ""))
            style = ' style="color:#b00"' if w.get("error") else ""
            rows.append(f"<tr{style}>" + "".join(f"<td>{html.escape(str(c))}</td>"
                                                 for c in cells) + "</tr>")
        colour = "#070" if self.ok else "#b00"
        return (f'<p style="color:{colour}"><b>{html.escape(self.verdict())}</b></p>'
                f"<table>{head}{''.join(rows)}</table>")

    def to_dict(self) -> dict[str, Any]:
        """Machine-readable summary (the CLI's ``--json``)."""
        def num(x: float) -> float | None:
            return float(x) if np.isfinite(x) else None

        pre = self.schedule.preamble
        windows = self.window_periods.to_records()
        conf = (np.full(self.sent_symbols.size, np.nan) if self.decoded.confidence is None
                else np.asarray(self.decoded.confidence, dtype=float))
        rows = []
        for k, (sent, got) in enumerate(zip(self.sent_symbols, self.decoded.symbols)):
            w = windows[pre + k]
            rows.append({
                "window": k, "start": w["start"], "end": w["end"],
                "symbol": int(sent), "level": float(self.protocol.levels[int(sent)]),
                "period": w["period"], "spread": w["spread"], "status": w["status"],
                "periods": w["periods"],
                "strain_estimate": num(self.decoded.strain[k]),
                "confidence": num(conf[k]),
                "decoded": int(got), "error": bool(sent != got),
            })
        return {
            "text": self.text, "decoded_text": self.decoded_text, "ok": self.ok,
            "scene": self.scene.name, "protocol": self.protocol.name,
            "receiver": self.receiver, "decoder": self.decoder, "model": self.trace.model,
            **coupling_record(self.scene, self.trace.model),
            "levels": list(self.protocol.levels),
            "dtau": self.protocol.dtau, "guard": self.protocol.guard,
            "symbols": [int(s) for s in self.sent_symbols],
            "decoded_symbols": [int(s) for s in self.decoded.symbols],
            "symbol_errors": self.symbol_errors,
            "uncertain_below": self.protocol.uncertain_below, "tail_slots": self.tail,
            "unflagged_errors": int(np.sum((self.decoded.symbols != self.sent_symbols)
                                           & ~self.flagged)),
            "flagged_right": int(np.sum((self.decoded.symbols == self.sent_symbols)
                                        & self.flagged)),
            "reference_periods": [num(x) for x in self.decoded.reference_periods],
            "windows": rows, "preamble_windows": windows[:pre],
            "solver": {k: v for k, v in self.trace.stats.items()},
            "wall_time": self.timings, "warnings": self.warnings,
            "sync": None if self.frame is None else {
                **self.frame.record(),
                "preamble": [int(b) for b in self.schedule.symbols[:pre]]},
        }


def observe_width(t: np.ndarray, w: np.ndarray, noise: float, seed: int,
                  frame: float = 0.05, *, frame_interval: float = 0.0,
                  quantum: float = 0.0, drift: float = 0.0
                  ) -> tuple[np.ndarray, np.ndarray]:
    """What the receiver sees of gel 1's width (:mod:`hgchan.receiver.sensor`): the trace
    itself, or camera frames (every ``frame_interval`` tau; with measurement noise and no
    frame interval, every ``frame`` tau) with linear baseline ``drift``, Gaussian noise of
    ``noise`` times the swing, and pixel quantisation ``quantum``."""
    from hgchan.receiver.sensor import Sensor

    if frame_interval <= 0 and noise > 0:
        frame_interval = frame
    return Sensor(frame_interval=frame_interval, baseline_drift=drift,
                  measurement_noise=noise, width_quantum=quantum, seed=seed).observe(t, w)


def synchronised_windows(observed: tuple[np.ndarray, np.ndarray],
                         schedule: StrainSchedule, preamble: list[int],
                         protocol: Protocol, *, radix: int | None = None
                         ) -> tuple[np.ndarray, Any]:
    """The receiver's windows on the sender's slot clock, and the frame: located from the
    preamble's crossings alone, not from the record's end
    (:func:`hgchan.receiver.sync.locate_frame`), then followed through the
    ``schedule.n_slots`` slots (:func:`hgchan.receiver.sync.follow_clock`: a clock whose
    slot drifts moves every boundary, and one slot length extrapolated over the message
    put the windows of 300 slots a whole slot or more off). Window k is
    :math:`[B_k + g_k, B_{k+1})` for the followed boundaries :math:`B_k`, its guard
    :math:`g_k` the protocol's scaled by the slot's length. ``radix``: the number of
    distinct preamble labels (default the protocol's; several senders label each
    combination of their symbols). Raises ``SyncError`` when the preamble is not found,
    is ambiguous, or the clock is lost."""
    from hgchan.receiver import find_upward_crossings
    from hgchan.receiver.sync import follow_clock, locate_frame

    crossings = find_upward_crossings(*observed, hysteresis=0.25)
    slot = protocol.dtau + protocol.guard
    labels = radix or protocol.radix
    frame = locate_frame(crossings, preamble, labels, slot)
    frame = follow_clock(crossings, frame, preamble, labels, schedule.n_slots, slot)
    bounds = frame.boundaries
    guard = protocol.guard * np.diff(bounds) / slot
    return np.column_stack([bounds[:-1] + guard, bounds[1:]]), frame


#: an event decoder's decision in a receiver-"inconsistent" window is "uncertain" below
#: this many times the threshold (:func:`decision_status`)
INCONSISTENT_FACTOR = 2.0


def decision_status(periods: WindowPeriods, symbols: Any, confidence: Any,
                    threshold: float, first: int = 0, *, window_status: bool = True
                    ) -> WindowPeriods:
    """``periods`` with the status of the message windows ``first, first + 1, ...`` (one
    per decoded symbol) made the decision's:

    - an erasure keeps the receiver's status (``"uncertain"`` if that said ``"ok"``);
    - a decision whose ``confidence`` is below ``threshold`` is ``"uncertain"``;
    - any other decision keeps the receiver's status if the decoder decides from the
      window period (``window_status``), else it is ``"ok"``: a decoder that decides from
      the receiver's events (``template``, ``viterbi``) does not use the window period
      that the receiver's ``"unsettled"`` or ``"inconsistent"`` judges;
    - except that such a decision in a window the receiver calls ``"inconsistent"`` is
      ``"uncertain"`` below :data:`INCONSISTENT_FACTOR` times ``threshold``: one of its
      periods is more than the tolerance off the others, so an event among them is
      likely spurious or missed, and the decoder's margin over-states (at dtau 250 and
      10 % camera noise a noise crossing among six intervals left crossing-times/viterbi
      margins of 0.2-0.55 on wrong levels).

    Calibrated on seeds 0 and 1 (2000 symbols, 10 % noise, crossing-times): at dtau 250
    factor 1 left 2 + 0 template and 2 + 1 viterbi errors unflagged of 30 and 22, factor 2
    none, flagging 81 instead of 39 right windows of 3970 (template) and 90 instead of 39
    (viterbi); at dtau 60 it changed no flag.
    """
    from dataclasses import replace

    conf = np.asarray(confidence, dtype=float)
    symbols = np.asarray(symbols, dtype=int)
    windows = list(periods.windows)
    for k, (b, c) in enumerate(zip(symbols, conf)):
        wp = windows[first + k]
        if b < 0:
            status = "uncertain" if wp.status == "ok" else wp.status
        elif not c >= threshold or (not window_status and wp.status == "inconsistent"
                                    and not c >= INCONSISTENT_FACTOR * threshold):
            status = "uncertain"
        else:
            status = wp.status if window_status else "ok"
        if status != wp.status:
            windows[first + k] = replace(wp, status=status)
    return replace(periods, windows=windows)


def erased(decoded: DecodedSymbols) -> DecodedSymbols:
    """``decoded`` with every symbol an erasure (no frame found: nothing is decided)."""
    from hgchan.decoder import ERASURE

    n = decoded.symbols.size
    return DecodedSymbols(np.full(n, ERASURE, dtype=int), np.full(n, np.nan),
                          decoded.periods, decoded.reference_periods, np.zeros(n))


def judged(dec: Any, periods: WindowPeriods, decoded: DecodedSymbols, protocol: Protocol,
           first: int) -> tuple[WindowPeriods, DecodedSymbols]:
    """The window periods with each decision's status (:func:`decision_status`, from the
    message window ``first`` on) and the decoded symbols with the decoder ``dec``'s
    confidence in them (``Decoder.confidences``: 0 where two levels' reference periods
    coincide); the two-gel link and every network link judge their decisions so."""
    conf = dec.confidences(decoded)
    decoded = DecodedSymbols(decoded.symbols, decoded.strain, decoded.periods,
                             decoded.reference_periods, conf)
    periods = decision_status(periods, decoded.symbols, conf, protocol.uncertain_below,
                              first, window_status=not dec.decides_from_events)
    return periods, decoded


def decode_text(protocol: Protocol, symbols: np.ndarray,
                strain: np.ndarray | None = None) -> str:
    """Text of decoded symbols; a character with an erased symbol becomes ``?`` unless its
    codec can correct erasures (repetition, Hamming layers: :mod:`hgchan.encoding.layers`).
    A codec whose last layer decodes soft (``letters+conv:soft``) decodes from the
    decoder's strain estimates ``strain`` (one per symbol, ``nan`` erased) instead."""
    from hgchan.encoding import decode_groups
    from hgchan.encoding.layers import fractional_levels

    levels = None if strain is None else fractional_levels(strain, protocol.levels)
    codec = protocol.codec_instance
    return codec.finish("".join(decode_groups(codec, np.asarray(symbols), levels=levels,
                                              raw=True)))


def coupling_used(scene: Scene, model: str) -> tuple[str, float, str]:
    """The coupling the channel ``model`` actually uses: ``(kind, value, text)``.

    The reduced model couples the gels through the scene's ``Q`` (kind ``"Q"``). The full
    model ignores ``Q``: it couples through diffusion in the resolved water, D_w =
    ell^2/(delta Da), whose reduced-model equivalent is the physical coupling
    ``ell/(delta Da)`` (kind ``"physical"``).

    >>> from hgchan.scenes import Scene
    >>> coupling_used(Scene(Q=40.0), "full")[:2]
    ('physical', 200.0)
    >>> coupling_used(Scene(Q=40.0), "reduced")[2]
    'Q = 40'
    """
    if model == "full":
        q = scene.physical_coupling
        text = f"water diffusion, physical Q = ell/(delta Da) = {q:g}"
        if scene.Q is not None and scene.Q != q:
            text += f"; the scene's Q = {scene.Q:g} is not used"
        return "physical", q, text
    return "Q", scene.coupling, f"Q = {scene.coupling:g}"


def coupling_record(scene: Scene, model: str) -> dict[str, Any]:
    """The ``--json`` fields of :func:`coupling_used`: ``coupling_Q`` (null on the full
    model, which does not use Q) and ``coupling`` (kind, value, description)."""
    kind, value, text = coupling_used(scene, model)
    return {"coupling_Q": value if kind == "Q" else None,
            "coupling": {"kind": kind, "value": value, "description": text}}


def _formula_period(scene: Scene, protocol: Protocol, strain: float, model: str) -> float:
    """Strong-coupling period at one strain, nan where the formula does not apply: the
    paper's formula for the reduced model; for the full model, whose water gap stores the
    species, the storage weighting (docs/design.md §5.7)."""
    from hgchan.decoder import FormulaDecoder
    from hgchan.physics.periods import strong_coupling_period

    try:
        if model == "full":
            return strong_coupling_period(
                strain, A=scene.A, B=scene.B, Y_star=scene.Y_star, Phi_inf=scene.Phi_inf,
                m=scene.m, weighting="storage", kappa1=scene.kappa1, kappa2=scene.kappa2,
                rate_law=scene.rate_law, ell=scene.ell)
        return FormulaDecoder(scene, protocol).period_of_strain(strain)
    except InputError:
        return float("nan")


SYNCS = ("known", "preamble")
#: the flag rules of :meth:`Transmission.flags` (``--flags``)
FLAG_RULES = ("status", "posterior")


def check_sync_clock(clock_error: float, clock_drift: float = 0.0, *,
                     field: str = "clock_error", drift_field: str = "clock_drift") -> None:
    """Under preamble sync the sender's clock error, at the start and at the end
    (``clock_error + clock_drift``), must lie within what the slot search covers
    (:data:`hgchan.receiver.sync.CLOCK_RANGE`), else :class:`InputError` naming the field:
    a clock outside it would be refused by the search at best, and at worst matched to
    a wrong frame."""
    from hgchan.receiver.sync import CLOCK_RANGE

    if not abs(clock_error) <= CLOCK_RANGE:
        raise InputError(field, clock_error, f"preamble sync finds slots of (1 +- "
                         f"{CLOCK_RANGE:g}) dtau: a clock error beyond {CLOCK_RANGE:g} is "
                         "outside its search")
    if not abs(clock_error + clock_drift) <= CLOCK_RANGE:
        raise InputError(drift_field, clock_drift, f"clock_error + clock_drift = "
                         f"{clock_error + clock_drift:g} (the clock error at the end) is "
                         f"beyond what preamble sync searches (+-{CLOCK_RANGE:g})")


def sender_schedule(schedule: StrainSchedule, *, start_offset: float = 0.0,
                    clock_error: float = 0.0, silence: float = 0.0,
                    clock_drift: float = 0.0, strain_jitter: float = 0.0,
                    seed: int = 0) -> StrainSchedule:
    r"""The schedule the sender actually plays: its clock runs slow by
    :math:`c(s) = c_0 + d\,s/S` at nominal time :math:`s` of the schedule's duration
    :math:`S` (``clock_error`` :math:`c_0`, ``clock_drift`` :math:`d`; a slot lasts
    ``(1 + c) dtau``, so nominal time :math:`s` is played at
    :math:`(1 + c_0) s + d s^2 / 2S`); each slot's strain is its level plus Gaussian
    noise of std ``strain_jitter`` (seeded by ``seed``, clipped to [0, 1)); and it starts
    after ``start_offset + silence`` tau held at the first level (silence). Unchanged when
    all are zero."""
    lead = float(start_offset) + float(silence)
    if lead < 0:
        raise InputError("start_offset", start_offset, "must be non-negative")
    if not -0.1 < clock_error < 0.1:
        raise InputError("clock_error", clock_error, "must lie in (-0.1, 0.1)")
    if not -0.1 < clock_error + clock_drift < 0.1:
        raise InputError("clock_drift", clock_drift, "clock_error + clock_drift must lie "
                         "in (-0.1, 0.1)")
    if not 0 <= strain_jitter <= 0.1:
        raise InputError("strain_jitter", strain_jitter, "must lie in [0, 0.1]")
    levels = schedule.levels
    if strain_jitter > 0:
        rng = np.random.default_rng([int(seed), 0x5354])  # its own stream of the seed
        levels = np.clip(levels + strain_jitter * rng.standard_normal(levels.size), 0.0,
                         np.nextafter(1.0, 0.0))
    if lead == 0 and clock_error == 0 and clock_drift == 0 and strain_jitter == 0:
        return schedule
    s = schedule.switch_times
    times = lead + (1.0 + clock_error) * s + clock_drift * s**2 / (2.0 * s[-1])
    guard = schedule.guard * (1 + clock_error + clock_drift / 2)  # the mean slot's
    if lead == 0:
        return StrainSchedule(times, levels, schedule.symbols, schedule.preamble, guard)
    return StrainSchedule(np.r_[0.0, times], np.r_[levels[0], levels],
                          np.r_[schedule.symbols[0], schedule.symbols],
                          schedule.preamble + 1, guard)


def carried_texts(protocol: Protocol, texts: Sequence[str]) -> tuple[list[str], list[str]]:
    """The texts the protocol's codec carries for ``texts`` (what an ideal channel returns:
    the letters codec upper-cases, ``"prr"`` -> ``"PRR"``), and a warning for each that
    differs: the carried text is the one a decoding is compared with (two-gel
    :func:`send`, :func:`hgchan.network.link.send_network`).

    >>> from hgchan.protocols import load_protocol
    >>> carried_texts(load_protocol("paper-ternary"), ["prr", "OK"])
    (['PRR', 'OK'], ["the letters codec carries 'PRR' for 'prr': that is the text compared"])
    """
    carried = [protocol.codec_instance.carried(t) for t in texts]
    notes = [f"the {protocol.codec} codec carries {c!r} for {t!r}: that is the text compared"
             for t, c in zip(texts, carried) if c != t]
    return carried, notes


def send(text: str, scene: Scene, protocol: Protocol, *, decoder: str = "formula",
         receiver: str = "zero-crossing", receiver_options: dict[str, Any] | None = None,
         model: str | None = None, settle_periods: int = 1, **channel_options: Any
         ) -> Transmission:
    """Send ``text`` through the channel of ``scene`` with ``protocol`` and decode it
    (arguments as for :func:`send_symbols`)."""
    t0 = time.perf_counter()
    symbols = protocol.encode(text)
    tx = send_symbols(symbols, scene, protocol, decoder=decoder, receiver=receiver,
                      receiver_options=receiver_options, model=model,
                      settle_periods=settle_periods, **channel_options)
    (carried,), notes = carried_texts(protocol, [text])
    tx.warnings[:0] = notes
    tx.text = carried
    tx.decoded_text = decode_text(protocol, tx.decoded.symbols, tx.decoded.strain)
    tx.timings["total"] = time.perf_counter() - t0
    return tx


def send_symbols(symbols: Any, scene: Scene, protocol: Protocol, *, decoder: str = "formula",
                 receiver: str = "zero-crossing",
                 receiver_options: dict[str, Any] | None = None,
                 model: str | None = None, settle_periods: int = 1,
                 noise_seed: int | None = None, sync: str = "known",
                 sender: dict[str, float] | None = None,
                 **channel_options: Any) -> Transmission:
    """Send a symbol stream (no text codec) and decode it: what sweeps call.

    Args:
        symbols: integers in ``[0, protocol.radix)``.
        decoder: registered decoder name (:func:`hgchan.decoder.decoder_names`).
        receiver: registered receiver name (:func:`hgchan.receiver.receiver_names`).
        receiver_options: keyword options of that receiver (``settle_periods`` is given
            by the argument of that name).
        settle_periods: leading periods of each window the receiver leaves out.
        noise_seed: seed of the measurement and chemical noise (default: the scene's
            ``seed``); sweeps give every message its own.
        sync: ``"known"`` (the receiver knows the frame start and clock) or
            ``"preamble"`` (it finds them from the preamble: :mod:`hgchan.receiver.sync`;
            the preamble is sent then even if the decoder does not need it).
        sender: imperfections of the sender, keywords of :func:`sender_schedule`
            (``start_offset``, ``clock_error``, ``clock_drift``, ``strain_jitter``,
            ``silence``); the scene's fields of those names are the defaults.
        channel_options: passed to the channel model (``rtol``, ``atol``, ...).
    """
    from hgchan.channel import channel_for
    from hgchan.receiver.sensor import Sensor, aliasing_warning, check_frame_interval

    check_frame_interval(scene.frame_interval, protocol.dtau)
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    if noise_seed is not None and scene.chemical_noise and noise_seed != scene.seed:
        scene = scene.replace(seed=int(noise_seed))  # the chemical noise follows it too
    symbols = np.asarray(symbols, dtype=int)
    timing = {k: float(getattr(scene, k)) for k in ("start_offset", "clock_error",
                                                      "clock_drift", "strain_jitter")
              if getattr(scene, k, 0.0)}
    sender = {**timing, **(sender or {})} or None  # the scene's sender timing, then the call's
    dec = make_decoder(decoder, scene, protocol)
    rx = make_receiver(receiver, settle_periods=settle_periods, **(receiver_options or {}))
    if sync not in SYNCS:
        raise InputError("sync", sync, f"must be one of {', '.join(SYNCS)}")
    preamble = dec.preamble_symbols() if (dec.needs_preamble or sync == "preamble") else []
    if sync == "preamble":
        from hgchan.receiver.sync import MAX_OFFSET_SLOTS, check_sync_preamble

        check_sync_preamble(preamble, protocol.radix)
        lead = float((sender or {}).get("start_offset", 0.0)) + float(
            (sender or {}).get("silence", 0.0))
        bound = MAX_OFFSET_SLOTS * (protocol.dtau + protocol.guard)
        if lead > bound:
            raise InputError("start_offset", lead, f"beyond what the preamble search covers "
                             f"({MAX_OFFSET_SLOTS:g} slots = {bound:g} tau)")
        check_sync_clock(float((sender or {}).get("clock_error", 0.0)),
                         float((sender or {}).get("clock_drift", 0.0)))
    tail = [int(b) for b in dec.tail_symbols()]
    schedule = transmit(np.r_[symbols, np.asarray(tail, dtype=int)], protocol.levels,
                        protocol.dtau, guard=protocol.guard, preamble=preamble)
    played = sender_schedule(schedule, **(sender or {}),
                             seed=scene.seed if noise_seed is None else int(noise_seed))
    from hgchan import budget

    budget.check_receiver(receiver, played.duration, speed=budget.scene_speed(scene))
    channel = channel_for(scene, model, **channel_options)
    if "record" not in channel_options and hasattr(channel, "keep_for_receiver"):
        channel.keep_for_receiver(played.duration)  # a long run: what the receiver needs
    timings["encode"] = time.perf_counter() - t0

    t1 = time.perf_counter()
    trace = channel.transmit(played)
    timings["channel"] = time.perf_counter() - t1

    t2 = time.perf_counter()
    seed = scene.seed if noise_seed is None else noise_seed
    observed = Sensor.of_scene(scene, seed).observe(trace.t, trace.receiver_width)
    windows = schedule.windows()
    frame, sync_failed = None, ""
    if sync == "preamble":
        from hgchan.receiver.sync import SyncError

        try:
            windows, frame = synchronised_windows(observed, schedule, preamble, protocol)
        except SyncError as err:  # no frame: nothing is decoded, and it says so
            frame, sync_failed = err.frame, str(err)
    periods = rx.receive(*observed, windows)
    timings["receive"] = time.perf_counter() - t2

    t3 = time.perf_counter()
    if tail:
        decoded = dec.decode(periods, schedule.preamble, len(tail))
    else:
        decoded = dec.decode(periods, schedule.preamble)
    if sync_failed:
        decoded = erased(decoded)
    periods, decoded = judged(dec, periods, decoded, protocol, schedule.preamble)
    timings["decode"] = time.perf_counter() - t3
    timings["total"] = time.perf_counter() - t0

    warnings = dec.warnings(decoded)
    if sync_failed:
        warnings.append(f"sync failed, every symbol erased: {sync_failed}")
    from hgchan.decoder.base import LEVEL_SEPARATION, level_separation

    gap = level_separation(decoded.reference_periods)
    if gap < LEVEL_SEPARATION:
        warnings.append(f"two levels' reference periods are {gap:.2%} apart in log T: the "
                        "receiver cannot tell them apart, and every decision is uncertain "
                        "(the message does not reach it)")
    longest = _formula_period(scene, protocol, protocol.levels[0], channel.name)
    if np.isfinite(longest) and protocol.dtau < 2 * longest:
        warnings.append(
            f"dtau = {protocol.dtau:g} is shorter than about two periods "
            f"(T ~ {longest:.3g} at E = {protocol.levels[0]:g}"
            f"{', full model, storage weighting' if channel.name == 'full' else ''}): "
            "expect symbol errors")
    if scene.frame_interval > 0:
        level_periods = [_formula_period(scene, protocol, float(e), channel.name)
                         for e in protocol.levels]
        warnings += aliasing_warning(scene, min(
            (T for T in level_periods if np.isfinite(T)), default=float("nan")))
    return Transmission(text="", decoded_text="", scene=scene, protocol=protocol,
                        decoder=decoder, schedule=schedule, trace=trace, observed=observed,
                        window_periods=periods, decoded=decoded, timings=timings,
                        warnings=warnings, receiver=receiver, frame=frame, tail=len(tail))
