r"""Protocols side by side on one scene (``hgchan compare-protocols``).

Each protocol sends the same kind of random text (uniform over the characters its codec
carries: space and A-Z for letter codecs, printable ASCII for byte codecs) through
:func:`hgchan.link.send_symbols`, in messages of about ``batch`` channel symbols, until
``symbols`` channel symbols are sent. Per protocol:

- channel SER (symbol errors over the channel symbols, erasures count) with its interval;
- character error rate (CER) after decoding, with its interval: a coded protocol's
  corrections show up here; decoding gives erasures to the codecs that use them
  (:func:`hgchan.encoding.decode_groups`);
- time per character: ``symbols per character x (dtau + guard)`` plus the calibration
  preamble (with the calibrated decoder) shared among the characters of a message;
- information rate: ``log2(values per character)`` bits (4.75 for letters, 8 for bytes)
  per character over the time per character, and the *goodput*: that rate times
  ``1 - CER`` (bits of characters that arrived right).

The random streams come from :func:`hgchan.analysis.sweep.cell_rng` seeded with the base
seed and the protocol's name and decoder, so each row is reproducible on its own.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from hgchan.errors import InputError

if TYPE_CHECKING:
    from hgchan.protocols import Protocol
    from hgchan.scenes import Scene

__all__ = ["ProtocolComparison", "compare_protocol", "parse_protocol_spec"]

PRINTABLE = "".join(chr(c) for c in range(32, 127))


@dataclass
class ProtocolComparison:
    """One row of ``hgchan compare-protocols``."""

    protocol: str
    decoder: str
    codec: str
    radix: int
    dtau: float
    guard: float
    symbols_per_char: int
    symbols: int
    symbol_errors: int
    ser: float
    ser_low: float
    ser_high: float
    chars: int
    char_errors: int
    cer: float
    cer_low: float
    cer_high: float
    tau_per_char: float
    bits_per_char: float
    info_rate: float
    goodput: float
    wall_time: float

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def parse_protocol_spec(spec: str, default_decoder: str) -> tuple[str, str]:
    """``NAME[@DECODER]`` -> (name, decoder)."""
    name, sep, decoder = spec.rpartition("@") if "@" in spec else (spec, "", "")
    decoder = decoder if sep else default_decoder
    from hgchan.decoder import decoder_names

    if decoder not in decoder_names():
        raise InputError("protocol", spec,
                         f"decoder after '@' must be one of {', '.join(decoder_names())}")
    if not name:
        raise InputError("protocol", spec, "is empty")
    return name, decoder


def _alphabet(protocol: Protocol) -> str:
    from hgchan.encoding.letters import VALUE_LETTERS, LetterCodec

    codec = protocol.codec_instance
    base = getattr(codec, "inner", type(codec))
    return VALUE_LETTERS if issubclass(base, LetterCodec) else PRINTABLE


def compare_protocol(scene: Scene, protocol: Protocol, *, decoder: str = "formula",
                     symbols: int = 300, batch: int = 60, seed: int = 0, rtol: float = 1e-5,
                     ci: str = "wilson") -> ProtocolComparison:
    """Send random text with ``protocol`` until ``symbols`` channel symbols (module
    docstring) and measure SER, CER and rates."""
    from hgchan.analysis.statistics import binomial_interval
    from hgchan.analysis.sweep import cell_rng
    from hgchan.encoding import decode_groups
    from hgchan.encoding.layers import fractional_levels
    from hgchan.link import send_symbols

    from hgchan.errors import checked
    from hgchan.numeric import MAX_SYMBOLS

    checked("symbols", symbols, low=1, high=MAX_SYMBOLS, integer=True)
    if batch < 1:
        raise InputError("batch", batch, "must be at least 1")
    t0 = time.perf_counter()
    codec = protocol.codec_instance
    n = codec.digits_per_char
    alphabet = _alphabet(protocol)
    chars_total = max(1, math.ceil(symbols / n))
    per_message = max(1, batch // n)
    rng = cell_rng(seed, f"compare:{protocol.name}:{decoder}")
    sym_sent = sym_err = ch_sent = ch_err = messages = 0
    while ch_sent < chars_total:
        k = min(per_message, chars_total - ch_sent)
        text = "".join(alphabet[i] for i in rng.integers(0, len(alphabet), k))
        sent = protocol.encode(text)
        tx = send_symbols(sent, scene, protocol, decoder=decoder,
                          noise_seed=int(rng.integers(0, 2**32)), rtol=rtol,
                          atol=rtol * 1e-3)
        got = tx.decoded.symbols
        sym_sent += sent.size
        sym_err += int(np.sum(got != sent))
        decoded = decode_groups(codec, got, levels=fractional_levels(
            tx.decoded.strain, protocol.levels))
        expected = [codec.decode(sent[j * n:(j + 1) * n]) for j in range(k)]
        ch_sent += k
        ch_err += sum(a != b for a, b in zip(decoded, expected))
        messages += 1
    slot = protocol.dtau + protocol.guard
    preamble = len(protocol.preamble_symbols) if decoder == "calibrated" else 0
    tau_per_char = n * slot + preamble * slot * messages / ch_sent
    bits_per_char = math.log2(codec.values_per_char)
    ser = binomial_interval(sym_err, sym_sent, ci)
    cer = binomial_interval(ch_err, ch_sent, ci)
    rate = bits_per_char / tau_per_char
    return ProtocolComparison(
        protocol=protocol.name, decoder=decoder, codec=protocol.codec, radix=protocol.radix,
        dtau=protocol.dtau, guard=protocol.guard, symbols_per_char=n, symbols=sym_sent,
        symbol_errors=sym_err, ser=ser.estimate, ser_low=ser.low, ser_high=ser.high,
        chars=ch_sent, char_errors=ch_err, cer=cer.estimate, cer_low=cer.low,
        cer_high=cer.high, tau_per_char=tau_per_char, bits_per_char=bits_per_char,
        info_rate=rate, goodput=rate * (1 - cer.estimate),
        wall_time=time.perf_counter() - t0)
