r"""Symbol error rate per link of a network over a grid: chain length N, coupling Q, gap,
symbol duration, stored in the sweeps' SQLite results file (resumable).

Each grid point builds the network from the scene (:func:`network_at`), sends random symbol
messages from the sender(s) through it (:func:`~hgchan.network.link.send_network_symbols`)
and tallies each decoded gel on its own (:class:`~hgchan.analysis.statistics.SymbolTally`)
until the symbol budget is spent. One results row per (grid point, gel): the cell key is the
grid values plus ``gel``, so ``hgchan export`` lists them, and a rerun of the same command
skips the finished points (:class:`~hgchan.analysis.store.ResultStore`: one transaction per
point, so Ctrl-C or ``kill -9`` loses only the point being computed).

Axes: ``N`` (rows only: the row rebuilt with N gels at the scene's first spacing, the sender
first, the receiver last, passive gels between), ``Q`` (the scene's coupling at the
reference gap), ``gap`` (rows: every gap), ``dtau`` (the protocol's), and the noise fields
``chemical_noise`` and ``measurement_noise`` (zero allowed; each batch of a noisy point
draws its own seed).
"""

from __future__ import annotations

import hashlib
import itertools
import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, Iterator, Sequence

import numpy as np

from hgchan.errors import InputError

if TYPE_CHECKING:
    from hgchan.network.scene import NetworkScene
    from hgchan.protocols import Protocol

AXES = ("N", "Q", "gap", "dtau", "chemical_noise", "measurement_noise")
#: axes that set a physics field of the scene as it is (validated as that field)
FIELD_AXES = ("chemical_noise", "measurement_noise")
#: the largest number of grid points of one network sweep
MAX_POINTS = 500
#: the largest symbol budget of one grid point
MAX_SYMBOLS = 1_000_000


def network_at(net: NetworkScene, values: dict[str, Any]) -> NetworkScene:
    """The network of one grid point (module docstring)."""
    from hgchan.network.scene import network_from_dict

    data = net.to_dict()
    if "Q" in values:
        data["Q"] = float(values["Q"])
    for key in FIELD_AXES:
        if key in values:
            data[key] = float(values[key])
    if "N" in values or "gap" in values:
        if net.topology != "row":
            raise InputError("grid", "N" if "N" in values else "gap",
                             f"N and gap apply to a row; scene {net.name!r} is "
                             f"{net.topology!r}")
        order = sorted(range(net.n), key=lambda i: net.gels[i].position)
        first = net.gels[order[1]].position - net.gels[order[0]].position - 1.0
        gap = float(values.get("gap", first))
        n = int(values.get("N", net.n))
        if not 2 <= n:
            raise InputError("grid.N", n, "a row has at least two gels")
        roles = ["sender"] + ["passive"] * (n - 2) + ["receiver"]
        data["gels"] = [{"name": f"g{i}", "role": r, "position": i * (1.0 + gap)}
                        for i, r in enumerate(roles)]
    return network_from_dict(data)


@dataclass(frozen=True)
class NetworkSweep:
    """A validated network sweep: the scene, the protocol, the grid and the budget."""

    net: Any
    protocol: Any
    grid: dict[str, tuple[Any, ...]]
    symbols: int = 300
    batch: int = 30
    seed: int = 0
    receiver: str = "zero-crossing"
    decoder: str = "calibrated"
    at: tuple[str, ...] | None = ("all",)

    def __post_init__(self) -> None:
        for key, values in self.grid.items():
            if key not in AXES:
                raise InputError("grid", key, f"unknown axis; network axes: {', '.join(AXES)}")
            if not values:
                raise InputError(f"grid.{key}", values, "give at least one value")
        if not 1 <= self.symbols <= MAX_SYMBOLS:
            raise InputError("symbols", self.symbols, f"must lie in [1, {MAX_SYMBOLS}]")
        if not 1 <= self.batch <= 10_000:
            raise InputError("batch", self.batch, "must lie in [1, 10000]")
        if len(self.points()) > MAX_POINTS:
            raise InputError("grid", len(self.points()), f"at most {MAX_POINTS} points")
        for point in self.points():  # every point must build (fails before any run)
            network_at(self.net, point)

    def points(self) -> list[dict[str, Any]]:
        keys = list(self.grid)
        return [dict(zip(keys, combo)) for combo in itertools.product(
            *(self.grid[k] for k in keys))]

    def links(self, point: dict[str, Any]) -> list[str]:
        """The names of the rows one grid point writes (a gel, or ``gel<-sender``)."""
        from hgchan.network.link import decode_targets

        net = network_at(self.net, point)
        gels = [net.names[i] for i in decode_targets(net, self.at)]
        if len(net.senders) == 1:
            return gels
        return [f"{g}<-{net.names[s]}" for g in gels for s in net.senders]

    def grid_records(self) -> list[dict[str, Any]]:
        """The grid as the sweeps' results file stores it (one record per axis, and the
        gel as one more), so that ``hgchan export`` and ``report`` read it."""
        axes = [{"name": k, "target": "network", "key": k, "values": list(v),
                 "item": f"{k}={','.join(str(x) for x in v)}"} for k, v in self.grid.items()]
        return axes + [{"name": "gel", "target": "network", "key": "gel", "values": [],
                        "item": "gel"}]

    def run_key(self) -> str:
        blob = json.dumps({"network": self.net.to_dict(), "protocol":
                           self.protocol.model_dump(), "symbols": self.symbols,
                           "batch": self.batch, "seed": self.seed, "receiver": self.receiver,
                           "decoder": self.decoder, "at": self.at}, sort_keys=True,
                          default=str)
        return "network-" + hashlib.sha256(blob.encode()).hexdigest()[:16]


