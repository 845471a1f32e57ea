"""Channel base class, registry and the trace a channel returns.

How to add a channel model (py-pde/scipy style: one subclass in one file):

1. In a new public module of this package (``hgchan/channel/my_model.py``; every public
   module here is imported when the registry is first read), subclass :class:`Channel`,
   set ``name = "my-model"`` (registers it; a name taken by another class is an error) and
   a docstring with the equations in ``.. math::``. A model of networks of gels sets
   ``networks = True``: it is offered network scenes only, the two-gel models the rest.
2. Implement :meth:`Channel.supports` (can this model represent a scene's effects?) and
   :meth:`Channel.cost` (relative cost; :func:`channel_for` picks the cheapest that supports).
3. Implement :meth:`Channel.transmit`: :class:`~hgchan.transmitter.StrainSchedule` in,
   :class:`ChannelTrace` out. Locate threshold crossings as events, check every run for
   NaN and negative concentrations and raise :class:`~hgchan.errors.NumericalError` naming
   the scene, time and variable.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from hgchan.errors import InputError

if TYPE_CHECKING:
    from hgchan.scenes import Scene
    from hgchan.transmitter import StrainSchedule

EVENT_KINDS = {0: "reswell", 1: "deswell", 2: "slide-in", 3: "slide-out", 4: "strain"}


@dataclass(frozen=True)
class EventLog:
    """Discrete events of a run: threshold switches, sliding, strain steps.

    Attributes:
        t: event times.
        gel: 0 for gel 1 (receiver), 1 for gel 2 (sender).
        kind: one of ``EVENT_KINDS`` values.
        merged: True where the switch was merged with the other gel's, within round-off.
    """

    t: np.ndarray
    gel: np.ndarray
    kind: np.ndarray
    merged: np.ndarray

    def select(self, kind: str, gel: int | None = None) -> np.ndarray:
        """Times of the events of one kind (and gel)."""
        mask = self.kind == kind
        if gel is not None:
            mask &= self.gel == gel
        return self.t[mask]

    def __len__(self) -> int:
        return len(self.t)

    def to_records(self) -> list[dict[str, Any]]:
        return [{"t": float(t), "gel": int(g) + 1, "kind": str(k), "merged": bool(m)}
                for t, g, k, m in zip(self.t, self.gel, self.kind, self.merged)]


@dataclass
class ChannelTrace:
    """Time series a channel returns: per-gel concentrations, polymer fraction, width.

    Arrays of per-gel quantities have shape ``(n, 2)``: column 0 is gel 1 (receiver),
    column 1 gel 2 (sender). At an event the trace holds two samples at the same time,
    before and after the switch, so the width's jump is exact.
    """

    scene: str
    model: str
    t: np.ndarray
    X: np.ndarray
    Y: np.ndarray
    Phi: np.ndarray
    width: np.ndarray
    strain: np.ndarray
    events: EventLog
    stats: dict[str, float] = field(default_factory=dict)
    extra: dict[str, Any] = field(default_factory=dict)
    """Model-specific series (full model: Y at the walls and interfaces, snapshots)."""

    @property
    def receiver_width(self) -> np.ndarray:
        return self.width[:, 0]


class Channel(ABC):
    """A model of the two-gel channel: strain schedule in, gel trajectories out."""

    name: ClassVar[str] = ""
    networks: ClassVar[bool] = False
    """True for a model of N-gel networks (:mod:`hgchan.network`), which takes network
    scenes only; the two-gel models never see one."""
    _registry: ClassVar[dict[str, type[Channel]]] = {}

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        from hgchan.registry import register

        register(Channel._registry, "channel", cls)

    def __init__(self, scene: Scene, **options: Any):
        self.scene = scene
        self.options = options

    @classmethod
    @abstractmethod
    def supports(cls, scene: Scene) -> str | None:
        """``None`` if the model represents all of the scene's effects, else the reason."""

    @classmethod
    def cost(cls) -> float:
        """Relative cost; :func:`channel_for` takes the cheapest model that supports a scene."""
        return 1.0

    @abstractmethod
    def transmit(self, schedule: StrainSchedule) -> ChannelTrace:
        """Simulate the channel driven by a strain schedule."""

    def check_budget(self, duration: float, columns: int, *, rtol: float,
                     record: bool | str = True, gels: int = 2,
                     per_tau: float | None = None) -> float:
        """Refuse (:class:`InputError`, exit 2) a run whose memory estimate exceeds the
        limit (:mod:`hgchan.budget`), before it starts; returns the estimate in bytes. A
        model calls it at the top of :meth:`transmit` with its trace row's ``columns``
        (``record="receiver"``: the receiver's record, :func:`hgchan.budget.record_bytes`;
        ``per_tau``: the rows per tau it keeps, when not the reduced model's, at the
        scene's :func:`hgchan.budget.scene_speed`). The reduced model's rate is
        :func:`hgchan.budget.rows_per_tau` at the scene's speed and chemical noise, and
        the receiver's record's rate grows with the speed too; a run of more than
        :data:`hgchan.budget.MAX_FAST_STEPS` steps' work is refused as well."""
        from hgchan import budget

        from hgchan.receiver.sensor import NOISE_FRAME

        physics = getattr(self.scene, "physics", self.scene)
        frame = float(getattr(physics, "frame_interval", 0.0) or 0.0)
        if frame == 0 and float(getattr(physics, "measurement_noise", 0.0) or 0.0) > 0:
            frame = NOISE_FRAME  # a noisy sensor with no camera set samples this often
        speed = budget.scene_speed(self.scene)
        noise = float(getattr(physics, "chemical_noise", 0.0) or 0.0)
        if per_tau is None:  # the reduced model's rate, at this scene's speed and noise
            per_tau = budget.rows_per_tau(rtol, gels, noise=noise, speed=speed)
        slower = " or ".join(
            ([] if speed <= 1 else ["slow the fastest gel (kappa, A, B)"])
            + ([] if noise <= 0 else ["lower chemical_noise"]))
        what = f"the {self.name} model"
        budget.check_fast_steps(duration, per_tau, what=what, gels=gels,
                                hint=slower or "use a larger rtol")
        return budget.check_run(duration, rtol, columns if record else None,
                                what=what, frame_interval=frame, gels=gels,
                                compact=record == "receiver", per_tau=per_tau, speed=speed,
                                slower=slower)


