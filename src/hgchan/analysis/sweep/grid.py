"""The grid of a sweep: its axes ``FIELD=VALUES`` and their grammar (:func:`parse_grid`).

A *grid* is one or more axes ``FIELD=VALUES``; a *cell* is one point of their Cartesian
product (:mod:`~hgchan.analysis.sweep.tasks`). FIELD is a scene or protocol field, or one
of the run settings of :data:`~hgchan.analysis.sweep.settings.SETTING_AXES`.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass
from typing import Any, Iterable

import numpy as np

from hgchan.analysis.sweep.settings import SETTING_AXES, check_setting
from hgchan.errors import InputError

__all__ = ["DEFAULT_GRID", "MAX_GRID_CELLS", "GridAxis", "parse_grid"]


#: the grid of ``hgchan sweep`` without ``--grid``: coupling from far too weak to strong
#: against symbol durations from under one period (T = 56.6 tau at E = 0) to the paper's 250.
#: Measured at paper-send-signal / paper-ternary (formula decoder, rtol 1e-5, 200 symbols
#: per cell, no noise; 65 cells in 22 s on 2 cores):
#:
#: - Q >= 0.03: SER 0.69-0.80 at dtau 50, 0.24-0.35 at 75, 0.04-0.11 at 100 (all erasures:
#:   too few crossings per window), 0 of 200 at 150 and 250 - the same for every Q up to 1000;
#: - Q <= 0.01: SER 0.29-0.99 at every dtau, wrong symbols rather than erasures (the gels
#:   do not lock, the receiver's period is its own);
#:
#: so errors concentrate at weak coupling and short dtau, with the edge at Q ~ 0.01-0.03 and
#: dtau ~ 100-150. Measurement noise is left off: sigma = 0.02 of the swing changed nothing
#: at 100 symbols, 0.05 raised SER to 0.3-0.6 everywhere (dtau 250, Q = 40 included) and
#: hid the transition. dtau = 25 (the issue's example) erases every window.
DEFAULT_GRID = ("Q=logspace(-3,3,13)", "dtau=50,75,100,150,250")


#: the most cells a grid may have: at >= 0.1 s a cell, 10^5 cells are hours of work;
#: split a larger study into several sweeps (they can share one results file)
MAX_GRID_CELLS = 100_000


_CALL = re.compile(r"^\s*(logspace|linspace)\s*\((.*)\)\s*$")


@dataclass(frozen=True)
class GridAxis:
    """One axis of a sweep grid: a scene or protocol field and its values.

    Attributes:
        name: the field as written (``"Q"``, ``"protocol.name"``): the column name in results.
        target: ``"scene"`` or ``"protocol"``.
        key: the bare field name.
        values: the values, in the order given.
        item: the ``--grid`` text this axis came from (named in errors).
    """

    name: str
    target: str
    key: str
    values: tuple[Any, ...]
    item: str

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "target": self.target, "key": self.key,
                "values": list(self.values), "item": self.item}


def _split_top_level(text: str) -> list[str]:
    """Split at commas outside brackets and quotes."""
    parts, depth, quote, start = [], 0, "", 0
    for i, ch in enumerate(text):
        if quote:
            if ch == quote:
                quote = ""
        elif ch in "\"'":
            quote = ch
        elif ch in "[{(":
            depth += 1
        elif ch in "]})":
            depth -= 1
        elif ch == "," and depth == 0:
            parts.append(text[start:i])
            start = i + 1
    parts.append(text[start:])
    return [p.strip() for p in parts]


def _parse_values(item: str, raw: str) -> tuple[Any, ...]:
    from hgchan._toml import parse_value

    raw = raw.strip()
    if not raw:
        raise InputError("grid", item, "has no values after '='")
    call = _CALL.match(raw)
    if call:
        func, args = call.groups()
        parts = _split_top_level(args)
        if len(parts) != 3:
            raise InputError("grid", item, f"{func} takes three arguments: {func}(a, b, n)")
        try:
            a, b = float(parts[0]), float(parts[1])
            n = int(parts[2])
        except ValueError:
            raise InputError("grid", item, f"{func}(a, b, n) needs numbers a, b and an "
                             "integer n") from None
        if not (math.isfinite(a) and math.isfinite(b)) or n < 1:
            raise InputError("grid", item, f"{func}(a, b, n) needs finite a, b and n >= 1")
        if n > MAX_GRID_CELLS:
            raise InputError("grid", item, f"has {n} values, more than the limit of "
                             f"{MAX_GRID_CELLS} cells of a grid")
        if func == "logspace" and max(abs(a), abs(b)) > 300:
            raise InputError("grid", item, "logspace(a, b, n) needs exponents a, b within "
                             "+-300 (10**a must be a finite double)")
        points = np.linspace(a, b, n)
        values = 10.0 ** points if func == "logspace" else points
        return tuple(float(v) for v in values)
    values = []
    for part in _split_top_level(raw):
        if not part:
            raise InputError("grid", item, "has an empty value in its comma list")
        values.append(parse_value(part))
    return tuple(values)


def _resolve_field(item: str, key: str) -> tuple[str, str]:
    from hgchan.protocols import Protocol
    from hgchan.scenes import Scene

    scene_keys, protocol_keys = list(Scene.model_fields), list(Protocol.model_fields)
    target, _, bare = key.rpartition(".")
    if (target in ("", "settings")) and bare in SETTING_AXES:
        return "settings", bare
    if target == "scene" and bare in scene_keys:
        return "scene", bare
    if target == "protocol" and bare in protocol_keys:
        return "protocol", bare
    if not target and key in scene_keys:
        return "scene", key
    if not target and key in protocol_keys:
        return "protocol", key
    raise InputError("grid", item, f"unknown field {key!r}; scene fields: "
                     f"{', '.join(scene_keys)}; protocol fields: {', '.join(protocol_keys)}; "
                     f"settings: {', '.join(SETTING_AXES)}")


def parse_grid(items: Iterable[str]) -> list[GridAxis]:
    """``["Q=logspace(-3,3,13)", "dtau=25,50"]`` -> grid axes.

    Grammar of one item: ``FIELD=VALUES``; FIELD is a scene or protocol field as in
    ``--set`` (``scene.``/``protocol.`` prefix to disambiguate); VALUES is
    ``logspace(a,b,n)`` (``10**linspace(a,b,n)``), ``linspace(a,b,n)``, or a comma list of
    TOML literals (``25,50,100``; ``[0,0.2],[0,0.3]``; ``"a","b"``).

    Raises:
        InputError: naming the grid item, for a bad item, an unknown field or a repeated one,
            or naming the grid, for more than :data:`MAX_GRID_CELLS` cells.
    """
    axes: list[GridAxis] = []
    cells = 1
    for item in items:
        if not isinstance(item, str):
            raise InputError("grid", item, "must be a string FIELD=VALUES")
        key, sep, raw = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise InputError("grid", item, "expected FIELD=VALUES, e.g. Q=logspace(-3,3,13)")
        target, bare = _resolve_field(item, key)
        if any(a.target == target and a.key == bare for a in axes):
            raise InputError("grid", item, f"field {key!r} appears twice in the grid")
        values = _parse_values(item, raw)
        if target == "settings":
            for value in values:
                _check_setting(item, bare, value)
        if len(set(map(_canon, values))) != len(values):
            raise InputError("grid", item, "has repeated values")
        axes.append(GridAxis(key, target, bare, values, item))
        cells *= len(values)
        if cells > MAX_GRID_CELLS:
            raise InputError("grid", " ".join(a.item for a in axes),
                             f"has {cells} cells, more than the limit of {MAX_GRID_CELLS}; "
                             "split it into several sweeps (they may share one results "
                             "file)")
    return axes


def _check_setting(item: str, key: str, value: Any) -> None:
    """An :class:`InputError` naming the grid item and the value unless ``value`` is a
    valid setting ``key`` (a registered receiver or decoder name, a sync mode)."""
    try:
        check_setting(key, value)
    except InputError as err:
        raise InputError("grid", item, f"{key} {value!r}: {err.message}") from None


def _canon(value: Any) -> str:
    return json.dumps(value, sort_keys=True)
