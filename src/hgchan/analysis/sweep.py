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
import itertools
import json
import math
import re
import struct
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Callable, Iterable, Iterator

import numpy as np

from hgchan.errors import InputError

#: decoded value of a window without a period (= hgchan.decoder.ERASURE)
ERASURE = -1

if TYPE_CHECKING:
    from hgchan.analysis.store import ResultStore
    from hgchan.protocols import Protocol
    from hgchan.scenes import Scene

__all__ = ["DEFAULT_GRID", "CellTask", "GridAxis", "SweepSettings", "SweepSummary",
           "cell_rng", "cell_tasks", "parse_grid", "run_cell", "run_key", "run_sweep",
           "summarize_cell"]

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

_CALL = re.compile(r"^\s*(logspace|linspace)\s*\((.*)\)\s*$")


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
    if target == "scene" and bare in scene_keys:
        return "scene", bare
    if target == "protocol" and bare in protocol_keys:
        return "protocol", bare
    if not target and key in scene_keys:
        return "scene", key
    if not target and key in protocol_keys:
        return "protocol", key
    raise InputError("grid", item, f"unknown field {key!r}; scene fields: "
                     f"{', '.join(scene_keys)}; protocol fields: {', '.join(protocol_keys)}")


def parse_grid(items: Iterable[str]) -> list[GridAxis]:
    """``["Q=logspace(-3,3,13)", "dtau=25,50"]`` -> grid axes.

    Grammar of one item: ``FIELD=VALUES``; FIELD is a scene or protocol field as in
    ``--set`` (``scene.``/``protocol.`` prefix to disambiguate); VALUES is
    ``logspace(a,b,n)`` (``10**linspace(a,b,n)``), ``linspace(a,b,n)``, or a comma list of
    TOML literals (``25,50,100``; ``[0,0.2],[0,0.3]``; ``"a","b"``).

    Raises:
        InputError: naming the grid item, for a bad item, an unknown field or a repeated one.
    """
    axes: list[GridAxis] = []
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
        if len(set(map(_canon, values))) != len(values):
            raise InputError("grid", item, "has repeated values")
        axes.append(GridAxis(key, target, bare, values, item))
    return axes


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
    rtol: float = 1e-5
    model: str | None = None

    def __post_init__(self) -> None:
        from hgchan.analysis.statistics import StoppingRule

        StoppingRule(self.target_errors, self.max_symbols)  # validates both
        check_seed(self.seed)
        if self.batch < 1:
            raise InputError("batch", self.batch, "must be at least 1")
        if self.noise_seeds < 1:
            raise InputError("noise_seeds", self.noise_seeds, "must be at least 1")
        if not 0 < self.rtol < 1:
            raise InputError("rtol", self.rtol, "must lie in (0, 1)")
        if self.decoder not in ("formula", "formula-volume", "calibrated"):
            raise InputError("decoder", self.decoder,
                             "must be formula, formula-volume or calibrated")

    def to_dict(self) -> dict[str, Any]:
        return {"seed": self.seed, "batch": self.batch, "noise_seeds": self.noise_seeds,
                "target_errors": self.target_errors, "max_symbols": self.max_symbols,
                "decoder": self.decoder, "rtol": self.rtol, "atol": self.rtol * 1e-3,
                "model": self.model, "settle_periods": 1}


def _dump(model: Any) -> dict[str, Any]:
    return model.model_dump()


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
    seed = check_seed(seed)
    words = struct.unpack("<4I", hashlib.sha256(cell_key.encode()).digest()[:16])
    return np.random.default_rng(np.random.SeedSequence([int(seed), *words]))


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


def cell_tasks(scene: Scene, protocol: Protocol, axes: list[GridAxis],
               settings: SweepSettings) -> list[CellTask]:
    """One validated task per grid point, in grid order (last axis fastest).

    Raises:
        InputError: a value (or combination of values) makes an invalid scene or protocol;
            the message names the grid item(s) and the value(s).
    """
    from pydantic import ValidationError

    from hgchan.protocols import Protocol as ProtocolModel
    from hgchan.scenes import Scene as SceneModel

    base_scene, base_protocol = _dump(scene), _dump(protocol)

    def build(over: list[tuple[GridAxis, Any]]) -> tuple[Any, Any]:
        s_over = {a.key: v for a, v in over if a.target == "scene"}
        p_over = {a.key: v for a, v in over if a.target == "protocol"}
        try:
            return (SceneModel.model_validate({**base_scene, **s_over}),
                    ProtocolModel.model_validate({**base_protocol, **p_over}))
        except ValidationError as err:
            first = err.errors()[0]
            msg = str(first.get("msg", "")).removeprefix("Value error, ")
            loc = ".".join(str(p) for p in first.get("loc", ()))
            names = " ".join(a.item for a, _ in over)
            what = ", ".join(f"{a.name}={v!r}" for a, v in over)
            raise InputError("grid", names, f"{what} is invalid: "
                             f"{loc + ': ' if loc else ''}{msg}") from None

    for axis in axes:  # each value alone first: the error names one item
        for value in axis.values:
            build([(axis, value)])
    tasks = []
    for combo in itertools.product(*(a.values for a in axes)):
        pairs = list(zip(axes, combo))
        sc, pr = build(pairs)
        params = {a.name: getattr(sc if a.target == "scene" else pr, a.key) for a in axes}
        key = json.dumps(params, sort_keys=True, separators=(",", ":"))
        slot = pr.dtau + pr.guard
        tasks.append(CellTask(key, params, _dump(sc), _dump(pr), settings,
                              cost=slot * settings.max_symbols))
    if len({t.cell_key for t in tasks}) != len(tasks):
        raise InputError("grid", " ".join(a.item for a in axes),
                         "gives two cells with the same values")
    return tasks


