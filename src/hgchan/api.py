"""hgchan from Python: the calls a notebook needs, each taking names or objects.

Everything here is also reachable as ``hgchan.<name>`` (imported lazily, so ``import
hgchan`` stays light)::

    import hgchan

    tx = hgchan.send("PRR")                            # the paper's scene and protocol
    tx = hgchan.send("PRR", scene="paper-send-signal", Q=10, dtau=60,
                     receiver="crossing-times", decoder="viterbi")
    tx.ok, tx.decoded_text, tx.symbol_errors           # the verdict
    tx                                                 # a table in a notebook

    scene = hgchan.load_scene("paper-send-signal").replace(Q=10)
    table = hgchan.sweep({"Q": [1, 10, 40], "dtau": [60, 120]}, max_symbols=2000)

    net = hgchan.load_network("chain-3")
    result = hgchan.send_network("PRR", net)

Keyword arguments that are not options of the call are scene or protocol fields, as with
``--set`` on the command line (``Q=10``, ``dtau=60``, ``measurement_noise=0.05``); a
field both objects have is written ``scene__name`` or ``protocol__name``. The command
line's ``send``, ``sweep`` and ``network send`` call these same functions.

Why a pandas DataFrame for sweeps: a sweep's result is a table of cells, one row each,
with the grid axes as columns beside SER, its confidence interval and the counts. A grid
may list its points freely (not only a full product), so a table fits where an array
over the axes would need missing entries; ``table.pivot(index="Q", columns="dtau",
values="ser")`` gives the map.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from hgchan.errors import InputError

if TYPE_CHECKING:
    from hgchan.link import Transmission
    from hgchan.network.scene import NetworkScene
    from hgchan.protocols import Protocol
    from hgchan.scenes import Scene

__all__ = ["load_scene", "load_protocol", "load_network", "paper", "send", "send_network",
           "sweep", "split_fields"]

DEFAULT_SCENE = "paper-send-signal"
DEFAULT_PROTOCOL = "paper-ternary"


def split_fields(changes: Mapping[str, Any], network: bool = False
                 ) -> tuple[dict[str, Any], dict[str, Any]]:
    """Keyword fields into ``(scene changes, protocol changes)`` by name, as ``--set``.
    ``network``: the scene is a network's, which also takes ``topology``,
    ``reference_gap``, ``gels``, ``edges``, ``pool`` and one field of one table
    (``**{"gels[1].position": 30.0}``, ``**{"pool.G": 10.0}``).

    >>> split_fields({"Q": 10, "dtau": 60})
    ({'Q': 10}, {'dtau': 60})
    >>> split_fields({"scene__name": "x", "protocol__name": "y"})
    ({'name': 'x'}, {'name': 'y'})
    >>> split_fields({"colour": 1})
    Traceback (most recent call last):
    ...
    hgchan.errors.InputError: colour: is neither a scene nor a protocol field (got 1)
    """
    from hgchan.network.scene import is_change_key
    from hgchan.protocols import Protocol
    from hgchan.scenes import Scene

    scene: dict[str, Any] = {}
    protocol: dict[str, Any] = {}
    for key, value in changes.items():
        if key.startswith("scene__"):
            scene[key.removeprefix("scene__")] = value
        elif key.startswith("protocol__"):
            protocol[key.removeprefix("protocol__")] = value
        elif key in Scene.model_fields and key in Protocol.model_fields:
            raise InputError(key, value, f"is both a scene and a protocol field: write "
                             f"scene__{key} or protocol__{key}")
        elif key in Scene.model_fields or (network and is_change_key(key)):
            scene[key] = value
        elif key in Protocol.model_fields:
            protocol[key] = value
        else:
            raise InputError(key, value, "is neither a scene nor a protocol field")
    return scene, protocol


def load_scene(scene: str | Path | Scene = DEFAULT_SCENE, **changes: Any) -> Scene:
    """A built-in scene by name, a TOML file, or a :class:`~hgchan.scenes.Scene`, with
    ``changes`` (scene fields) applied and validated.

    >>> load_scene(Q=10).Q
    10.0
    """
    from hgchan.scenes import Scene, load_scene as _load

    if isinstance(scene, Scene):
        return scene.replace(**changes) if changes else scene
    return _load(scene, changes or None, network_hint=NETWORK_HINT)


#: what :func:`load_scene` says of a network scene (``{scene}``: its name or file)
NETWORK_HINT = ("load it with hgchan.load_network({scene!r}) and send through it with "
                "hgchan.send_network(text, {scene!r})")


def load_protocol(protocol: str | Path | Protocol = DEFAULT_PROTOCOL, **changes: Any
                  ) -> Protocol:
    """A built-in protocol by name, a TOML file, or a
    :class:`~hgchan.protocols.Protocol`, with ``changes`` applied and validated.

    >>> load_protocol(dtau=60).dtau
    60.0
    """
    from hgchan.protocols import Protocol, load_protocol as _load

    if isinstance(protocol, Protocol):
        return protocol.replace(**changes) if changes else protocol
    return _load(protocol, changes or None)


def load_network(scene: str | Path | NetworkScene = "chain-3", **changes: Any
                 ) -> NetworkScene:
    """A built-in network scene by name (``hgchan network list``), a TOML file, or a
    :class:`~hgchan.network.scene.NetworkScene`, with ``changes`` applied: physics fields
    and every key ``--set`` takes (``topology="edges"``, ``**{"gels[1].position": 30.0}``).

    >>> load_network("chain-3", **{"gels[rx].kappa": 1.2}).gels[2].kappa
    1.2
    """
    from hgchan.network.scene import NetworkScene, load_network as _load

    if isinstance(scene, NetworkScene):
        return scene.replace(**changes) if changes else scene
    return _load(scene, changes or None)


def _scene_and_protocol(scene: Any, protocol: Any, changes: Mapping[str, Any]
                        ) -> tuple[Scene, Protocol]:
    scene_changes, protocol_changes = split_fields(changes)
    return load_scene(scene, **scene_changes), load_protocol(protocol, **protocol_changes)


def send(text: str, scene: str | Path | Scene = DEFAULT_SCENE,
         protocol: str | Path | Protocol = DEFAULT_PROTOCOL, *,
         receiver: str = "zero-crossing", decoder: str = "formula", sync: str = "known",
         model: str | None = None, rtol: float | None = None,
         channel_options: Mapping[str, Any] | None = None, **fields: Any) -> Transmission:
    """Send ``text`` through the channel and decode it; the
    :class:`~hgchan.link.Transmission` (``.ok``, ``.decoded_text``, ``.symbol_errors``,
    ``.windows``, ``.trace``; a table in a notebook).

    Args:
        text: the message.
        scene, protocol: names, TOML files or objects.
        receiver, decoder: registered names (``hgchan.receiver.receiver_names()``,
            ``hgchan.decoder.decoder_names()``).
        sync: ``"known"`` (frame start and clock known) or ``"preamble"``.
        model: a channel model by name (``"reduced"``, ``"full"``); default the cheapest
            model that represents the scene.
        rtol: the integrator's relative tolerance (atol = rtol * 1e-3).
        channel_options: further options of the channel model.
        fields: scene or protocol fields (``Q=10``, ``dtau=60``; module docstring).
    """
    from hgchan.decoder import check_decoder_name
    from hgchan.link import send as _send
    from hgchan.receiver import make_receiver

    sc, pr = _scene_and_protocol(scene, protocol, fields)
    check_decoder_name(decoder)
    make_receiver(receiver)
    if sync not in ("known", "preamble"):
        raise InputError("sync", sync, "must be one of known, preamble")
    if model is not None:
        from hgchan.effects import counterpart

        sc, _ = counterpart(sc, model)
    options = dict(channel_options or {})
    if rtol is not None:
        options.setdefault("rtol", rtol)
        options.setdefault("atol", rtol * 1e-3)
    return _send(text, sc, pr, decoder=decoder, receiver=receiver, model=model, sync=sync,
                 **options)


def send_network(text: str, scene: str | Path | NetworkScene = "chain-3",
                 protocol: str | Path | Protocol = DEFAULT_PROTOCOL, *,
                 receiver: str = "zero-crossing", decoder: str = "calibrated",
                 access: str = "joint", at: Sequence[str] | str | None = None,
                 sync: str | None = None, **fields: Any) -> Any:
    """Send ``text`` from the sender gel(s) of a network scene and decode it at every
    receiving gel; the :class:`~hgchan.network.link.NetworkTransmission` (``.links``:
    one verdict per decoded gel; ``.to_dict()``). ``at``: the gels to decode at, by name,
    or ``"all"`` (relays and passive gels too); default the receivers. ``sync``:
    ``"known"`` or ``"preamble"`` (default: preamble when a held gel starts late or runs on
    a wrong clock)."""
    from hgchan.network.link import send_network as _send

    scene_changes, protocol_changes = split_fields(fields, network=True)
    net = load_network(scene, **scene_changes)
    pr = load_protocol(protocol, **protocol_changes)
    if isinstance(at, str):
        at = [a.strip() for a in at.split(",") if a.strip()]
    return _send(text, net, pr, decoder=decoder, receiver=receiver, access=access, at=at,
                 sync=sync)


def _grid_items(grid: Mapping[str, Sequence[Any]]) -> list[str]:
    """``{"Q": [1, 10]}`` -> ``["Q=1,10"]`` (values as TOML literals)."""
    if not isinstance(grid, Mapping) or not grid:
        raise InputError("grid", grid, "must be a mapping of field -> list of values, "
                         "such as {'Q': [1, 10], 'dtau': [60, 120]}")
    items = []
    for key, values in grid.items():
        if isinstance(values, (str, bytes)) or not isinstance(values, Sequence) \
                and not hasattr(values, "tolist"):
            raise InputError(f"grid.{key}", values, "must be a list of values")
        values = values.tolist() if hasattr(values, "tolist") else list(values)
        if not values:
            raise InputError(f"grid.{key}", values, "needs at least one value")
        items.append(f"{key}=" + ",".join(json.dumps(v) for v in values))
    return items


def sweep(grid: Mapping[str, Sequence[Any]], scene: str | Path | Scene = DEFAULT_SCENE,
          protocol: str | Path | Protocol = DEFAULT_PROTOCOL, *,
          receiver: str = "zero-crossing", decoder: str = "formula",
          target_errors: int = 100, max_symbols: int = 10_000, batch: int = 50,
          seed: int = 0, sync: str = "known", rtol: float = 1e-5, workers: int = 1,
          results: str | Path | None = None, flags: str = "status",
          **fields: Any) -> Any:
    """Symbol error rate over a grid, as a pandas DataFrame: one row per cell, the grid
    axes as columns, then ``ser``, ``ser_low``, ``ser_high`` (the 95 % interval),
    ``errors``, ``symbols``, ``erasures``, ``ber`` and the rest of ``hgchan sweep
    --json``'s cell fields.

    The stopping rule is the field's (``sim_ber`` in MATLAB's and Sionna's style): each
    cell sends messages of ``batch`` symbols until it has seen ``target_errors`` symbol
    errors or sent ``max_symbols`` symbols, whichever comes first (an early stop).

    Args:
        grid: field -> values (``{"Q": [1, 10, 40], "dtau": [60, 120]}``): every
            combination is a cell. Fields as for ``--grid``.
        results: a SQLite results file to keep (and resume) the cells in; default a
            temporary one, removed afterwards (an interrupted sweep then keeps nothing,
            and its :class:`~hgchan.errors.Interrupted` says so).
        workers: local worker processes (capped by the usable cores).
        flags: the flag rule of the ``unflagged_errors`` and ``flagged_right`` counts,
            ``"status"`` or ``"posterior"`` (:meth:`hgchan.link.Transmission.flags`).
        fields: scene or protocol fields held fixed over the grid.
    """
    import tempfile

    from hgchan.analysis.store import ResultStore
    from hgchan.analysis.sweep import (SweepSettings, cell_tasks, parse_grid, run_sweep,
                                       summarize_cell)
    from hgchan.budget import cap_workers

    try:
        import pandas as pd
    except ImportError:  # pragma: no cover - pandas is a dependency
        raise InputError("sweep", "pandas", "needs pandas (pip install pandas)") from None
    sc, pr = _scene_and_protocol(scene, protocol, fields)
    axes = parse_grid(_grid_items(grid))
    settings = SweepSettings(seed=seed, batch=batch, target_errors=target_errors,
                             max_symbols=max_symbols, decoder=decoder, receiver=receiver,
                             sync=sync, rtol=rtol, flags=flags)
    tasks = cell_tasks(sc, pr, axes, settings)
    workers, _ = cap_workers(int(workers), "workers")
    # on a temporary store an interruption keeps nothing: the directory goes with it
    resume = ("the same call resumes" if results is not None else "a temporary file, "
              "removed: nothing was kept; pass results=FILE to keep the cells and resume")
    with tempfile.TemporaryDirectory(prefix="hgchan-sweep-") as tmp:
        path = Path(results) if results is not None else Path(tmp) / "cells.sqlite"
        with ResultStore(path) as store:
            summary = run_sweep(store, sc, pr, axes, settings, workers=workers,
                                command="hgchan.sweep", resume=resume)
            cells = {c["cell_key"]: c for c in store.cells(summary.run_key)}
    rows = [summarize_cell(cells[t.cell_key]) for t in tasks if t.cell_key in cells]
    table = pd.DataFrame(rows)
    table.attrs.update(scene=sc.name, protocol=pr.name, receiver=receiver, decoder=decoder,
                       target_errors=target_errors, max_symbols=max_symbols,
                       failed=[k for k, _ in summary.failed])
    return table


def paper(out: str | Path = "paper", *, quick: bool = False, only: str | None = None,
          on_runner: Any = None, on_figures: Any = None) -> Any:
    """The paper's figures and claims in one call (``hgchan paper``): runs the runners,
    draws every figure into ``out`` and writes ``report.md`` and ``report.json`` there.
    Returns the report (``.paper_claims()``, ``.checks()``, ``.summary_lines()``,
    ``.to_dict()``; each figure's ``image`` is its PNG's name in ``out``).

    Args:
        quick: coarse grids and short runs (under a minute on two cores).
        only: a comma-separated subset of the runners (``"equations,vary_q"``).
        on_runner: called ``(name, figures, wall, cpu)`` after each runner.
        on_figures: called ``(count, wall, cpu)`` once the figures are drawn.
    """
    import time

    from hgchan.analysis.paper import run_paper, runner_names, write_report
    from hgchan.plotting.paper import draw

    if not str(out).strip():
        raise InputError("out", str(out), "must name a directory (an empty name would "
                         "write into the current one; give . for that)")
    out = Path(out)
    names = runner_names(only) if only is not None else None
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError("out", str(out), f"cannot be created ({exc.strerror or exc})"
                         ) from None
    report = run_paper(quick=quick, only=names, on_runner=on_runner)
    t0, c0 = time.perf_counter(), time.process_time()
    for figure in report.figures:
        path = draw(figure, out)
        figure.image = path.name if path is not None else None
    if on_figures is not None:
        on_figures(sum(1 for f in report.figures if f.image), time.perf_counter() - t0,
                   time.process_time() - c0)
    report.files = write_report(report, out)
    return report
