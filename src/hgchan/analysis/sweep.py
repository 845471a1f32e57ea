r"""Sweeps: symbol error rate over a grid of scene and protocol fields (``hgchan sweep``).

A *grid* is one or more axes ``FIELD=VALUES`` (:func:`parse_grid`); a *cell* is one point
of their Cartesian product. Each cell sends random symbol streams through
:func:`hgchan.link.send_symbols` (the whole pipeline, nothing re-implemented here) in
messages of ``batch`` symbols until the :class:`~hgchan.analysis.statistics.StoppingRule`
says stop, and tallies a :class:`~hgchan.analysis.statistics.SymbolTally`.

Reproducibility: a cell's random numbers come from
``numpy.random.default_rng(SeedSequence([seed, *sha256(cell_key)[:16]]))``, so a cell's
result depends only on the base seed, the run settings and its own grid values — not on the
order cells run in, on the number of workers or on the executor (local processes or Dask).
From that generator each message draws its symbols, then its measurement-noise seeds.

Setting axes: ``receiver``, ``sync`` and ``decoder`` may be grid axes too
(:data:`SETTING_AXES`; ``--grid receiver=zero-crossing,crossing-times``). They are part of
the cell key but not of its seed (``cell_key`` above is then the key of the scene and
protocol values alone, :attr:`CellTask.rng_key`): every receiver decodes the same messages,
and a ``zero-crossing`` cell has the counts of the grid without the axis. A cell the batch
path cannot send (another receiver, ``sync = "preamble"``:
:func:`hgchan.channel.batch.batch_unsupported`) goes through
:func:`hgchan.link.send_symbols` with that receiver and sync.

Chunks: a cell whose ``max_symbols`` exceeds :attr:`SweepSettings.chunk_symbols` (default
10^4, rounded down to whole messages) is split into chunks ``0..n-1`` of that many symbols.
Chunk ``i`` draws from the ``i``-th child of the cell's seed sequence (:func:`chunk_rng`,
``SeedSequence.spawn``), stops at its budget or at ``target_errors`` errors of its own, and
runs on any worker; the main process stores each chunk in its own transaction and, in the
same transaction, the cell once the stored chunks decide it: the first chunk ``k`` at which
the errors of chunks ``0..k`` reach the target, or the last chunk (:func:`chunk_decision`),
the counts of chunks ``0..k`` added in chunk order (:func:`merge_chunks`). So the table is
the same bit for bit whatever ran the chunks and in which order they finished; chunks
computed past ``k`` by idle workers are kept in the store but left out of the cell; an
interrupted sweep resumes without recomputing a stored chunk. Memory stays bounded: a
chunk keeps counts only (the batch path sends at most :data:`CALL_SYMBOLS` symbols per
compiled call), whatever the cell's budget, plus, for a whole cell or chunk 0, a sample of
its first windows (:class:`CellSample`, :attr:`SweepSettings.sample_windows`; stored with
the cell or chunk 0, for ``report``'s eye diagram and decision regions). A cell of one chunk is computed as before
(same generator, same run key).

Noise: where a cell's scene has ``measurement_noise > 0``, every message gets fresh noise
seeds, so a cell averages over as many noise realisations as it sends messages; with
``noise_seeds = K > 1`` each message is also decoded under K independent noise seeds (the
channel is run K times: :func:`~hgchan.link.send_symbols` has no way to re-observe one
trace).

Execution (:func:`run_sweep`): serially in this process (``workers = 1``), on local cores
(:class:`concurrent.futures.ProcessPoolExecutor`, spawned workers) or on a Dask cluster
(``scheduler = "tcp://host:port"``, or a ``distributed.Client``). Workers only compute; this
process writes each cell to the :class:`~hgchan.analysis.store.ResultStore` as soon as it
completes, in its own transaction. Cells already in the store for the same run key are
skipped, so rerunning an interrupted command resumes it.

Messages start from the scene's initial state (X = Y = 0), so the first window of each
message includes the start-up transient: the batch size is part of the protocol being
measured, and is part of the run key.
"""

from __future__ import annotations

import hashlib
import json
import math
import re
import struct
import time
from dataclasses import dataclass, field, replace
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, Callable, Iterable, Iterator

import numpy as np

from hgchan.analysis.statistics import SymbolTally
from hgchan.errors import InputError, checked

#: decoded value of a window without a period (= hgchan.decoder.ERASURE)
ERASURE = -1

if TYPE_CHECKING:
    from hgchan.analysis.store import ResultStore
    from hgchan.protocols import Protocol
    from hgchan.scenes import Scene

__all__ = ["DEFAULT_GRID", "MAX_GRID_CELLS", "SETTING_AXES", "CellGrid", "CellTask", "GridAxis",
           "CellSample", "SweepSettings", "SweepSummary", "cell_rng", "cell_tasks", "check_setting", "chunk_decision", "chunk_rng", "merge_chunks",
           "parse_grid", "run_cell", "run_key", "run_sweep", "summarize_cell"]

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

#: how long to wait for a Dask scheduler to answer
DASK_CONNECT_TIMEOUT = "20s"

#: the most cells a grid may have: at >= 0.1 s a cell, 10^5 cells are hours of work;
#: split a larger study into several sweeps (they can share one results file)
MAX_GRID_CELLS = 100_000
#: noise seeds a message may be decoded under (each decodes it once more)
MAX_NOISE_SEEDS = 10_000
#: grids up to this many cells are validated and ordered (longest cells first) before the
#: first cell runs; larger ones are validated cell by cell as they run, in grid order, so
#: the first cells are committed at once
EAGER_GRID_CELLS = 5_000

_CALL = re.compile(r"^\s*(logspace|linspace)\s*\((.*)\)\s*$")

#: grid axes that are run settings (:class:`SweepSettings` fields), not scene or protocol
#: fields: each cell of such an axis runs with that setting replaced. They are part of the
#: cell key (stored, shown in tables) but not of the cell's seed: cells that differ only in
#: them send the same messages (common random numbers), so ``receiver=zero-crossing`` on
#: a receiver axis gives the counts of the same grid without the axis
SETTING_AXES = ("receiver", "sync", "decoder")


# --------------------------------------------------------------------------- grid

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


def check_setting(key: str, value: Any) -> None:
    """Raise :class:`InputError` on ``key`` unless ``value`` is a valid run setting
    ``key`` of :data:`SETTING_AXES`.

    >>> check_setting("sync", "later")
    Traceback (most recent call last):
    ...
    hgchan.errors.InputError: sync: must be one of known, preamble (got 'later')
    """
    if key == "receiver":
        from hgchan.receiver import receiver_names

        if not isinstance(value, str) or value not in receiver_names():
            raise InputError("receiver", value,
                             f"unknown receiver; known: {', '.join(receiver_names())}")
    elif key == "sync":
        from hgchan.link import SYNCS

        if value not in SYNCS:
            raise InputError("sync", value, f"must be one of {', '.join(SYNCS)}")
    elif key == "decoder":
        from hgchan.decoder import check_decoder_name

        check_decoder_name(value)
    else:
        raise InputError("setting", key, f"is not one of {', '.join(SETTING_AXES)}")


def _canon(value: Any) -> str:
    return json.dumps(value, sort_keys=True)


# --------------------------------------------------------------------------- settings