def symbol_labels(protocol: Protocol) -> Any:
    """The integer each symbol value carries under the protocol's codec (``None`` =
    natural binary): a codec may define ``symbol_labels()`` (e.g. Gray mapping)."""
    labels = getattr(protocol.codec_instance, "symbol_labels", None)
    return labels() if callable(labels) else None


def run_cell(task: CellTask) -> dict[str, Any]:
    """Compute one cell: send random messages until the stopping rule says stop.

    Returns the cell's record (:meth:`SymbolTally.to_record` plus ``noise_seeds``,
    ``wall_time`` and ``worker``). Runs in a worker; writes nothing.
    """
    from hgchan.analysis.statistics import StoppingRule, SymbolTally, bit_labels
    from hgchan.analysis.store import worker_name
    from hgchan.link import send_symbols
    from hgchan.protocols import Protocol as ProtocolModel
    from hgchan.scenes import Scene as SceneModel

    t0 = time.perf_counter()
    st = task.settings
    scene = SceneModel.model_validate(task.scene)
    protocol = ProtocolModel.model_validate(task.protocol)
    radix = protocol.radix
    levels = np.asarray(protocol.levels, dtype=float)
    rule = StoppingRule(st.target_errors, st.max_symbols)
    tally = SymbolTally(radix, labels=bit_labels(radix, symbol_labels(protocol)))
    repeats = st.noise_seeds if scene.measurement_noise > 0 else 1
    rng = cell_rng(st.seed, task.cell_key)
    noise_used = 0
    while not rule.done(tally.symbols, tally.errors):
        n = rule.next_batch(tally.symbols, st.batch)
        symbols = rng.integers(0, radix, n)
        noise = rng.integers(0, 2**32, st.noise_seeds)
        for k in range(repeats):
            try:
                tx = send_symbols(symbols, scene, protocol, decoder=st.decoder,
                                  model=st.model, noise_seed=int(noise[k]), rtol=st.rtol,
                                  atol=st.rtol * 1e-3)
            except InputError as err:
                if st.decoder != "calibrated" or err.field != "preamble":
                    raise
                # the preamble gave too few periods to calibrate: no decision at all
                tally.add(symbols, np.full(n, ERASURE))
            else:
                sent = tx.sent_symbols
                tally.add(sent, tx.decoded.symbols, levels[sent], tx.decoded.strain,
                          tx.decoded.periods)
            noise_used += 1 if scene.measurement_noise > 0 else 0
            if rule.done(tally.symbols, tally.errors):
                break
    record = tally.to_record()
    record.update(noise_seeds=noise_used, wall_time=time.perf_counter() - t0,
                  worker=worker_name())
    return record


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
            "cell_key": cell["cell_key"], "run_key": cell["run_key"], "ci": ci}


# --------------------------------------------------------------------------- running

@dataclass
class SweepSummary:
    """What one :func:`run_sweep` call did."""

    run_key: str
    total: int
    skipped: int
    computed: int = 0
    duplicate: int = 0
    failed: list[tuple[str, str]] = field(default_factory=list)
    wall_time: float = 0.0
    computed_keys: list[str] = field(default_factory=list)


Callback = Callable[[CellTask, "dict[str, Any] | BaseException"], None]


def _serial(tasks: list[CellTask]) -> Iterator[tuple[CellTask, Any]]:
    for task in tasks:
        try:
            yield task, run_cell(task)
        except Exception as exc:  # noqa: BLE001 - a failed cell is recorded, not fatal
            yield task, exc