def strain_segments(scene: Scene, schedule: StrainSchedule
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(switch_times, E, Phi2_minus, Phi2_plus)`` per slot: the sender's interface
    equilibria from the compression law, solved once per distinct strain level."""
    from hgchan.physics.compression import compressed_polymer_fraction

    levels = np.asarray(schedule.levels, dtype=float)
    table = {float(e): (compressed_polymer_fraction(e, 1.0, scene.m),
                        compressed_polymer_fraction(e, scene.Phi_inf, scene.m))
             for e in np.unique(levels)}
    return (np.asarray(schedule.switch_times, dtype=float), levels,
            np.array([table[float(e)][0] for e in levels]),
            np.array([table[float(e)][1] for e in levels]))


def registered_channels() -> dict[str, type[Channel]]:
    _load_builtin()
    return dict(Channel._registry)


_loaded: list[bool] = []


def _load_builtin() -> None:
    """Import every public module of this package once, so that each model in it
    registers (the models import their kernels and py-pde lazily: this is cheap)."""
    if _loaded:
        return
    import importlib
    import pkgutil

    import hgchan.channel as package

    for info in pkgutil.iter_modules(package.__path__):
        if not info.name.startswith("_"):  # the kernels are private and compiled: not here
            importlib.import_module(f"hgchan.channel.{info.name}")
    _loaded.append(True)


def channel_for(scene: Scene, model: str | None = None, **options: Any) -> Channel:
    """The cheapest channel model that represents all of a scene's effects.

    Args:
        scene: the scene.
        model: a model name to force (its ``supports`` must accept the scene).
        options: passed to the model (tolerances, ...).
    """
    network = bool(getattr(scene, "is_network", False))
    channels = {k: c for k, c in registered_channels().items() if c.networks == network}
    if model is not None:
        if model not in channels:
            raise InputError("model", model, f"unknown channel; known: {', '.join(channels)}")
        reason = channels[model].supports(scene)
        if reason:
            raise InputError("model", model, f"cannot represent scene {scene.name!r}: {reason}")
        return channels[model](scene, **options)
    reasons = []
    for cls in sorted(channels.values(), key=lambda c: c.cost()):
        reason = cls.supports(scene)
        if reason is None:
            return cls(scene, **options)
        reasons.append(f"{cls.name}: {reason}")
    raise InputError("scene", scene.name, "no channel model represents this scene ("
                     + "; ".join(reasons) + ")")
