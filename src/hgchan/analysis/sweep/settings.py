"""Run settings of a sweep: everything besides scene, protocol and grid that fixes a cell's
result (:class:`SweepSettings`), and the run key that names them in the results file
(:func:`run_key`).

Setting axes: ``receiver``, ``sync`` and ``decoder`` may be grid axes too
(:data:`SETTING_AXES`; ``--grid receiver=zero-crossing,crossing-times``). They are part of
the cell key but not of its seed (the seed's ``cell_key``,
:mod:`~hgchan.analysis.sweep.seeding`, is then the key of the scene and protocol values
alone, :attr:`~hgchan.analysis.sweep.tasks.CellTask.rng_key`): every receiver decodes the
same messages, and a ``zero-crossing`` cell has the counts of the grid without the axis. A
cell the batch path cannot send (another receiver, ``sync = "preamble"``:
:func:`hgchan.fastlink.batch.batch_unsupported`) goes through
:func:`hgchan.link.send_symbols` with that receiver and sync.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from hgchan.analysis.sweep.seeding import check_seed
from hgchan.errors import InputError, checked

if TYPE_CHECKING:
    from hgchan.protocols import Protocol
    from hgchan.scenes import Scene

__all__ = ["MAX_NOISE_SEEDS", "SETTING_AXES", "SweepSettings", "check_setting",
           "model_record", "run_key"]


#: grid axes that are run settings (:class:`SweepSettings` fields), not scene or protocol
#: fields: each cell of such an axis runs with that setting replaced. They are part of the
#: cell key (stored, shown in tables) but not of the cell's seed: cells that differ only in
#: them send the same messages (common random numbers), so ``receiver=zero-crossing`` on
#: a receiver axis gives the counts of the same grid without the axis
SETTING_AXES = ("receiver", "sync", "decoder")


#: noise seeds a message may be decoded under (each decodes it once more)
MAX_NOISE_SEEDS = 10_000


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
    #: cells the batch path can send take it (:mod:`hgchan.fastlink.batch`: same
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
    #: the flag rule a cell's flag counts use (:meth:`hgchan.link.Transmission.flags`):
    #: ``"status"`` (the window status ``send`` reports) or ``"posterior"``
    flags: str = "status"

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
        from hgchan.link import FLAG_RULES

        if self.flags not in FLAG_RULES:
            raise InputError("flags", self.flags, f"must be one of {', '.join(FLAG_RULES)}")

    def to_dict(self) -> dict[str, Any]:
        out = {"seed": self.seed, "batch": self.batch, "noise_seeds": self.noise_seeds,
               "target_errors": self.target_errors, "max_symbols": self.max_symbols,
               "decoder": self.decoder, "rtol": self.rtol, "atol": self.rtol * 1e-3,
               "model": self.model, "settle_periods": 1}
        if not self.batched:  # only then: the run keys of earlier stores stay valid
            out["batched"] = False
        for key, default in (("receiver", "zero-crossing"), ("sync", "known"),
                             ("flags", "status")):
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


def model_record(model: Any) -> dict[str, Any]:
    return {k: v for k, v in model.model_dump().items()
            if not (k in _KEY_DEFAULTS and v == _KEY_DEFAULTS[k])}


def run_key(scene: Scene, protocol: Protocol, settings: SweepSettings) -> str:
    """Hash of what fixes every cell's result except the grid (scene, protocol, settings)."""
    blob = json.dumps({"scene": model_record(scene), "protocol": model_record(protocol),
                       "settings": settings.to_dict(), "schema": 1}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:20]