@dataclass(frozen=True)
class SweepSettings:
    """Everything besides scene, protocol and grid that fixes a cell's result."""

    seed: int = 0
    batch: int = 50
    noise_seeds: int = 1
    target_errors: int = 100
    max_symbols: int = 200
    decoder: str = "formula"
    #: registered receiver (:func:`hgchan.receiver.receiver_names`)
    receiver: str = "zero-crossing"
    #: ``"known"`` (frame start and clock known) or ``"preamble"`` (found from it)
    sync: str = "known"
    rtol: float = 1e-5
    model: str | None = None
    #: cells the batch path can send take it (:mod:`hgchan.channel.batch`: same
    #: decisions, the strain statistics within ~1e-6); False: every message through
    #: :func:`hgchan.link.send_symbols`
    batched: bool = True
    #: symbols per chunk of a cell whose ``max_symbols`` exceeds it (rounded down to whole
    #: messages of ``batch``, at least one); see :func:`chunk_rng`, :func:`chunk_decision`
    chunk_symbols: int = 10_000
    #: cells per subdomain of the full model (``None``: the model's default, 24); the
    #: accuracy ladder on ``short-gap-full`` (``hgchan accuracy --scene short-gap-full
    #: --set dtau=500 --decoder calibrated --quick``) gives a window-period error of
    #: 2.2e-5 at 8 cells against 32, some 3000x below the ~6 % between its levels' periods
    cells: int | None = None
    #: windows of the per-window sample kept of each cell (0: none): the first messages
    #: of the cell (of chunk 0), whole, until at least this many windows (:class:`CellSample`).
    #: Not part of the run key: it changes no count
    sample_windows: int = 100

    def __post_init__(self) -> None:
        from hgchan.analysis.statistics import StoppingRule

        StoppingRule(self.target_errors, self.max_symbols)  # validates both
        check_seed(self.seed)
        if self.batch < 1:
            raise InputError("batch", self.batch, "must be at least 1")
        # every noise seed decodes each message once more
        checked("noise_seeds", self.noise_seeds, low=1, high=MAX_NOISE_SEEDS, integer=True)
        for name, low in (("chunk_symbols", 1), ("cells", 8), ("sample_windows", 0)):
            value = getattr(self, name)
            if value is None and name == "cells":
                continue
            if not isinstance(value, (int, np.integer)) or isinstance(value, bool) \
                    or value < low:
                raise InputError(name, value, f"must be an integer of at least {low}")
        if not 0 < self.rtol < 1:
            raise InputError("rtol", self.rtol, "must lie in (0, 1)")
        for key in SETTING_AXES:
            check_setting(key, getattr(self, key))

    def to_dict(self) -> dict[str, Any]:
        out = {"seed": self.seed, "batch": self.batch, "noise_seeds": self.noise_seeds,
               "target_errors": self.target_errors, "max_symbols": self.max_symbols,
               "decoder": self.decoder, "rtol": self.rtol, "atol": self.rtol * 1e-3,
               "model": self.model, "settle_periods": 1}
        if not self.batched:  # only then: the run keys of earlier stores stay valid
            out["batched"] = False
        for key, default in (("receiver", "zero-crossing"), ("sync", "known")):
            if getattr(self, key) != default:  # only then, as above
                out[key] = getattr(self, key)
        if self.chunks > 1:  # only then: a cell of one chunk is computed as before
            out["chunk_symbols"] = self.chunk_size
        if self.cells is not None:
            out["cells"] = self.cells
        return out

    def channel_options(self, scene: Scene) -> dict[str, Any]:
        """The options of the channel a cell of ``scene`` runs on: tolerances, and the
        full model's grid if set (an :class:`InputError` on a scene of the reduced model)."""
        options: dict[str, Any] = {"rtol": self.rtol, "atol": self.rtol * 1e-3}
        if self.cells is not None:
            from hgchan.channel.full import FullChannel

            if self.model != "full" and (self.model is not None
                                         or FullChannel.supports(scene) is not None):
                raise InputError("cells", self.cells, "sets the grid of the full model "
                                 "only; this scene runs on the reduced model")
            options["cells"] = self.cells
        return options

    @property
    def chunk_size(self) -> int:
        """Symbols per chunk: ``chunk_symbols`` rounded down to whole messages.

        >>> SweepSettings(batch=50, chunk_symbols=1234, max_symbols=10**4).chunk_size
        1200
        """
        return self.batch * max(1, int(self.chunk_symbols) // self.batch)

    @property
    def chunks(self) -> int:
        """Chunks a cell is split into: ``ceil(max_symbols / chunk_size)``; 1 = not split.

        >>> SweepSettings(batch=50, max_symbols=25_001).chunks
        3
        """
        return -(-self.max_symbols // self.chunk_size)


#: fields added after results files existed, left out of the run key at their default
#: so that the cells of an older file keep their run (are not recomputed)
_KEY_DEFAULTS = {"clock_drift": 0.0, "strain_jitter": 0.0}


def _dump(model: Any) -> dict[str, Any]:
    return {k: v for k, v in model.model_dump().items()
            if not (k in _KEY_DEFAULTS and v == _KEY_DEFAULTS[k])}


def run_key(scene: Scene, protocol: Protocol, settings: SweepSettings) -> str:
    """Hash of what fixes every cell's result except the grid (scene, protocol, settings)."""
    blob = json.dumps({"scene": _dump(scene), "protocol": _dump(protocol),
                       "settings": settings.to_dict(), "schema": 1}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:20]


#: seeds lie in [0, SEED_LIMIT): they must fit a signed 64-bit integer (numba's int64)
SEED_LIMIT = 2**63


def check_seed(seed: Any, field: str = "seed") -> int:
    """``seed`` as an int if it is an integer in [0, 2**63), else an :class:`InputError`.

    >>> check_seed(7)
    7
    >>> check_seed(-1)
    Traceback (most recent call last):
    ...
    hgchan.errors.InputError: seed: must be an integer in [0, 2**63) (got -1)
    """
    try:
        ok = (not isinstance(seed, (bool, str)) and int(seed) == seed
              and 0 <= int(seed) < SEED_LIMIT)
    except (TypeError, ValueError, OverflowError):
        ok = False
    if not ok:
        raise InputError(field, seed, "must be an integer in [0, 2**63)")
    return int(seed)


def cell_rng(seed: int, cell_key: str) -> np.random.Generator:
    """The random generator of one cell: from the base seed and the cell key only.

    Raises:
        InputError: ``seed`` is not an integer in [0, 2**63).
    """
    return np.random.default_rng(_cell_seed(seed, cell_key))


def _cell_seed(seed: int, cell_key: str, spawn_key: tuple[int, ...] = ()) -> Any:
    seed = check_seed(seed)
    words = struct.unpack("<4I", hashlib.sha256(cell_key.encode()).digest()[:16])
    return np.random.SeedSequence([int(seed), *words], spawn_key=spawn_key)


def chunk_rng(seed: int, cell_key: str, chunk: int) -> np.random.Generator:
    """The random generator of chunk ``chunk`` of a cell split into chunks: the
    ``chunk``-th child of the cell's seed sequence (``SeedSequence.spawn``), so a chunk's
    messages depend only on the base seed, the cell key and the chunk index, not on the
    worker that computes it or on the other chunks.

    >>> cell = np.random.SeedSequence([0, 1, 2, 3, 4])
    >>> child = cell.spawn(3)[2]
    >>> child.spawn_key
    (2,)
    """
    return np.random.default_rng(_cell_seed(seed, cell_key, (int(chunk),)))


# --------------------------------------------------------------------------- cells

@dataclass(frozen=True)
class CellTask:
    """What a worker needs to compute one cell (picklable; no open resources)."""

    cell_key: str
    params: dict[str, Any]
    scene: dict[str, Any]
    protocol: dict[str, Any]
    settings: SweepSettings
    cost: float = 1.0
    #: the chunk of the cell this task computes (``None``: the whole cell, which then
    #: has a single chunk; see :attr:`SweepSettings.chunks`)
    chunk: int | None = None
    #: what the cell's random numbers come from (``None``: ``cell_key``): the cell key of
    #: its scene and protocol values only, without the :data:`SETTING_AXES`
    seed_key: str | None = None

    @property
    def rng_key(self) -> str:
        """The key of :func:`cell_rng` and :func:`chunk_rng` for this cell."""
        return self.cell_key if self.seed_key is None else self.seed_key


class CellGrid(Sequence[CellTask]):
    """The cells of a grid, in grid order (last axis fastest), built on demand.

    Every axis value is validated alone when the grid is made (the error names one grid
    item). A grid of up to :data:`EAGER_GRID_CELLS` cells also validates every
    combination then, as :func:`cell_tasks` promises; a larger one validates a cell when
    it is taken (indexing, iterating), so a sweep starts computing at once. Cell keys
    (:meth:`keys`) need no validation of combinations.
    """

    def __init__(self, scene: Scene, protocol: Protocol, axes: list[GridAxis],
                 settings: SweepSettings):
        self.axes = list(axes)
        self.settings = settings
        self._base = (_dump(scene), _dump(protocol))
        # each value alone, normalised by the model (1 -> 1.0): the cell keys' values
        self._norm = [[self._params([(a, v)])[a.name] for v in a.values] for a in axes]
        self._size = math.prod(len(a.values) for a in axes)
        self._tasks: list[CellTask] | None = None
        if self._size <= EAGER_GRID_CELLS:
            self._tasks = [self._build(i) for i in range(self._size)]
            if len({t.cell_key for t in self._tasks}) != len(self._tasks):
                raise InputError("grid", " ".join(a.item for a in axes),
                                 "gives two cells with the same values")

    def _models(self, over: list[tuple[GridAxis, Any]]) -> tuple[Any, Any]:
        from pydantic import ValidationError

        from hgchan.protocols import Protocol as ProtocolModel
        from hgchan.scenes import Scene as SceneModel

        s_over = {a.key: v for a, v in over if a.target == "scene"}
        p_over = {a.key: v for a, v in over if a.target == "protocol"}
        try:
            return (SceneModel.model_validate({**self._base[0], **s_over}),
                    ProtocolModel.model_validate({**self._base[1], **p_over}))
        except ValidationError as err:
            first = err.errors()[0]
            msg = str(first.get("msg", "")).removeprefix("Value error, ")
            loc = ".".join(str(p) for p in first.get("loc", ()))
            names = " ".join(a.item for a, _ in over)
            what = ", ".join(f"{a.name}={v!r}" for a, v in over)
            raise InputError("grid", names, f"{what} is invalid: "
                             f"{loc + ': ' if loc else ''}{msg}") from None

    def _params(self, over: list[tuple[GridAxis, Any]]) -> dict[str, Any]:
        sc, pr = self._models(over)
        return {a.name: _axis_value(a, v, sc, pr) for a, v in over}

    def _indices(self, i: int) -> list[int]:
        out = []
        for axis in reversed(self.axes):
            i, j = divmod(i, len(axis.values))
            out.append(j)
        return out[::-1]

    def _build(self, i: int) -> CellTask:
        pairs = [(a, a.values[j]) for a, j in zip(self.axes, self._indices(i))]
        sc, pr = self._models(pairs)
        params = {a.name: _axis_value(a, v, sc, pr) for a, v in pairs}
        chosen = {a.key: v for a, v in pairs if a.target == "settings"}
        settings = replace(self.settings, **chosen) if chosen else self.settings
        if settings.sync == "preamble":
            _check_sync_preamble(settings, sc, pr,
                                 [a for a, _ in pairs if a.target == "settings"])
        seed_key = None
        if chosen:
            seed_key = _key({a.name: params[a.name] for a in self.axes
                             if a.target != "settings"})
        slot = pr.dtau + pr.guard
        return CellTask(_key(params), params, _dump(sc), _dump(pr), settings,
                        cost=slot * self.settings.max_symbols, seed_key=seed_key)

    def key(self, i: int) -> str:
        """The cell key of cell ``i`` (no validation of the combination)."""
        if self._tasks is not None:
            return self._tasks[i].cell_key
        return _key({a.name: norm[j]
                     for a, norm, j in zip(self.axes, self._norm, self._indices(i))})

    def keys(self) -> Iterator[str]:
        return (self.key(i) for i in range(self._size))

    @property
    def eager(self) -> bool:
        """Whether every cell was validated when the grid was made."""
        return self._tasks is not None

    def __len__(self) -> int:
        return self._size

    def __getitem__(self, i: Any) -> Any:
        if isinstance(i, slice):
            return [self[j] for j in range(*i.indices(self._size))]
        if i < 0:
            i += self._size
        if not 0 <= i < self._size:
            raise IndexError(i)
        return self._tasks[i] if self._tasks is not None else self._build(i)


def _axis_value(axis: GridAxis, value: Any, scene: Any, protocol: Any) -> Any:
    """The value of ``axis`` in a cell key: a setting as given, a field as the model
    normalised it (``1`` -> ``1.0``)."""
    if axis.target == "settings":
        return value
    return getattr(scene if axis.target == "scene" else protocol, axis.key)


def _check_sync_preamble(settings: SweepSettings, scene: Any, protocol: Any,
                         axes: list[GridAxis]) -> None:
    """``sync = "preamble"`` needs a preamble that can synchronise (as ``send`` checks);
    the error names the grid items of the cell, if any."""
    from hgchan.decoder import make_decoder
    from hgchan.receiver.sync import check_sync_preamble

    try:
        check_sync_preamble(make_decoder(settings.decoder, scene, protocol)
                            .preamble_symbols(), protocol.radix)
    except InputError as err:
        if not axes:
            raise
        raise InputError("grid", " ".join(a.item for a in axes),
                         f"sync 'preamble' with the {settings.decoder} decoder: "
                         f"{err.field} {err.value!r}: {err.message}") from None


def _key(params: dict[str, Any]) -> str:
    return json.dumps(params, sort_keys=True, separators=(",", ":"))


def cell_tasks(scene: Scene, protocol: Protocol, axes: list[GridAxis],
               settings: SweepSettings) -> CellGrid:
    """One validated task per grid point, in grid order (last axis fastest).

    A :class:`CellGrid`: a sequence that builds the tasks of a large grid on demand.

    Raises:
        InputError: a value (or, up to :data:`EAGER_GRID_CELLS` cells, a combination of
            values) makes an invalid scene or protocol; the message names the grid item(s)
            and the value(s).
    """
    return CellGrid(scene, protocol, axes, settings)


def symbol_labels(protocol: Protocol) -> Any:
    """The integer each symbol value carries under the protocol's codec (``None`` =
    natural binary): a codec may define ``symbol_labels()`` (e.g. Gray mapping)."""
    labels = getattr(protocol.codec_instance, "symbol_labels", None)
    return labels() if callable(labels) else None


def run_cell(task: CellTask) -> dict[str, Any]:
    """Compute one cell, or one chunk of it: send random messages until the stopping rule
    says stop.

    A whole cell (``task.chunk is None``) stops at ``target_errors`` errors or
    ``max_symbols`` symbols. Chunk ``i`` of a cell split into ``n`` chunks of ``C =``
    :attr:`SweepSettings.chunk_size` symbols draws from :func:`chunk_rng` and stops at
    ``target_errors`` errors of its own or at its budget of ``C`` symbols (the last chunk:
    what is left of ``max_symbols``); the cell is then decided from its chunks in index
    order (:func:`chunk_decision`).

    Returns:
        the cell's record (:meth:`SymbolTally.to_record` plus ``noise_seeds``,
        ``wall_time`` and ``worker``), or for a chunk ``symbols``, ``errors``, ``partial``
        (:meth:`SymbolTally.partial` plus ``noise_seeds``), ``wall_time`` and ``worker``.
        Runs in a worker; writes nothing.
    """
    from hgchan.analysis.store import worker_name

    t0 = time.perf_counter()
    sample = _sampler(task)
    tally, noise_used = _tally(task, sample)
    if task.chunk is not None:
        out = {"symbols": tally.symbols, "errors": tally.errors,
               "partial": {**tally.partial(), "noise_seeds": noise_used},
               "wall_time": time.perf_counter() - t0, "worker": worker_name()}
    else:
        out = tally.to_record()
        out.update(noise_seeds=noise_used, wall_time=time.perf_counter() - t0,
                   worker=worker_name())
    if sample is not None and sample.windows:
        out["sample"] = sample.to_record()
    return out


class CellSample:
    r"""The bounded per-window sample of a cell (:attr:`SweepSettings.sample_windows`).

    Whole messages, the cell's first ones in the order it sends them (of chunk 0 for a
    chunked cell), are added until at least ``limit`` windows are kept, so the sample is
    at most ``limit + batch - 1`` windows and the same whoever computes the cell. Every
    message of the sample goes through :func:`hgchan.link.send_symbols` (with the first
    noise seed of the message): the batch path keeps no receiver events, and the eye
    diagram needs them; a cell on the per-message path reuses its transmissions.

    Per window: ``message`` (index in the cell), ``sent``, ``decided`` (-1: erased),
    ``strain`` (:math:`\hat E`), ``period`` (the window period; both ``None`` where there
    is none: JSON has no ``nan``, and ``None == None`` keeps samples comparable). Per
    period between successive receiver events (the eye diagram,
    :func:`hgchan.receiver.eye.eye_points`): ``eye_message``, ``eye_phase`` (time
    of its end within its slot), ``eye_period``, ``eye_symbol`` (the symbol of that slot,
    preamble included). ``reference_periods``: the decoder's, of the first message.
    """

    def __init__(self, limit: int):
        self.limit = int(limit)
        self.messages = 0
        self.data: dict[str, list[Any]] = {k: [] for k in (
            "message", "sent", "decided", "strain", "period", "eye_message", "eye_phase",
            "eye_period", "eye_symbol")}
        self.reference_periods: list[float] | None = None

    @property
    def windows(self) -> int:
        return len(self.data["sent"])

    @property
    def wanted(self) -> bool:
        """Whether another message goes into the sample."""
        return self.windows < self.limit

    def add(self, tx: Any) -> None:
        """Add one transmission (:class:`hgchan.link.Transmission`): its windows and
        its eye points."""
        from hgchan.receiver.eye import transmission_eye_points

        d, m = self.data, self.messages
        sent = np.asarray(tx.sent_symbols, dtype=int)
        d["message"] += [m] * sent.size
        d["sent"] += sent.tolist()
        d["decided"] += np.asarray(tx.decoded.symbols, dtype=int).tolist()
        d["strain"] += _json_floats(tx.decoded.strain)
        d["period"] += _json_floats(tx.decoded.periods)
        eye = transmission_eye_points(tx)
        d["eye_message"] += [m] * eye.phase.size
        d["eye_phase"] += eye.phase.tolist()
        d["eye_period"] += _json_floats(eye.period)
        d["eye_symbol"] += eye.symbol.tolist()
        if self.reference_periods is None:
            self.reference_periods = _json_floats(tx.decoded.reference_periods)
        self.messages += 1

    def to_record(self) -> dict[str, Any] | None:
        """The sample as stored (``None``: empty)."""
        if not self.windows:
            return None
        return {"windows": self.windows, "messages": self.messages,
                "source": "hgchan.link.send_symbols", **self.data,
                "reference_periods": self.reference_periods}


def _json_floats(values: Any) -> list[float | None]:
    """Floats as a list, ``None`` for the non-finite ones.

    >>> _json_floats([1.5, float("nan")])
    [1.5, None]
    """
    return [v if math.isfinite(v) else None for v in np.asarray(values, dtype=float).tolist()]


def _sampler(task: CellTask) -> CellSample | None:
    """The sample collector of a cell, or ``None`` (off, or a chunk other than 0)."""
    if task.settings.sample_windows <= 0 or task.chunk not in (None, 0):
        return None
    return CellSample(task.settings.sample_windows)


#: flag counts a cell stores (:class:`CellTally`), in the order of ``partial["flags"]``
FLAG_FIELDS = ("flag_windows", "flagged", "unflagged_errors", "flagged_right")


def cell_tally(scene: Scene, protocol: Protocol) -> Any:
    """The empty :class:`CellTally` of a cell: the protocol's bit labels, a soft histogram
    around the levels' strong-coupling periods (:meth:`SoftHistogram.around
    <hgchan.analysis.capacity.SoftHistogram.around>`)."""
    from hgchan.analysis.capacity import SoftHistogram
    from hgchan.analysis.statistics import bit_labels
    from hgchan.decoder import FormulaDecoder

    law = FormulaDecoder(scene, protocol)
    periods = []
    for e in protocol.levels:  # the cells' span only: e^0.5 either side of these
        try:
            periods.append(law.period_of_strain(float(e)))
        except InputError:
            periods.append(float("nan"))
    return CellTally(protocol.radix, labels=bit_labels(protocol.radix,
                                                       symbol_labels(protocol)),
                     soft=SoftHistogram.around(periods, protocol.radix))


@dataclass
class CellTally(SymbolTally):
    """A :class:`~hgchan.analysis.statistics.SymbolTally` that also counts how the
    per-window flags track the errors (:data:`FLAG_FIELDS`: windows judged, flagged
    ones, wrong decisions not flagged, flagged ones decided right; a window is flagged
    when its status is not ``"ok"``, :attr:`hgchan.link.Transmission.flagged`) and the
    soft output, the window period per sent level
    (:class:`~hgchan.analysis.capacity.SoftHistogram`). The batch path keeps no window
    status: its windows are not judged (``flag_windows`` counts the judged ones), but
    their periods are counted."""

    soft: Any = None
    flags: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        super().__post_init__()
        self.flags = np.zeros(len(FLAG_FIELDS), dtype=np.int64)

    def add(self, sent: Any, decoded: Any, strain_sent: Any = None,
            strain_estimate: Any = None, periods: Any = None, flagged: Any = None) -> None:
        """:meth:`SymbolTally.add`, the periods also into the soft histogram, and the
        message windows' flags (``None``: not judged)."""
        super().add(sent, decoded, strain_sent, strain_estimate, periods)
        if periods is not None and self.soft is not None:
            self.soft.add(sent, periods)
        if flagged is not None:
            wrong = np.asarray(decoded) != np.asarray(sent)
            flagged = np.asarray(flagged, dtype=bool)
            self.flags += [flagged.size, int(flagged.sum()), int(np.sum(wrong & ~flagged)),
                           int(np.sum(~wrong & flagged))]

    def partial(self) -> dict[str, Any]:
        out = super().partial()
        out["flags"] = self.flags.tolist()
        if self.soft is not None:
            out["soft"] = self.soft.to_record()
        return out

    def add_partial(self, partial: dict[str, Any]) -> None:
        """:meth:`SymbolTally.add_partial`; a partial stored before flags and soft counts
        existed adds none."""
        from hgchan.analysis.capacity import SoftHistogram

        super().add_partial({k: v for k, v in partial.items() if k not in ("flags", "soft")})
        if "flags" in partial:
            self.flags += np.asarray(partial["flags"], dtype=np.int64)
        if partial.get("soft") is not None and self.soft is not None:
            self.soft.merge(SoftHistogram.from_record(partial["soft"]))

    def to_record(self) -> dict[str, Any]:
        """:meth:`SymbolTally.to_record` with the flag counts (``None`` when no window
        was judged) and ``soft`` (the histogram's record, or ``None``)."""
        out = super().to_record()
        judged = int(self.flags[0]) > 0
        out.update({k: int(v) if judged else None for k, v in zip(FLAG_FIELDS, self.flags)})
        out["soft"] = None if self.soft is None else self.soft.to_record()
        return out


def _tally(task: CellTask, sample: CellSample | None = None) -> tuple[Any, int]:
    """The tally of a cell or chunk (:func:`run_cell`) and the noise seeds it used;
    ``sample`` (if given) gets the cell's first messages."""
    from hgchan.analysis.statistics import StoppingRule
    from hgchan.link import send_symbols
    from hgchan.protocols import Protocol as ProtocolModel
    from hgchan.scenes import Scene as SceneModel

    st = task.settings
    scene = SceneModel.model_validate(task.scene)
    protocol = ProtocolModel.model_validate(task.protocol)
    radix = protocol.radix
    levels = np.asarray(protocol.levels, dtype=float)
    if task.chunk is None:
        rule = StoppingRule(st.target_errors, st.max_symbols)
        rng = cell_rng(st.seed, task.rng_key)
    else:
        if not 0 <= task.chunk < st.chunks:
            raise InputError("chunk", task.chunk, f"must lie in [0, {st.chunks})")
        budget = min(st.chunk_size, st.max_symbols - task.chunk * st.chunk_size)
        rule = StoppingRule(st.target_errors, budget)
        rng = chunk_rng(st.seed, task.rng_key, task.chunk)
    tally = cell_tally(scene, protocol)
    repeats = st.noise_seeds if scene.measurement_noise > 0 else 1
    noise_used = 0
    options = st.channel_options(scene)
    plan = _batch_plan(task, scene, protocol, tally.labels)
    if not isinstance(plan, str):
        _run_batched(plan, task, rule, tally, rng, sample)
    while not rule.done(tally.symbols, tally.errors):
        n = rule.next_batch(tally.symbols, st.batch)
        symbols = rng.integers(0, radix, n)
        noise = rng.integers(0, 2**32, st.noise_seeds)
        for k in range(repeats):
            try:
                tx = send_symbols(symbols, scene, protocol, decoder=st.decoder,
                                  receiver=st.receiver, sync=st.sync, model=st.model,
                                  noise_seed=int(noise[k]), **options)
            except InputError as err:
                if st.decoder != "calibrated" or err.field != "preamble":
                    raise
                # the preamble gave too few periods to calibrate: no decision at all
                tally.add(symbols, np.full(n, ERASURE), periods=np.full(n, np.nan),
                          flagged=np.ones(n, dtype=bool))
            else:
                sent = tx.sent_symbols
                tally.add(sent, tx.decoded.symbols, levels[sent], tx.decoded.strain,
                          tx.decoded.periods, flagged=tx.flagged)
                if k == 0 and sample is not None and sample.wanted:
                    sample.add(tx)
            noise_used += 1 if scene.measurement_noise > 0 else 0
            if rule.done(tally.symbols, tally.errors):
                break
    return tally, noise_used


def chunk_decision(errors: Sequence[tuple[int, int]], chunks: int,
                   target_errors: int) -> int | None:
    """The last chunk of a cell's result, from its stored ``(chunk, errors)`` pairs in
    chunk order; ``None`` while undecided.

    The cell stops at the first chunk ``k`` at which the errors of chunks ``0..k`` reach
    ``target_errors``, or at the last chunk. Only a prefix without gaps counts, so the
    answer does not depend on which chunks finished first; chunks after ``k`` (computed
    ahead by idle workers) are left out.

    >>> chunk_decision([(0, 3), (1, 4), (3, 9)], chunks=5, target_errors=7)
    1
    >>> chunk_decision([(0, 3), (2, 9)], chunks=5, target_errors=7) is None
    True
    >>> chunk_decision([(0, 0), (1, 0)], chunks=2, target_errors=7)
    1
    """
    total = 0
    for expect, (index, count) in enumerate(errors):
        if index != expect:
            return None
        total += count
        if total >= target_errors or index == chunks - 1:
            return index
    return None


def merge_chunks(task: CellTask, chunks: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """The record of a cell from the records of its chunks ``0..k`` (in chunk order, as
    :meth:`~hgchan.analysis.store.ResultStore.write_chunk` passes them): the raw sums
    added in that order (:meth:`SymbolTally.add_partial`), so the record is the same
    bit for bit whoever computed the chunks."""
    from hgchan.protocols import Protocol as ProtocolModel
    from hgchan.scenes import Scene as SceneModel

    protocol = ProtocolModel.model_validate(task.protocol)
    tally = cell_tally(SceneModel.model_validate(task.scene), protocol)
    noise = 0
    for row in chunks:
        partial = dict(row["partial"])
        noise += int(partial.pop("noise_seeds"))
        tally.add_partial(partial)
    record = tally.to_record()
    record.update(noise_seeds=noise, wall_time=float(sum(r["wall_time"] for r in chunks)),
                  worker=",".join(sorted({str(r["worker"]) for r in chunks})))
    return record


#: symbols per compiled call of the batch path: memory and the time between looks at
#: Ctrl-C stay bounded whatever the cell's budget
CALL_SYMBOLS = 5_000

_PLANS: dict[str, Any] = {}


#: scene fields of the sender's imperfections (:func:`hgchan.link.sender_schedule`)
SENDER_FIELDS = ("start_offset", "clock_error", "clock_drift", "strain_jitter")


def _batch_plan(task: CellTask, scene: Scene, protocol: Protocol, labels: Any) -> Any:
    """The batch path's plan of a cell (:func:`hgchan.channel.batch.batch_plan`), or the
    reason the cell takes the per-message path (cached per process and cell setting)."""
    from hgchan.channel.batch import batch_plan

    st = task.settings
    if not st.batched:
        return "batched = False"
    sender = [k for k in SENDER_FIELDS if getattr(scene, k, 0.0)]
    if sender:
        return f"{', '.join(sender)} (the batch path plays the nominal schedule)"
    key = json.dumps([task.scene, task.protocol, st.to_dict()], sort_keys=True, default=str)
    if key not in _PLANS:
        if len(_PLANS) > 64:
            _PLANS.clear()
        _PLANS[key] = batch_plan(scene, protocol, st.decoder, rtol=st.rtol,
                                 atol=st.rtol * 1e-3, model=st.model,
                                 receiver=st.receiver, sync=st.sync, labels=labels)
    return _PLANS[key]


def _run_batched(plan: Any, task: CellTask, rule: Any, tally: Any,
                 rng: np.random.Generator, sample: CellSample | None = None) -> None:
    """The cell's messages through the batch path, call by call, drawing the same random
    numbers in the same order as the per-message loop of :func:`run_cell` (so the cell
    sends the same messages); the stopping rule is checked after every message, as there.
    A message the batch path hands back (its receiver gel slides) goes through
    :func:`hgchan.link.send_symbols`. The first tallied messages also go through
    :func:`~hgchan.link.send_symbols` into ``sample`` (:class:`CellSample`)."""
    from hgchan.channel.batch import send_batch
    from hgchan.link import send_symbols

    st = task.settings
    scene = plan.scene
    radix = plan.args["lv_E"].shape[0]
    levels = plan.args["lv_E"]
    planned = tally.symbols

    def send(msg: np.ndarray, seed: int) -> Any:
        return send_symbols(msg, scene, plan.protocol, decoder=st.decoder,
                            receiver=st.receiver, sync=st.sync, model=st.model,
                            noise_seed=seed, rtol=st.rtol, atol=st.rtol * 1e-3)

    while not rule.done(tally.symbols, tally.errors):
        msgs: list[np.ndarray] = []
        seeds: list[int] = []
        size = 0
        while size < CALL_SYMBOLS:
            n = rule.next_batch(planned, st.batch)
            if n == 0:
                break
            msgs.append(rng.integers(0, radix, n))
            noise = rng.integers(0, 2**32, st.noise_seeds)
            seeds.append(int(noise[0]) if scene.chemical_noise else int(scene.seed))
            planned += n
            size += n
        first = 0
        while first < len(msgs) and not rule.done(tally.symbols, tally.errors):
            res = send_batch(plan, msgs[first:], seeds[first:],
                             stop_errors=rule.target_errors - tally.errors, keep=True)
            _merge(tally, res, msgs[first:first + res.next_message])
            first += res.next_message
            if res.fallback:
                tx = send(msgs[first], seeds[first])
                sent = tx.sent_symbols
                tally.add(sent, tx.decoded.symbols, levels[sent], tx.decoded.strain,
                          tx.decoded.periods, flagged=tx.flagged)
                first += 1
        for i in range(first):  # the tallied messages of this call, in order
            if sample is None or not sample.wanted:
                break
            sample.add(send(msgs[i], seeds[i]))
        if not msgs:
            break


def _merge(tally: Any, res: Any, messages: Sequence[np.ndarray] = ()) -> None:
    """Add a :class:`~hgchan.channel.batch.BatchResult` (the same sums) to a tally, and
    the window periods it kept of the tallied ``messages`` to its soft histogram (no
    flags: the batch path keeps no window status)."""
    tally.add_partial({"confusion": res.confusion,
                       **{k: getattr(res, k) for k in SymbolTally.SUMS}})
    if getattr(tally, "soft", None) is not None and len(messages):
        sent = np.concatenate([np.asarray(m, dtype=int) for m in messages])
        tally.soft.add(sent, np.asarray(res.periods, dtype=float)[:sent.size])


def summarize_cell(cell: dict[str, Any], ci: str = "wilson",
                   confidence: float = 0.95) -> dict[str, Any]:
    """A stored cell as flat numbers: params, counts, SER and BER with intervals."""
    from hgchan.analysis.statistics import binomial_interval

    ser = binomial_interval(cell["errors"], cell["symbols"], ci, confidence)
    ber = binomial_interval(cell["bit_errors"], cell["bits"], ci, confidence)
    return {**cell["params"], "symbols": cell["symbols"], "errors": cell["errors"],
            "erasures": cell["erasures"], "ser": ser.estimate, "ser_low": ser.low,
            "ser_high": ser.high, "bit_errors": cell["bit_errors"], "bits": cell["bits"],
            "ber": ber.estimate, "ber_low": ber.low, "ber_high": ber.high,
            "strain_err_mean": cell["strain_err_mean"],
            "strain_err_std": cell["strain_err_std"], "mean_period": cell["mean_period"],
            "messages": cell["messages"], "noise_seeds": cell["noise_seeds"],
            "wall_time": cell["wall_time"], "confusion": cell["confusion"],
            "cell_key": cell["cell_key"], "run_key": cell["run_key"], "ci": ci,
            **flag_summary(cell)}


def flag_summary(cell: dict[str, Any]) -> dict[str, Any]:
    """A stored cell's flag counts (:data:`FLAG_FIELDS`, ``None`` where not judged: the
    batch path, a file of schema < 5) and the shares: ``unflagged_error_share`` of the
    wrong decisions among the judged windows (wrong ones not flagged), and
    ``flagged_right_share`` of the flagged ones (decided right); ``None`` where a
    denominator is 0 or unknown.

    >>> flag_summary({"flag_windows": 10, "flagged": 4, "unflagged_errors": 1,
    ...               "flagged_right": 2})["unflagged_error_share"]
    0.3333333333333333
    """
    out = {k: cell.get(k) for k in FLAG_FIELDS}
    shares: dict[str, Any] = {"unflagged_error_share": None, "flagged_right_share": None}
    if out["flag_windows"]:
        flagged, missed, right = out["flagged"], out["unflagged_errors"], out["flagged_right"]
        wrong = missed + flagged - right
        shares = {"unflagged_error_share": missed / wrong if wrong else None,
                  "flagged_right_share": right / flagged if flagged else None}
    return {**out, **shares}


# --------------------------------------------------------------------------- running

@dataclass
class SweepSummary:
    """What one :func:`run_sweep` call did.

    Once a sweep has run to its end, ``total = skipped + computed + duplicate +
    len(failed)``: ``skipped`` counts the cells found in the store (at the start, or
    finished by another sweep on the same file before their turn came), ``duplicate`` the
    cells another sweep wrote first while this one computed them too (claims prevent
    that, so it stays 0 unless a claim was taken over from a process thought dead). A
    chunked cell counts once: ``computed`` if this sweep's chunk completed it, ``skipped``
    if another sweep's did, failed if a chunk it needs raised.
    """

    run_key: str
    total: int
    skipped: int
    computed: int = 0
    duplicate: int = 0
    failed: list[tuple[str, str]] = field(default_factory=list)
    wall_time: float = 0.0
    computed_keys: list[str] = field(default_factory=list)
    #: the earlier invocations on this file found dead (``kill -9``, a crash): their pids
    died: list[int] = field(default_factory=list)


Callback = Callable[[CellTask, "dict[str, Any] | BaseException"], None]

#: seconds between looks at the cells another sweep on the same file is computing
CLAIM_POLL_S = 0.5
#: :meth:`_Claims.next`: no cell can be claimed now (others are computing them)
_WAIT: Any = object()


@dataclass
class _Split:
    """Where one chunked cell of this sweep stands."""

    task: CellTask
    #: chunks of it this sweep is computing
    inflight: set[int] = field(default_factory=set)
    #: no chunk after this one can be part of the cell (a chunk reached the target alone)
    limit: int = 2**62
    #: the first chunk that failed, and its message
    failure: tuple[int, str] | None = None
    #: how the cell ended for this sweep: "computed", "skipped", "failed"
    outcome: str | None = None


class _Splits:
    """The chunked cells of a sweep: which chunks to hand out (:meth:`units`), and each
    cell's outcome exactly once (:meth:`conclude`), so the summary's counts add up."""

    def __init__(self, summary: SweepSummary):
        self.summary = summary
        self.cells: dict[str, _Split] = {}

    def units(self, tasks: Iterable[CellTask]) -> Iterator[CellTask]:
        """The tasks, a chunked cell as its chunks in index order; a cell's chunks stop
        once it is decided (looked at lazily, as each unit is claimed)."""
        for task in tasks:
            n = task.settings.chunks
            if n == 1:
                yield task
                continue
            split = self.cells.setdefault(task.cell_key, _Split(task))
            for i in range(n):
                if split.outcome is not None or split.failure is not None or i > split.limit:
                    break
                yield replace(task, chunk=i)

    def conclude(self, key: str, outcome: str) -> bool:
        """Record a cell's outcome unless it has one; whether this call recorded it."""
        split = self.cells[key]
        if split.outcome is not None:
            return False
        split.outcome = outcome
        if outcome == "skipped":
            self.summary.skipped += 1
        return True

    def open(self) -> list[_Split]:
        return [c for c in self.cells.values() if c.outcome is None]


class _Claims:
    """Hands out the cells (and chunks) to compute, each claimed in the store first
    (:meth:`~hgchan.analysis.store.ResultStore.claim_cell`), so two sweeps on one file never
    compute one twice. Those another sweep holds are looked at again later: taken over if
    it drops them (it died, or they failed), counted as skipped once it stores the cell."""

    def __init__(self, store: ResultStore, key: str, invocation: int,
                 tasks: Iterable[CellTask], summary: SweepSummary,
                 splits: _Splits | None = None):
        self.store, self.key, self.invocation, self.summary = store, key, invocation, summary
        self.splits = splits or _Splits(summary)
        self._fresh = iter(self.splits.units(tasks))
        self._held: list[CellTask] = []
        self._next_look = 0.0

    def _claim(self, task: CellTask) -> CellTask | None:
        state = self.store.claim_cell(self.key, task.cell_key, self.invocation, task.chunk)
        if task.chunk is not None:
            split = self.splits.cells[task.cell_key]
            if split.outcome is not None or split.failure is not None or \
                    task.chunk > split.limit:  # not needed any more
                if state == "claimed":
                    self.store.release_claim(self.key, task.cell_key, task.chunk)
                return None
            if state == "claimed":
                split.inflight.add(task.chunk)
                return task
            if state == "finished":
                self.splits.conclude(task.cell_key, "skipped")
            elif state == "busy":
                self._held.append(task)
            return None  # "stored": computed before, resumed without it
        if state == "claimed":
            return task
        if state == "finished":
            self.summary.skipped += 1
        else:
            self._held.append(task)
        return None

    def next(self) -> Any:
        """The next claimed task; :data:`_WAIT` if only cells held by others remain and it
        is too early to look again; ``None`` when no cell is left."""
        for task in self._fresh:
            if self._claim(task) is not None:
                return task
        if not self._held:
            return None
        if time.monotonic() < self._next_look:
            return _WAIT
        self._next_look = time.monotonic() + CLAIM_POLL_S
        held, self._held = self._held, []
        for i, task in enumerate(held):
            if self._claim(task) is not None:
                self._held.extend(held[i + 1:])
                return task
        return _WAIT if self._held else None


class _Signals:
    """While a sweep runs: SIGTERM (and SIGINT, unless something else handles it) raise
    :class:`KeyboardInterrupt` in the main thread, and the signal is remembered."""

    def __init__(self) -> None:
        self.received: int | None = None
        self._old: dict[int, Any] = {}

    def __enter__(self) -> _Signals:
        import signal
        import threading

        if threading.current_thread() is not threading.main_thread():
            return self
        for sig, default in ((signal.SIGINT, signal.default_int_handler),
                             (signal.SIGTERM, signal.SIG_DFL)):
            if signal.getsignal(sig) is default:
                self._old[sig] = signal.signal(sig, self._handle)
        return self

    def _handle(self, signum: int, frame: Any) -> None:
        self.received = signum
        raise KeyboardInterrupt

    def __exit__(self, *exc: Any) -> None:
        import signal

        for sig, old in self._old.items():
            signal.signal(sig, old)

    def interrupted(self, done: str) -> Any:
        """The :class:`~hgchan.errors.Interrupted` to raise, ``done`` saying what was done."""
        import signal

        from hgchan.errors import Interrupted

        from hgchan import signals

        number = self.received or signals.last() or signal.SIGINT
        return Interrupted(f"interrupted ({signal.Signals(number).name}) after {done}",
                           128 + int(number))


class _ChunkResults:
    """What :func:`run_sweep` does with the result of a chunk: store it (and the cell,
    once its stored chunks decide it: :func:`chunk_decision`, :func:`merge_chunks`, in the
    store's transaction), and conclude the cell once: computed, skipped (another sweep
    wrote it) or failed (a chunk it needs raised)."""

    def __init__(self, store: ResultStore, key: str, splits: _Splits,
                 summary: SweepSummary, on_result: Callback | None):
        self.store, self.key, self.splits = store, key, splits
        self.summary, self.on_result = summary, on_result

    def _rules(self, task: CellTask) -> tuple[Any, Any]:
        st = task.settings
        cell = replace(task, chunk=None)
        return ((lambda rows: chunk_decision(rows, st.chunks, st.target_errors)),
                (lambda rows: merge_chunks(cell, rows)))

    def add(self, task: CellTask, result: Any) -> None:
        split = self.splits.cells[task.cell_key]
        split.inflight.discard(task.chunk)
        if isinstance(result, BaseException):
            message = f"chunk {task.chunk}: {type(result).__name__}: {result}"
            self.store.write_failure(self.key, task.cell_key, task.params, message,
                                     chunk=task.chunk)
            if split.failure is None or task.chunk < split.failure[0]:
                split.failure = (int(task.chunk), message)
        else:
            if result["errors"] >= task.settings.target_errors:
                split.limit = min(split.limit, int(task.chunk))
            decide, merge = self._rules(task)
            state, record = self.store.write_chunk(self.key, task.cell_key, task.chunk,
                                                   task.params, result, decide, merge)
            self._ended(split, state, record)
        self._check_failed(split)

    def _ended(self, split: _Split, state: str, record: Any) -> None:
        key = split.task.cell_key
        if state == "merged" and self.splits.conclude(key, "computed"):
            self.summary.computed += 1
            self.summary.computed_keys.append(key)
            if self.on_result is not None:
                self.on_result(split.task, record)
        elif state == "exists":
            self.splits.conclude(key, "skipped")

    def _check_failed(self, split: _Split) -> None:
        """A failed chunk fails the cell once no chunk before it is still in flight here
        (one of those may still decide the cell before the failed chunk)."""
        if split.outcome is not None or split.failure is None:
            return
        index, message = split.failure
        if any(i < index for i in split.inflight):
            return
        decide, merge = self._rules(split.task)
        state, record = self.store.merge_chunks(self.key, split.task.cell_key,
                                                split.task.params, decide, merge)
        if state != "open":
            self._ended(split, state, record)
        elif self.splits.conclude(split.task.cell_key, "failed"):
            self.summary.failed.append((split.task.cell_key, message))
            if self.on_result is not None:
                self.on_result(split.task, RuntimeError(message))

    def finish(self) -> None:
        """At the end of the sweep: every chunked cell gets its outcome (one whose last
        chunks another sweep stored is found stored, or merged here)."""
        for split in self.splits.open():
            decide, merge = self._rules(split.task)
            state, record = self.store.merge_chunks(self.key, split.task.cell_key,
                                                    split.task.params, decide, merge)
            if state != "open":
                self._ended(split, state, record)
                continue
            if split.failure is None:
                split.failure = (-1, "undecided: chunks missing after the sweep ended")
            self._check_failed(split)


def _serial(source: _Claims, signals: _Signals) -> Iterator[tuple[CellTask, Any]]:
    while (task := source.next()) is not None:
        if task is _WAIT:
            time.sleep(CLAIM_POLL_S)
            continue
        try:
            result = run_cell(task)
        except Exception as exc:  # noqa: BLE001 - a failed cell is recorded, not fatal
            if signals.received is not None:
                # a signal arrived inside compiled code, which turned the interrupt
                # into another error: the cell did not fail, the user stopped it
                raise KeyboardInterrupt from exc
            result = exc
        yield task, result


def _fill(source: _Claims, submit: Callable[[CellTask], Any], inflight: dict[Any, CellTask],
          limit: int) -> bool:
    """Submit claimed cells until ``limit`` are in flight; whether cells held by other
    sweeps remain to look at later."""
    while len(inflight) < limit:
        task = source.next()
        if task is None:
            return False
        if task is _WAIT:
            return True
        inflight[submit(task)] = task
    return False


def _process_pool(source: _Claims, workers: int) -> Iterator[tuple[CellTask, Any]]:
    import multiprocessing
    import os
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    from concurrent.futures.process import BrokenProcessPool

    # spawn, not fork: this process may run threads (rich's progress refresh)
    from hgchan.processes import worker_init

    pool = ProcessPoolExecutor(max_workers=workers, initializer=worker_init,
                               initargs=(os.getpid(),),
                               mp_context=multiprocessing.get_context("spawn"))
    inflight: dict[Any, CellTask] = {}
    finished = False
    try:
        while True:
            # a bounded window: cells are claimed as workers free up, not all at once
            waiting = _fill(source, lambda t: pool.submit(run_cell, t), inflight,
                            2 * workers)
            if not inflight:
                if not waiting:
                    break
                time.sleep(CLAIM_POLL_S)
                continue
            done, _ = wait(list(inflight), timeout=CLAIM_POLL_S if waiting else None,
                           return_when=FIRST_COMPLETED)
            for fut in done:
                task = inflight.pop(fut)
                exc = fut.exception()
                if isinstance(exc, BrokenProcessPool):
                    # a worker died (killed, out of memory, or a script without a
                    # ``__main__`` guard): no cell can finish; the stored ones stay
                    raise exc
                yield task, exc if exc is not None else fut.result()
        finished = True
    finally:
        if not finished:  # interrupted or failed: stop the cells in flight too
            for proc in list(getattr(pool, "_processes", {}).values()):
                proc.terminate()
        pool.shutdown(wait=finished, cancel_futures=True)


def _dask(source: _Claims, scheduler: Any) -> Iterator[tuple[CellTask, Any]]:
    try:
        import distributed
    except ImportError:
        raise InputError("scheduler", scheduler, "needs dask.distributed: "
                         "pip install 'dask[distributed]'") from None
    own = not isinstance(scheduler, distributed.Client)
    if own:
        try:
            client = distributed.Client(scheduler, timeout=DASK_CONNECT_TIMEOUT)
        except (OSError, TimeoutError, ValueError) as err:
            raise InputError("scheduler", scheduler, f"cannot connect: {err}") from None
    else:
        client = scheduler
    inflight: dict[Any, CellTask] = {}
    ready = distributed.as_completed()

    def submit(t: CellTask) -> Any:
        fut = client.submit(run_cell, t, pure=False,
                            key=f"hgchan-cell-{hashlib.sha1(t.cell_key.encode()).hexdigest()}"
                                f"-{time.monotonic_ns()}")
        ready.add(fut)
        return fut

    try:
        while True:
            threads = sum(client.nthreads().values())
            waiting = _fill(source, submit, inflight, max(2, 2 * threads))
            if not inflight:
                if not waiting:
                    break
                time.sleep(CLAIM_POLL_S)
                continue
            fut = next(ready)
            task = inflight.pop(fut)
            yield task, fut.exception() if fut.status == "error" else fut.result()
    finally:
        for fut in inflight:
            fut.cancel()
        if own:
            client.close()


def _stderr_note(message: str) -> None:
    import sys

    sys.stderr.write(f"warning: {message}\n")
    sys.stderr.flush()


def run_sweep(store: ResultStore, scene: Scene, protocol: Protocol, axes: list[GridAxis],
              settings: SweepSettings, *, workers: int = 1, scheduler: Any = None,
              command: str = "", on_start: Callable[[int, int], None] | None = None,
              on_result: Callback | None = None,
              on_note: Callable[[str], None] | None = None,
              on_chunk: Callback | None = None) -> SweepSummary:
    """Run (or resume) a sweep, writing each finished cell to ``store`` at once.

    Each cell is claimed in the store before it is computed, so sweeps sharing a file
    split the cells between them; at the end a sweep waits for the cells another one is
    still computing (and takes over those it drops).

    Args:
        workers: local processes; 1 runs the cells in this process.
        scheduler: a Dask scheduler address (``"tcp://host:7786"``) or a
            ``distributed.Client``; overrides ``workers``.
        command: the command line, recorded in the store.
        on_start: called with (cells to compute, cells skipped) before the first cell.
        on_result: called after each cell is stored, with its task and its record or the
            exception it raised. An exception raised by the callback (e.g.
            ``KeyboardInterrupt``) stops the sweep; the stored cells stay.
        on_chunk: called after each chunk of a chunked cell is stored (or failed), with
            its task (``task.chunk`` its index) and its record or exception; as
            ``on_result`` besides (which is called once per cell, chunked or not).
        on_note: called with one line for the user (an earlier sweep on the file died);
            default: ``warning: ...`` on stderr.

    Raises:
        hgchan.errors.Interrupted: on Ctrl-C (SIGINT) or SIGTERM, after the invocation is
            recorded as ``interrupted``; the stored cells stay, and the same call resumes.
    """
    from hgchan import __version__
    from hgchan.protocols import protocol_to_toml
    from hgchan.scenes import scene_to_toml

    t0 = time.perf_counter()
    note = on_note or _stderr_note
    grid = cell_tasks(scene, protocol, axes, settings)
    key = run_key(scene, protocol, settings)
    grid_info = [a.to_dict() for a in axes]
    store.register_run(key, {
        "hgchan_version": __version__, "scene_name": scene.name,
        "protocol_name": protocol.name, "scene_toml": scene_to_toml(scene),
        "scene": _dump(scene), "protocol_toml": protocol_to_toml(protocol),
        "protocol": _dump(protocol), "settings": settings.to_dict(), "grid": grid_info,
        "command": command})
    died = store.reap_dead_invocations()
    for row in died:
        note(f"an earlier sweep on {store.path} (pid {row['pid']}, started "
             f"{row['started']}) died before it finished; marked it as died")
    done = store.finished_cells(key)
    todo = [i for i, k in enumerate(grid.keys()) if k not in done]
    summary = SweepSummary(key, len(grid), len(grid) - len(todo),
                           died=[int(r["pid"]) for r in died])
    tasks: Iterable[CellTask]
    if grid.eager:
        # longest cells first: the last cells to finish are short ones (results do not
        # depend on the order)
        tasks = sorted((grid[i] for i in todo), key=lambda t: -t.cost)
    else:
        tasks = (grid[i] for i in todo)  # validated one by one as they are claimed
    if scheduler is not None:
        executor = f"dask {scheduler if isinstance(scheduler, str) else 'client'}"
    elif workers > 1 and len(todo) > 1:
        executor = f"processes {workers}"
    else:
        executor = "serial"
    invocation = store.start_invocation(key, command, grid_info, executor, len(grid),
                                        summary.skipped)
    source = _Claims(store, key, invocation, tasks, summary)
    chunked = _ChunkResults(store, key, source.splits, summary, on_result)
    signals = _Signals()
    if scheduler is not None:
        results = _dask(source, scheduler)
    elif executor != "serial":
        results = _process_pool(source, min(workers, len(todo)))
    else:
        results = _serial(source, signals)
    if on_start is not None:
        on_start(len(todo), summary.skipped)
    status = "interrupted"
    try:
        with signals:
            for task, result in results:
                if task.chunk is not None:
                    chunked.add(task, result)
                    if on_chunk is not None:
                        on_chunk(task, result)
                    continue
                if isinstance(result, BaseException):
                    summary.failed.append((task.cell_key,
                                           f"{type(result).__name__}: {result}"))
                    store.write_failure(key, task.cell_key, task.params,
                                        summary.failed[-1][1])
                elif store.write_cell(key, task.cell_key, task.params, result):
                    summary.computed += 1
                    summary.computed_keys.append(task.cell_key)
                else:
                    summary.duplicate += 1
                if on_result is not None:
                    on_result(task, result)
            chunked.finish()
        status = "failed" if summary.failed else "finished"
    except KeyboardInterrupt:
        raise signals.interrupted(
            f"{summary.computed} cells ({summary.skipped + summary.computed} of "
            f"{summary.total} in {store.path}; the same command resumes)") from None
    except Exception:
        status = "failed"
        raise
    finally:
        close = getattr(results, "close", None)
        if close is not None:
            close()
        summary.wall_time = time.perf_counter() - t0
        store.end_invocation(invocation, summary.computed, len(summary.failed), status)
    return summary
