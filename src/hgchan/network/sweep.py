r"""Symbol error rate per link of a network over a grid: chain length N, coupling Q, gap,
symbol duration, stored in the sweeps' SQLite results file (resumable).

Each grid point builds the network from the scene (:func:`network_at`), sends random symbol
messages from the sender(s) through it (:func:`~hgchan.network.link.send_network_symbols`)
and tallies each decoded gel on its own (:class:`~hgchan.analysis.statistics.SymbolTally`)
until the symbol budget is spent. One results row per (grid point, gel): the cell key is the
grid values plus ``gel``, so ``hgchan export`` lists them, and a rerun of the same command
skips the finished points (:class:`~hgchan.analysis.store.ResultStore`: one transaction per
point, so Ctrl-C or ``kill -9`` loses only the point being computed).

Axes: ``N`` (rows only: the row grown or shortened to N gels at its spacing, the sender
first, the receiver last, passive gels between; only a row that says nothing a new gel
would lose: one sender, passive gels, one receiver, equal gaps, no gel's own fields; any
other scene is refused, exit 2), ``Q`` (the scene's coupling at the reference gap),
``gap`` (the first gap of a row or of the edges; every other gap scales with it, and
every gel keeps its role and fields; a pool is refused), ``dtau`` (the protocol's), and
the noise fields
``chemical_noise`` and ``measurement_noise`` (zero allowed; each batch of a noisy point
draws its own seed).
"""

from __future__ import annotations

import contextlib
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
    """The network of one grid point (module docstring). ``N`` and ``gap`` change the
    scene's own gels and never drop one (:func:`_rescaled`, :func:`_grown`)."""
    from hgchan.network.scene import check_unused_changes, network_from_dict

    data = net.to_dict()
    if "Q" in values:
        try:  # Q of a pool with a [pool] table, or of edges with Qs of their own: unused
            check_unused_changes(data, {"Q": float(values["Q"])})
        except InputError as exc:
            raise InputError("grid.Q", values["Q"], exc.message) from None
        data["Q"] = float(values["Q"])
    for key in FIELD_AXES:
        if key in values:
            data[key] = float(values[key])
    if "N" in values:
        data["gels"] = _grown(net, int(values["N"]))
    if "gap" in values:
        scaled = _rescaled(network_from_dict(data), float(values["gap"]))
        data.update(scaled)
    return network_from_dict(data)


def _first_gap(net: NetworkScene) -> float:
    """The gap the ``gap`` axis sets: a row's first (in position order), or the first
    edge's that has a gap."""
    if net.topology == "row":
        order = sorted(range(net.n), key=lambda i: net.gels[i].position)
        return net.gels[order[1]].position - net.gels[order[0]].position - 1.0
    return next(float(e.gap) for e in net.edges if e.gap is not None)


def _rescaled(net: NetworkScene, gap: float) -> dict[str, Any]:
    r"""The ``gels`` (a row) or ``edges`` of ``net`` with every gap scaled by
    :math:`s = \ell/\ell_1`, the axis value over the first gap (:func:`_first_gap`):
    a uniform row gets this gap everywhere, an uneven one (``relay-row``'s weak links) keeps
    its ratios. Every gel keeps its name, role and fields; a row's first gel stays where it
    is. An edge with a coupling of its own keeps it. A pool has no gap: refused."""
    if net.topology == "pool":
        raise InputError("grid.gap", gap, f"scene {net.name!r} is a pool, whose gels "
                         "couple through conductances G, not gaps; sweep Q instead")
    if net.topology == "edges" and all(e.gap is None for e in net.edges):
        raise InputError("grid.gap", gap, f"no edge of scene {net.name!r} has a gap (each "
                         "has a Q of its own); sweep Q instead")
    scale = gap / _first_gap(net)
    if net.topology == "edges":
        return {"edges": [e.model_copy(update={"gap": e.gap * scale}).model_dump(
            exclude_none=True) if e.gap is not None else e.model_dump(exclude_none=True)
            for e in net.edges]}
    order = sorted(range(net.n), key=lambda i: net.gels[i].position)
    pos = {order[0]: float(net.gels[order[0]].position)}
    for a, b in zip(order, order[1:]):
        pos[b] = pos[a] + 1.0 + scale * (net.gels[b].position - net.gels[a].position - 1.0)
    return {"gels": [{**g.model_dump(exclude_none=True), "position": pos[k]}
                     for k, g in enumerate(net.gels)]}


