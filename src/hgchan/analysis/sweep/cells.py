"""Computing one cell, or one chunk of it (:func:`run_cell`): random messages through the
link until the stopping rule says stop.

Each cell sends random symbol streams through :func:`hgchan.link.send_symbols` (the whole
pipeline, nothing re-implemented here) in messages of ``batch`` symbols until the
:class:`~hgchan.analysis.statistics.StoppingRule` says stop, and tallies a
:class:`~hgchan.analysis.sweep.tallies.CellTally`. A cell the batch path can send
(:mod:`hgchan.fastlink.batch`) goes through it, drawing the same random numbers in the same
order, :data:`CALL_SYMBOLS` symbols per compiled call at most.

Noise: where a cell's scene has ``measurement_noise > 0``, every message gets fresh noise
seeds, so a cell averages over as many noise realisations as it sends messages; with
``noise_seeds = K > 1`` each message is also decoded under K independent noise seeds (the
channel is run K times: :func:`~hgchan.link.send_symbols` has no way to re-observe one
trace).

Messages start from the scene's initial state (X = Y = 0), so the first window of each
message includes the start-up transient: the batch size is part of the protocol being
measured, and is part of the run key.
"""

from __future__ import annotations

import json
import time
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from hgchan.analysis.sweep.seeding import cell_rng, chunk_rng
from hgchan.analysis.sweep.tallies import CellSample, cell_tally
from hgchan.errors import InputError
from hgchan.scenes import SENDER_FIELDS

if TYPE_CHECKING:
    from hgchan.analysis.sweep.tasks import CellTask
    from hgchan.protocols import Protocol
    from hgchan.scenes import Scene

__all__ = ["CALL_SYMBOLS", "ERASURE", "SENDER_FIELDS", "run_cell"]


#: decoded value of a window without a period (= hgchan.decoder.ERASURE)
ERASURE = -1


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


def _sampler(task: CellTask) -> CellSample | None:
    """The sample collector of a cell, or ``None`` (off, or a chunk other than 0)."""
    if task.settings.sample_windows <= 0 or task.chunk not in (None, 0):
        return None
    return CellSample(task.settings.sample_windows)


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
                          tx.decoded.periods, flagged=tx.flags(st.flags))
                if k == 0 and sample is not None and sample.wanted:
                    sample.add(tx)
            noise_used += 1 if scene.measurement_noise > 0 else 0
            if rule.done(tally.symbols, tally.errors):
                break
    return tally, noise_used


#: symbols per compiled call of the batch path: memory and the time between looks at
#: Ctrl-C stay bounded whatever the cell's budget
CALL_SYMBOLS = 5_000

_PLANS: dict[str, Any] = {}




def _batch_plan(task: CellTask, scene: Scene, protocol: Protocol, labels: Any) -> Any:
    """The batch path's plan of a cell (:func:`hgchan.fastlink.batch.batch_plan`), or the
    reason the cell takes the per-message path (cached per process and cell setting)."""
    from hgchan.fastlink.batch import batch_plan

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
    from hgchan.fastlink.batch import send_batch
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

    call_symbols = _call_symbols(plan, st)
    while not rule.done(tally.symbols, tally.errors):
        msgs: list[np.ndarray] = []
        seeds: list[int] = []
        size = 0
        while size < call_symbols:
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
                          tx.decoded.periods, flagged=tx.flags(st.flags))
                first += 1
        for i in range(first):  # the tallied messages of this call, in order
            if sample is None or not sample.wanted:
                break
            sample.add(send(msgs[i], seeds[i]))
        if not msgs:
            break


def _call_symbols(plan: Any, st: Any) -> int:
    """Symbols per compiled call: :data:`CALL_SYMBOLS` at the default scene's cost per
    symbol, fewer where a symbol costs more (a fast gel, chemical noise, a long slot), so
    that every call takes about as long as a default one and Ctrl-C is looked at as often
    (a review: kappa1 = 1000 made one call of 5000 symbols about 7 h, deaf to SIGINT and
    SIGTERM); at least one message."""
    from hgchan import budget

    scene, protocol = plan.scene, plan.protocol
    per_symbol = budget.message_steps(1, protocol.dtau + protocol.guard, st.rtol,
                                      speed=budget.scene_speed(scene),
                                      noise=float(scene.chemical_noise))
    default = budget.message_steps(1, 250.0, 1e-5)
    return max(1, min(CALL_SYMBOLS, int(CALL_SYMBOLS * default / per_symbol)))


def _merge(tally: Any, res: Any, messages: Sequence[np.ndarray] = ()) -> None:
    """Add a :class:`~hgchan.fastlink.batch.BatchResult` (the same sums) to a tally, and
    the window periods it kept of the tallied ``messages`` to its soft histogram (no
    flags: the batch path keeps no window status)."""
    tally.add_partial(res.partial())
    if getattr(tally, "soft", None) is not None and len(messages):
        sent = np.concatenate([np.asarray(m, dtype=int) for m in messages])
        tally.soft.add(sent, np.asarray(res.periods, dtype=float)[:sent.size])
