"""The cells of a grid: one :class:`CellTask` per point of the Cartesian product of the
axes, validated and keyed (:func:`cell_tasks`, :class:`CellGrid`).

A cell's key is the JSON of its grid values as the models normalised them (``1`` ->
``1.0``); its seed key leaves out the values of the setting axes
(:data:`~hgchan.analysis.sweep.settings.SETTING_AXES`), so cells that differ only in
them send the same messages.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any, Iterator

from hgchan.analysis.sweep.grid import GridAxis
from hgchan.analysis.sweep.settings import SweepSettings, model_record
from hgchan.errors import InputError

if TYPE_CHECKING:
    from hgchan.protocols import Protocol
    from hgchan.scenes import Scene

__all__ = ["EAGER_GRID_CELLS", "CellGrid", "CellTask", "cell_tasks"]


#: grids up to this many cells are validated and ordered (longest cells first) before the
#: first cell runs; larger ones are validated cell by cell as they run, in grid order, so
#: the first cells are committed at once
EAGER_GRID_CELLS = 5_000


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
        self._base = (model_record(scene), model_record(protocol))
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
            _check_sync_clock(sc, [a for a, _ in pairs
                                   if a.key in ("clock_error", "clock_drift")])
        seed_key = None
        if chosen:
            seed_key = _key({a.name: params[a.name] for a in self.axes
                             if a.target != "settings"})
        slot = pr.dtau + pr.guard
        _check_message_cost(settings, sc, slot, pairs)
        return CellTask(_key(params), params, model_record(sc), model_record(pr), settings,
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


def _check_sync_clock(scene: Any, axes: list[GridAxis]) -> None:
    """Under ``sync = "preamble"`` the sender's clock must lie within the slot search
    (:func:`hgchan.link.check_sync_clock`), checked before the sweep starts rather than
    failing its cells; the error names the grid items of the clock, if any."""
    from hgchan.link import check_sync_clock

    try:
        check_sync_clock(scene.clock_error, scene.clock_drift)
    except InputError as err:
        if not axes:
            raise
        raise InputError("grid", " ".join(a.item for a in axes),
                         f"sync 'preamble': {err.field} {err.value!r}: {err.message}"
                         ) from None


def _check_message_cost(settings: SweepSettings, scene: Any, slot: float,
                        pairs: list[tuple[GridAxis, Any]]) -> None:
    """Before the sweep starts: one message of ``--batch`` symbols must fit one compiled
    call (:func:`hgchan.budget.check_message`: Ctrl-C is looked at between calls), and
    the recorded sample messages (``--sample-windows``) must fit the memory limit, else
    every cell would compute its symbols and then fail on its sample (a review:
    kappa1 = 1000 under 500M, exit 3 after 49 s). The error names the cell's values."""
    from hgchan import budget

    speed = budget.scene_speed(scene)
    noise = float(scene.chemical_noise)
    where = (" at " + ", ".join(f"{a.name}={v!r}" for a, v in pairs)) if pairs else ""
    budget.check_message(settings.batch, slot, settings.rtol, speed=speed, noise=noise,
                         what=where)
    if settings.sample_windows > 0:
        from hgchan.channel.reduced import ReducedChannel

        columns = ReducedChannel(scene).columns  # what a sample message's trace keeps
        per_tau = budget.rows_per_tau(settings.rtol, noise=noise, speed=speed)
        duration = settings.batch * slot
        compact = budget.receiver_record(duration, settings.rtol, columns, speed, per_tau)
        try:
            budget.check_run(duration, settings.rtol, columns,
                             what=f"a sample message{where}",
                             compact=compact, per_tau=per_tau, speed=speed,
                             slower="a smaller --batch")
        except InputError as err:
            raise InputError("--sample-windows", settings.sample_windows,
                             f"{err.message}; or --sample-windows 0 (no recorded sample "
                             "messages)") from None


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
