"""Protocols: how text is sent through the channel, as a validated, frozen config.

A :class:`Protocol` names the codec (text -> symbols), the radix M, the strain level
:math:`E_d` that carries each symbol value, the symbol duration :math:`\\Delta\\tau`, the guard
time and the calibration preamble. Protocols live in TOML files, one each; the builtin ones
ship in the repository's ``protocols/`` directory (``hgchan/_protocols`` in a wheel).

The ``codec`` field is a *codec spec*: a base codec (``letters``, ``bytes``) followed by
the layers applied to each character's digits, in order, joined by ``+``: ``"letters"``,
``"letters+gray"`` (radix a power of two), ``"letters+repeat3"``, ``"bytes+hamming74"``
(radix 2), ``"letters+gray+repeat3"``. Names come from the registries
(:func:`hgchan.encoding.registered_codecs`, :func:`hgchan.encoding.layer_names`); an unknown
one is a one-line error on ``codec`` naming the value and the known names. The decoder is
not part of the protocol: it is chosen by name when sending
(:func:`hgchan.decoder.decoder_names`; ``NAME@DECODER`` in ``compare-protocols``)::

    p = load_protocol("paper-ternary")
    p.encode("PRR")                         # array([1, 2, 1, 2, 0, 0, 2, 0, 0])
    load_protocol("binary", {"dtau": 400.0})
    print(protocol_to_toml(p))              # a file a user can copy and edit
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any, Sequence

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, PrivateAttr, ValidationInfo, field_validator
from pydantic_core import PydanticCustomError

from hgchan._toml import read_toml
from hgchan.builtin import builtin_dir, builtin_paths
from hgchan.encoding import Codec, check_codec_spec, get_codec
from hgchan.errors import InputError, from_validation

#: largest strain a protocol may use: E = 1 would compress gel 2 to zero width
#: (docs/design.md §5.3)
MAX_STRAIN = 1.0


def _invalid(kind: str, message: str) -> PydanticCustomError:
    """A validation error whose text is exactly ``message`` (no "Value error, " prefix)."""
    return PydanticCustomError(kind, message.replace("{", "(").replace("}", ")"))


class Protocol(BaseModel):
    """How text is sent: codec, radix, strain levels, symbol timing and preamble.

    Frozen and strict about keys: an unknown key (a typo in a protocol file) is an error.
    Symbol value ``d`` is sent by holding the sender gel at strain ``levels[d]`` for one slot
    of ``dtau + guard``; the receiver measures in the last ``dtau`` of each slot.
    """

    model_config = ConfigDict(extra="forbid", frozen=True, title="protocol")

    name: str = Field(
        "custom", min_length=1,
        description="identifier of the protocol, as given to load_protocol [dimensionless]")
    description: str = Field(
        "", description="what the protocol is for, one line [dimensionless]")
    codec: str = Field(
        "letters",
        description="codec that turns text into symbols: a base codec (letters, bytes) then "
                    "'+'-joined layers applied in order (gray, differential, repeat<n>, "
                    "hamming74), e.g. letters+gray+repeat3; see hgchan.encoding "
                    "[dimensionless]")
    radix: int = Field(
        ..., ge=2, le=36,
        description="M, the number of symbol values [dimensionless]")
    levels: list[float] = Field(
        ...,
        description="strain E_d of the sender gel for each symbol value d, strictly increasing, "
                    "each in [0, 1) [dimensionless]")
    dtau: float = Field(
        250.0, ge=1e-3, le=1e6, allow_inf_nan=False,
        description="symbol duration: the measured part of each slot, from 1e-3 to 1e6 "
                    "[tau, units of t_react]")
    guard: float = Field(
        0.0, ge=0, le=1e6, allow_inf_nan=False,
        description="extra settling time at the start of each slot, not measured "
                    "[tau, units of t_react]")
    preamble: list[int] | None = Field(
        None,
        description="known symbols sent before the message for the calibrated decoder; "
                    "omitted means 0, 1, ..., M-1 [dimensionless]")
    uncertain_below: float = Field(
        0.2, gt=0, lt=1, allow_inf_nan=False,
        description="a decision whose confidence (posterior or geometric margin, in [0, 1]; "
                    "hgchan.decoder.base) is below this is flagged 'uncertain'; in (0, 1), "
                    "0.2 calibrated at dtau 60 with 10 % noise (crossing-times/viterbi: 53 "
                    "of 58 wrong decisions flagged) [dimensionless]")

    _codec: Codec = PrivateAttr()

    @field_validator("codec")
    @classmethod
    def _known_codec(cls, codec: str) -> str:
        try:
            check_codec_spec(codec)
        except InputError as err:
            head, _, tail = err.message.partition("; ")
            raise _invalid("unknown_codec", f"{head} {codec!r}; {tail}") from None
        return codec

    @field_validator("levels")
    @classmethod
    def _valid_levels(cls, levels: list[float], info: ValidationInfo) -> list[float]:
        radix = info.data.get("radix")
        if radix is not None and len(levels) != radix:
            raise _invalid("levels_count",
                           f"expected {radix} levels, one per symbol value (radix = {radix}), "
                           f"got {len(levels)}")
        for i, level in enumerate(levels):
            if not 0.0 <= level < MAX_STRAIN:
                why = ("E = 1 would compress the sender gel to zero width" if level >= 0
                       else "a strain is a compression of the sender gel, E >= 0"
                       if level < 0 else "a strain is a number")
                raise _invalid("level_range",
                               f"levels[{i}] = {level!r} must lie in [0, 1): {why}")
        for i in range(1, len(levels)):
            if not levels[i] > levels[i - 1]:
                raise _invalid("levels_order",
                               f"levels must be strictly increasing (levels[{i}] = "
                               f"{levels[i]!r} <= levels[{i - 1}] = {levels[i - 1]!r})")
        return levels

    @field_validator("preamble")
    @classmethod
    def _valid_preamble(cls, preamble: list[int] | None,
                        info: ValidationInfo) -> list[int] | None:
        radix = info.data.get("radix")
        if preamble is None or radix is None:
            return preamble
        for k, symbol in enumerate(preamble):
            if not 0 <= symbol < radix:
                raise _invalid("preamble_range",
                               f"preamble[{k}] = {symbol!r} must lie in [0, {radix}) "
                               f"for radix {radix}")
        return preamble

    def model_post_init(self, __context: Any) -> None:
        self._codec = get_codec(self.codec, self.radix)

    def __hash__(self) -> int:
        # pydantic's frozen hash fails on the list fields; hash them as tuples
        return hash(tuple(tuple(v) if isinstance(v, list) else v
                          for v in (getattr(self, k) for k in type(self).model_fields)))

    @property
    def codec_instance(self) -> Codec:
        """The codec named by :attr:`codec`, built once for :attr:`radix`."""
        return self._codec

    @property
    def preamble_symbols(self) -> list[int]:
        """The preamble actually sent: :attr:`preamble`, or ``0 .. radix-1`` when unset."""
        return list(range(self.radix)) if self.preamble is None else list(self.preamble)

    @property
    def bits_per_symbol(self) -> float:
        """Information per symbol at most, ``log2(radix)`` bits."""
        return math.log2(self.radix)

    def encode(self, text: str) -> np.ndarray:
        """Text -> message symbols (int64, in ``[0, radix)``), without the preamble."""
        return self._codec.encode(text)

    def decode(self, symbols: Sequence[int] | np.ndarray) -> str:
        """Message symbols (preamble removed) -> text."""
        return self._codec.decode(symbols)

    def replace(self, **changes: Any) -> Protocol:
        """A validated copy with some fields changed (as :meth:`hgchan.scenes.Scene.replace`:
        a bad value raises :class:`~hgchan.errors.InvalidFields`)."""
        return validated({**self.model_dump(), **changes}, changes)


# --- files -------------------------------------------------------------------------------

def builtin_protocol_dir() -> Path:
    """Directory of the builtin protocol files.

    ``hgchan/_protocols`` inside an installed wheel, else the repository's top-level
    ``protocols/`` (source checkout or editable install).
    """
    return builtin_dir("protocols")


def _builtin_files() -> dict[str, Path]:
    return builtin_paths("protocols")


def list_protocols() -> list[Protocol]:
    """Every builtin protocol, sorted by name."""
    protocols = [_load_file(path) for path in _builtin_files().values()]
    return sorted(protocols, key=lambda p: p.name)


def _read_toml(path: Path) -> dict[str, Any]:
    return read_toml(path, "protocol")


def validated(data: dict[str, Any], given: Any = None) -> Protocol:
    """``Protocol.model_validate(data)``, pydantic's refusal turned into
    :class:`~hgchan.errors.InvalidFields` (:func:`hgchan.errors.from_validation`, as for
    scenes: the field, the value, one line each on the command line)."""
    from pydantic import ValidationError

    try:
        return Protocol.model_validate(data)
    except ValidationError as exc:
        raise from_validation(exc, given) from None


def _load_file(path: Path, overrides: dict[str, Any] | None = None) -> Protocol:
    data = _read_toml(path)
    if overrides:
        data = {**data, **overrides}
    return validated(data, overrides or data)


def load_protocol(name_or_path: str | Path,
                  overrides: dict[str, Any] | None = None) -> Protocol:
    """Load a protocol by builtin name (``"paper-ternary"``) or from a TOML file.

    Args:
        name_or_path: a path to an existing file, or anything ending in ``.toml`` (read as a
            path), else the name of a builtin protocol.
        overrides: field values merged on top of the file before validation (the CLI's
            ``--set key=value``, values already parsed).

    Raises:
        InputError: unknown builtin name, missing or unreadable file, or invalid TOML.
        hgchan.errors.InvalidFields: the values do not make a valid protocol (an
            ``InputError`` naming the first refused field and its value; ``.lines`` one
            line per refused field).
    """
    if overrides is not None and not isinstance(overrides, dict):
        raise InputError("overrides", overrides, "must be a dict of field values")
    path = Path(name_or_path)
    if path.is_file() or str(name_or_path).endswith(".toml"):
        return _load_file(path, overrides)
    builtin = _builtin_files()
    name = str(name_or_path)
    if name not in builtin:
        known = ", ".join(builtin) or "none found in " + str(builtin_protocol_dir())
        raise InputError("protocol", name, f"unknown protocol; known: {known}")
    return _load_file(builtin[name], overrides)


# --- writing -----------------------------------------------------------------------------

def _toml_value(value: Any) -> str:
    """One TOML value: the small subset a protocol needs (str, bool, int, float, lists)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        # JSON string escapes are valid TOML basic-string escapes; TOML also bans raw DEL
        return json.dumps(value, ensure_ascii=False).replace("\x7f", "\\u007f")
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise TypeError(f"cannot write {type(value).__name__} as TOML: {value!r}")


def protocol_to_toml(protocol: Protocol) -> str:
    """The protocol as a TOML file a user can copy and edit; loads back to an equal protocol.

    Each key has a ``# description [unit]`` comment above it. An unset preamble is written
    as a comment (TOML has no null), which loads back as unset.
    """
    lines = [f"# hgchan protocol {protocol.name!r}",
             "# load with load_protocol(<this file>); unknown keys are rejected", ""]
    for key, field in Protocol.model_fields.items():
        lines.append(f"# {field.description}")
        value = getattr(protocol, key)
        if key == "preamble" and value is None:
            lines.append(f"# {key} = {_toml_value(protocol.preamble_symbols)}")
        else:
            lines.append(f"{key} = {_toml_value(value)}")
        lines.append("")
    return "\n".join(lines)