def _worker_init() -> None:
    """Workers ignore Ctrl-C: the main process handles it and stops them."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _process_pool(tasks: list[CellTask], workers: int) -> Iterator[tuple[CellTask, Any]]:
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from concurrent.futures.process import BrokenProcessPool

    # spawn, not fork: this process may run threads (rich's progress refresh)
    pool = ProcessPoolExecutor(max_workers=workers, initializer=_worker_init,
                               mp_context=multiprocessing.get_context("spawn"))
    finished = False
    try:
        futures = {pool.submit(run_cell, t): t for t in tasks}
        for fut in as_completed(futures):
            exc = fut.exception()
            if isinstance(exc, BrokenProcessPool):
                # a worker died (killed, out of memory, or a script without a
                # ``__main__`` guard): no cell can finish; the stored ones stay
                raise exc
            yield futures[fut], exc if exc is not None else fut.result()
        finished = True
    finally:
        if not finished:  # interrupted or failed: stop the cells in flight too
            for proc in list(getattr(pool, "_processes", {}).values()):
                proc.terminate()
        pool.shutdown(wait=finished, cancel_futures=True)


def _dask(tasks: list[CellTask], scheduler: Any) -> Iterator[tuple[CellTask, Any]]:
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
    futures: dict[str, tuple[Any, CellTask]] = {}
    try:
        for t in tasks:
            fut = client.submit(run_cell, t, pure=False,
                                key=f"hgchan-cell-{hashlib.sha1(t.cell_key.encode()).hexdigest()}"
                                    f"-{time.monotonic_ns()}")
            futures[fut.key] = (fut, t)
        for fut in distributed.as_completed([f for f, _ in futures.values()]):
            task = futures[fut.key][1]
            if fut.status == "error":
                yield task, fut.exception()
            else:
                yield task, fut.result()
    finally:
        for fut, _ in futures.values():
            fut.cancel()
        if own:
            client.close()


def run_sweep(store: ResultStore, scene: Scene, protocol: Protocol, axes: list[GridAxis],
              settings: SweepSettings, *, workers: int = 1, scheduler: Any = None,
              command: str = "", on_start: Callable[[int, int], None] | None = None,
              on_result: Callback | None = None) -> SweepSummary:
    """Run (or resume) a sweep, writing each finished cell to ``store`` at once.

    Args:
        workers: local processes; 1 runs the cells in this process.
        scheduler: a Dask scheduler address (``"tcp://host:7786"``) or a
            ``distributed.Client``; overrides ``workers``.
        command: the command line, recorded in the store.
        on_start: called with (cells to compute, cells skipped) before the first cell.
        on_result: called after each cell is stored, with its task and its record or the
            exception it raised. An exception raised by the callback (e.g.
            ``KeyboardInterrupt``) stops the sweep; the stored cells stay.
    """
    from hgchan import __version__
    from hgchan.protocols import protocol_to_toml
    from hgchan.scenes import scene_to_toml

    t0 = time.perf_counter()
    tasks = cell_tasks(scene, protocol, axes, settings)
    key = run_key(scene, protocol, settings)
    grid = [a.to_dict() for a in axes]
    store.register_run(key, {
        "hgchan_version": __version__, "scene_name": scene.name,
        "protocol_name": protocol.name, "scene_toml": scene_to_toml(scene),
        "scene": _dump(scene), "protocol_toml": protocol_to_toml(protocol),
        "protocol": _dump(protocol), "settings": settings.to_dict(), "grid": grid,
        "command": command})
    done = store.finished_cells(key)
    todo = [t for t in tasks if t.cell_key not in done]
    summary = SweepSummary(key, len(tasks), len(tasks) - len(todo))
    # longest cells first: the last cells to finish are short ones (results do not depend
    # on the order)
    todo.sort(key=lambda t: -t.cost)
    if scheduler is not None:
        executor = f"dask {scheduler if isinstance(scheduler, str) else 'client'}"
        results = _dask(todo, scheduler)
    elif workers > 1 and len(todo) > 1:
        executor = f"processes {workers}"
        results = _process_pool(todo, min(workers, len(todo)))
    else:
        executor = "serial"
        results = _serial(todo)
    invocation = store.start_invocation(key, command, grid, executor, len(tasks),
                                        summary.skipped)
    if on_start is not None:
        on_start(len(todo), summary.skipped)
    status = "interrupted"
    try:
        for task, result in results:
            if isinstance(result, BaseException):
                summary.failed.append((task.cell_key, f"{type(result).__name__}: {result}"))
                store.write_failure(key, task.cell_key, task.params, summary.failed[-1][1])
            elif store.write_cell(key, task.cell_key, task.params, result):
                summary.computed += 1
                summary.computed_keys.append(task.cell_key)
            else:
                summary.duplicate += 1
            if on_result is not None:
                on_result(task, result)
        status = "failed" if summary.failed else "finished"
    finally:
        close = getattr(results, "close", None)
        if close is not None:
            close()
        summary.wall_time = time.perf_counter() - t0
        store.end_invocation(invocation, summary.computed, len(summary.failed), status)
    return summary