def _grown(net: NetworkScene, n: int) -> list[dict[str, Any]]:
    """The ``gels`` of ``net`` as a row of ``n``: the sender first, the receiver last,
    passive gels between at the row's spacing. Only a scene that says nothing more can
    grow without losing what it says: a row of one sender, passive gels and one receiver at
    its ends, with equal gaps and no field of a gel's own (``kappa``, ``levels``, timing);
    anything else is refused, naming the axis, the value and why."""
    from hgchan.network.scene import Gel

    def refuse(why: str) -> InputError:
        return InputError("grid.N", n, f"N rebuilds the row; scene {net.name!r} {why}")

    if net.topology != "row":
        raise refuse(f"is {net.topology!r}, not a row")
    if not 2 <= n:
        raise InputError("grid.N", n, "a row has at least two gels")
    order = sorted(range(net.n), key=lambda i: net.gels[i].position)
    roles = [net.gels[i].role for i in order]
    if roles != ["sender"] + ["passive"] * (net.n - 2) + ["receiver"]:
        raise refuse(f"has roles {roles} in position order; only a row of one sender, "
                     "passive gels and one receiver grows without dropping a gel")
    plain = set(Gel.model_fields) - {"name", "role", "position"}
    for k, g in enumerate(net.gels):
        own = [f for f in sorted(plain) if getattr(g, f) != Gel.model_fields[f].default]
        if own:
            raise refuse(f"gives gel {g.name!r} fields of its own ({', '.join(own)}), "
                         "which new gels would not have")
    gaps = [net.gels[b].position - net.gels[a].position - 1.0
            for a, b in zip(order, order[1:])]
    if max(gaps) - min(gaps) > 1e-9 * max(gaps):
        raise refuse(f"has unequal gaps ({min(gaps):g} to {max(gaps):g} a0); a grown row "
                     "would not know which to use")
    first, last = net.gels[order[0]], net.gels[order[-1]]
    kept = [net.gels[i].name for i in order[1:-1]][:n - 2]
    taken = {first.name, last.name, *kept}
    names = list(kept)
    # a new gel is g<k>, k its place in the row counted from 1 at the sender (chain-3's
    # tx, g2, rx grows to tx, g2, g3, ..., rx; it gave g2, g2_2, g3 before)
    for k in range(len(kept) + 2, n):
        name = next(c for c in itertools.chain([f"g{k}"], (f"g{k}_{j}" for j in
                                                            itertools.count(2)))
                    if c not in taken)
        names.append(name)
        taken.add(name)
    step = 1.0 + gaps[0]
    x0 = float(first.position)
    return ([{"name": first.name, "role": "sender", "position": x0}]
            + [{"name": name, "role": "passive", "position": x0 + (k + 1) * step}
               for k, name in enumerate(names)]
            + [{"name": last.name, "role": "receiver", "position": x0 + (n - 1) * step}])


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
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or not (
                0 <= self.seed < 2**63):  # numpy's seed sequence: exit 1 at --seed -1
            raise InputError("seed", self.seed, "must be an integer in [0, 2**63)")
        for dtau in self.grid.get("dtau", ()):  # the protocol's bounds, as --set dtau has
            try:
                self.protocol.replace(dtau=float(dtau))
            except InputError as exc:
                raise InputError("grid.dtau", dtau, exc.message) from None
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

    from hgchan.processes import stop_pool, worker_init

    pool = ProcessPoolExecutor(max_workers=workers, initializer=worker_init,
                               initargs=(os.getpid(),),
                               mp_context=multiprocessing.get_context("spawn"))
    finished = False
    try:
        jobs = {pool.submit(run_point, sweep, point): i for i, point in enumerate(todo)}
        for job in as_completed(jobs):
            yield todo[jobs[job]], job.result()
        finished = True
    finally:  # stopped (a signal, an error, the caller): the points in flight stop too
        stop_pool(pool, finished)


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
            # closed on the way out, whatever stops the loop: the workers stop at once
            # (a generator left to the garbage collector keeps its pool running)
            with contextlib.closing(_computed(sweep, claimed, workers, scheduler)) as results:
                for point, records in results:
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

    # the run key is the scene, protocol and budget, not the grid: a file may hold the
    # points of other grids of the same scene (another axis: a KeyError, exit 1, before)
    mine = {point_key(p) for p in sweep.points()}
    rows = []
    with ResultStore(path, create=False) as store:
        for cell in store.cells(sweep.run_key()):
            params = cell["params"] if "params" in cell else json.loads(cell["params_json"])
            if point_key({k: v for k, v in params.items() if k != "gel"}) not in mine:
                continue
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
        if key in grid:  # the second one replaced the first
            raise InputError("grid", item, f"axis {key} is given twice: give its values "
                             "in one --grid")
        try:
            cast = int if key == "N" else float
            values = tuple(cast(v) for v in raw.split(",") if v.strip())
        except ValueError:
            raise InputError(f"grid.{key}", raw, "expected comma-separated numbers") from None
        from hgchan.network.scene import MAX_GELS

        if key == "N" and any(v > MAX_GELS for v in values):
            raise InputError("grid.N", raw, f"a row has at most {MAX_GELS} gels")
        lowest = 0.0 if key in FIELD_AXES else None
        if not all(np.isfinite(v) and (v >= 0 if lowest == 0.0 else v > 0) for v in values):
            raise InputError(f"grid.{key}", raw, "values must be finite and "
                             + ("non-negative" if lowest == 0.0 else "positive"))
        grid[key] = values
    return grid