def point_key(point: dict[str, Any], gel: str | None = None) -> str:
    data = dict(point)
    if gel is not None:
        data["gel"] = gel
    return json.dumps(data, sort_keys=True, separators=(",", ":"))


def run_point(sweep: NetworkSweep, point: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """Send ``sweep.symbols`` random symbols at one grid point; one tally record per gel."""
    from hgchan.analysis.statistics import SymbolTally, bit_labels
    from hgchan.network.link import send_network_symbols

    net = network_at(sweep.net, point)
    protocol = sweep.protocol
    if "dtau" in point:
        protocol = protocol.model_copy(update={"dtau": float(point["dtau"])})
    rng = np.random.default_rng([sweep.seed, int(hashlib.sha256(
        point_key(point).encode()).hexdigest()[:8], 16)])
    tallies: dict[str, Any] = {}
    levels = np.asarray(protocol.levels, dtype=float)
    sent_total = 0
    noisy = net.physics.chemical_noise > 0 or net.physics.measurement_noise > 0
    # the noise seeds from their own stream, which the scene's seed also sets (the symbols'
    # stream stays the sweep's and the point's)
    noise_rng = np.random.default_rng([sweep.seed, net.physics.seed, int(hashlib.sha256(
        point_key(point).encode()).hexdigest()[:8], 16)])
    seeds = 0
    t0 = time.perf_counter()
    while sent_total < sweep.symbols:
        n = min(sweep.batch, sweep.symbols - sent_total)
        msgs = [rng.integers(0, protocol.radix, n) for _ in net.senders]
        batch_net = net
        if noisy:  # each batch its own noise: the scene's seed alone would repeat it
            batch_net = net.replace(seed=int(noise_rng.integers(0, 2**31 - 1)))
            seeds += 1
        tx = send_network_symbols(msgs, batch_net, protocol, receiver=sweep.receiver,
                                  decoder=sweep.decoder, at=sweep.at)
        for link in tx.links:
            key = link.name if len(net.senders) == 1 else f"{link.name}<-{net.names[link.sender]}"
            tally = tallies.setdefault(key, SymbolTally(protocol.radix,
                                                        labels=bit_labels(protocol.radix)))
            tally.add(link.sent, link.decoded, levels[link.sent], link.strain,
                      link.periods[-link.sent.size:])
        sent_total += n
    wall = time.perf_counter() - t0
    out = {}
    for key, tally in tallies.items():
        record = tally.to_record()
        record.update(noise_seeds=seeds, wall_time=wall / max(1, len(tallies)), worker="")
        out[key] = record
    return out


def _computed(sweep: NetworkSweep, todo: list[dict[str, Any]], workers: int,
              scheduler: Any) -> Iterator[tuple[dict[str, Any], dict[str, Any]]]:
    """``(point, records)`` of each point, as they finish: here (one worker), on a local
    process pool, or on a Dask cluster (``scheduler``: an address or a
    ``distributed.Client``). Workers only compute; the caller stores."""
    if scheduler is None and workers <= 1:
        for point in todo:
            yield point, run_point(sweep, point)
        return
    if scheduler is not None:
        try:
            import distributed
        except ImportError:
            raise InputError("scheduler", scheduler, "needs dask.distributed: pip install "
                             "'hgchan[dask]'") from None
        own = not isinstance(scheduler, distributed.Client)
        try:
            client = distributed.Client(scheduler, timeout=30) if own else scheduler
        except (OSError, TimeoutError) as err:
            raise InputError("scheduler", scheduler, f"cannot connect: {err}") from None
        futures = {client.submit(run_point, sweep, point, pure=False): i
                   for i, point in enumerate(todo)}
        try:
            for future in distributed.as_completed(list(futures)):
                yield todo[futures[future]], future.result()
        finally:
            for future in futures:
                future.cancel()
            if own:
                client.close()
        return
    import multiprocessing
    import os
    from concurrent.futures import ProcessPoolExecutor, as_completed

    from hgchan.processes import worker_init

    pool = ProcessPoolExecutor(max_workers=workers, initializer=worker_init,
                               initargs=(os.getpid(),),
                               mp_context=multiprocessing.get_context("spawn"))
    try:
        jobs = {pool.submit(run_point, sweep, point): i for i, point in enumerate(todo)}
        for job in as_completed(jobs):
            yield todo[jobs[job]], job.result()
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def run_sweep(sweep: NetworkSweep, path: str | Path, *, command: str = "",
              on_point: Callable[[dict[str, Any], dict[str, Any]], None] | None = None,
              workers: int = 1, scheduler: Any = None) -> dict[str, int]:
    """Compute every grid point not yet in the results file ``path``; returns counts.
    ``workers`` local processes, or a Dask ``scheduler``, compute the points; each is
    stored in the main process as it finishes (a stopped sweep keeps what it stored)."""
    from hgchan import __version__
    from hgchan.analysis.store import ResultStore

    key = sweep.run_key()
    points = sweep.points()
    with ResultStore(path) as store:
        store.reap_dead_invocations()
        store.register_run(key, {
            "hgchan_version": __version__, "scene_name": sweep.net.name,
            "protocol_name": sweep.protocol.name, "scene_toml": "",
            "scene": sweep.net.to_dict(), "protocol_toml": "",
            "protocol": sweep.protocol.model_dump(),
            "settings": {"kind": "network", "symbols": sweep.symbols, "batch": sweep.batch,
                         "seed": sweep.seed, "receiver": sweep.receiver,
                         "decoder": sweep.decoder},
            "grid": sweep.grid_records(), "command": command})
        done_keys = store.finished_cells(key)
        todo = [p for p in points
                if not all(point_key(p, g) in done_keys for g in sweep.links(p))]
        executor = ("serial" if scheduler is None and workers <= 1 else
                    f"{workers} workers" if scheduler is None else "dask")
        inv = store.start_invocation(key, command, sweep.grid_records(), executor,
                                     len(points), len(points) - len(todo))
        computed, status = 0, "failed"
        try:
            claimed = [p for p in todo
                       if store.claim_cell(key, point_key(p), inv) == "claimed"]
            for point, records in _computed(sweep, claimed, workers, scheduler):
                with store.transaction() as c:
                    for gel, record in records.items():
                        store._insert_cell(c, key, point_key(point, gel),
                                           {**point, "gel": gel}, record)
                computed += 1
                if on_point is not None:
                    on_point(point, records)
            status = "done"
        except KeyboardInterrupt:
            status = "interrupted"
            raise
        finally:
            store.end_invocation(inv, computed, 0, status)
    return {"points": len(points), "computed": computed, "skipped": len(points) - len(todo)}


def sweep_table(path: str | Path, sweep: NetworkSweep) -> list[dict[str, Any]]:
    """The stored rows of this sweep: one per (grid point, gel) with SER and its Wilson
    95 % interval."""
    from hgchan.analysis.statistics import wilson_interval
    from hgchan.analysis.store import ResultStore

    rows = []
    with ResultStore(path, create=False) as store:
        for cell in store.cells(sweep.run_key()):
            params = cell["params"] if "params" in cell else json.loads(cell["params_json"])
            n, k = int(cell["symbols"]), int(cell["errors"])
            ci = wilson_interval(k, n)
            rows.append({**params, "symbols": n, "errors": k, "ser": k / n if n else np.nan,
                         "ser_low": ci.low, "ser_high": ci.high})
    return rows


def parse_axes(items: Sequence[str]) -> dict[str, tuple[Any, ...]]:
    """``KEY=V1,V2,...`` items -> the grid (N integers, the others floats)."""
    grid: dict[str, tuple[Any, ...]] = {}
    for item in items:
        key, sep, raw = item.partition("=")
        key = key.strip()
        if not sep or key not in AXES:
            raise InputError("grid", item, f"expected KEY=V1,V2,... with KEY one of "
                             f"{', '.join(AXES)}")
        try:
            cast = int if key == "N" else float
            values = tuple(cast(v) for v in raw.split(",") if v.strip())
        except ValueError:
            raise InputError(f"grid.{key}", raw, "expected comma-separated numbers") from None
        lowest = 0.0 if key in FIELD_AXES else None
        if not all(np.isfinite(v) and (v >= 0 if lowest == 0.0 else v > 0) for v in values):
            raise InputError(f"grid.{key}", raw, "values must be finite and "
                             + ("non-negative" if lowest == 0.0 else "positive"))
        grid[key] = values
    return grid
