r"""The receiver's sensor: what a lab camera makes of gel 1's width.

The channel gives the width :math:`a_1(t)` exactly (the reduced model as a piecewise
constant record with jump pairs). A lab measures it with a camera; four observation models,
each one scene field, off by default (declared in :mod:`hgchan.effects`), are applied in
this order by :meth:`Sensor.observe`:

1. **Frames** (``frame_interval`` :math:`\Delta t_s` [tau]): the width is sampled at
   :math:`t_j = t_0 + j\,\Delta t_s` (point samples, :math:`t_j < t_N`; at a jump the frame
   sees the new width). With ``frame_interval = 0`` the receiver sees the trace itself, or,
   when measurement noise is on, frames every :data:`NOISE_FRAME` tau (as before these
   fields existed). A frame interval must be shorter than the protocol's :math:`\Delta\tau`
   (:func:`check_frame_interval`); one longer than half the shortest period aliases (the
   link warns).
2. **Baseline drift** (``baseline_drift`` :math:`d` [a0 per tau]): a *linear* drift of the
   sensor's zero, :math:`w_j \to w_j + d\,(t_j - t_0)` (slow focus or stage creep). It is
   linear, not a random walk, so it needs no seed and a sweep's noise seeds are unchanged;
   a linear drift is also the worst slow drift for a fixed trigger level. The
   ``zero-crossing`` receiver subtracts a running mean over a centred window, and the mean
   of :math:`d\,t` over a centred window is :math:`d\,t_k` itself: away from the record's
   ends the drift cancels exactly.
3. **Measurement noise** (``measurement_noise`` :math:`\sigma`, a fraction of the clean
   trace's swing :math:`\max a_1 - \min a_1`): independent Gaussian noise on every frame,
   seeded.
4. **Pixel quantisation** (``width_quantum`` :math:`q` [a0]): the camera reports
   :math:`q\,\operatorname{round}(w_j / q)`, so :math:`|w_j^{\mathrm{obs}} - w_j| \le q/2`.
   It is applied last: the pixel grid digitises whatever reaches the sensor.

>>> import numpy as np
>>> t = np.array([0.0, 1.0, 1.0, 2.0]); w = np.array([1.0, 1.0, 0.9, 0.9])
>>> Sensor(frame_interval=0.5).observe(t, w)[1].tolist()
[1.0, 1.0, 0.9, 0.9]
>>> Sensor(width_quantum=0.25).observe(t, w)[1].tolist()
[1.0, 1.0, 1.0, 1.0]
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from hgchan.errors import InputError

if TYPE_CHECKING:
    from hgchan.scenes import Scene

__all__ = ["NOISE_FRAME", "OBSERVATION_FIELDS", "Sensor", "check_frame_interval"]

#: frame interval [tau] of a noisy observation when the scene sets no ``frame_interval``
NOISE_FRAME = 0.05

#: the scene fields of the sensor (each declared as an effect in :mod:`hgchan.effects`)
OBSERVATION_FIELDS = ("frame_interval", "baseline_drift", "measurement_noise",
                      "width_quantum")


@dataclass(frozen=True)
class Sensor:
    """The four observation models of the module docstring, with the noise seed.

    Attributes (the scene fields of the same names, and the seed):
        frame_interval: camera frame interval [tau]; 0: the trace itself.
        baseline_drift: linear baseline drift [a0 per tau].
        measurement_noise: sigma as a fraction of the swing.
        width_quantum: pixel size of the width [a0]; 0: no quantisation.
        seed: seed of the measurement noise.
    """

    frame_interval: float = 0.0
    baseline_drift: float = 0.0
    measurement_noise: float = 0.0
    width_quantum: float = 0.0
    seed: int = 0

    @classmethod
    def of_scene(cls, scene: Scene, seed: int | None = None) -> Sensor:
        """The sensor of ``scene`` (its noise seed unless ``seed`` is given)."""
        return cls(**{f: getattr(scene, f) for f in OBSERVATION_FIELDS},
                   seed=scene.seed if seed is None else int(seed))

    @property
    def ideal(self) -> bool:
        """Whether the receiver sees the trace itself."""
        return all(getattr(self, f) == 0 for f in OBSERVATION_FIELDS)

    @property
    def frame(self) -> float:
        """The frame interval used (0: the trace's own samples)."""
        if self.frame_interval > 0:
            return self.frame_interval
        return NOISE_FRAME if self.measurement_noise > 0 else 0.0

    def observe(self, t: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(frame times, observed width)`` of the trace ``(t, w)`` (module docstring)."""
        if self.ideal:
            return t, w
        t = np.asarray(t, dtype=float)
        w = np.asarray(w, dtype=float)
        if self.frame > 0:
            grid = np.arange(t[0], t[-1], self.frame)
            # np.interp at a jump pair takes the value after the jump: the frame sees the
            # new width
            x = np.interp(grid, t, w)
        else:
            grid, x = t, w.copy()
        if self.baseline_drift != 0:
            x = x + self.baseline_drift * (grid - grid[0])
        if self.measurement_noise > 0:
            swing = float(np.max(w) - np.min(w)) or 1.0
            rng = np.random.default_rng(self.seed)
            x = x + rng.normal(0.0, self.measurement_noise * swing, grid.size)
        if self.width_quantum > 0:
            x = self.width_quantum * np.round(x / self.width_quantum)
        return grid, x


def check_frame_interval(frame_interval: float, dtau: float) -> None:
    """Refuse a frame interval of at least the protocol's symbol duration ``dtau``
    (:class:`InputError` on ``frame_interval``): every symbol needs frames inside it.

    >>> check_frame_interval(1.0, 50.0)
    >>> check_frame_interval(50.0, 50.0)
    Traceback (most recent call last):
    ...
    hgchan.errors.InputError: frame_interval: must be shorter than the protocol's dtau = 50 (every symbol needs frames inside it) (got 50.0)
    """
    if frame_interval > 0 and frame_interval >= dtau:
        raise InputError("frame_interval", frame_interval,
                         f"must be shorter than the protocol's dtau = {dtau:g} "
                         "(every symbol needs frames inside it)")


def aliasing_warning(scene: Scene, shortest_period: float) -> list[str]:
    """A warning when the frames are more than half the shortest period apart."""
    frame = scene.frame_interval
    if frame > 0 and np.isfinite(shortest_period) and frame > 0.5 * shortest_period:
        return [f"frame_interval = {frame:g} is more than half the shortest period "
                f"(T ~ {shortest_period:.3g}): the camera aliases the oscillation"]
    return []


def active_observation(scene: Any) -> list[str]:
    """The observation models ``scene`` switches on, as ``field=value`` texts."""
    return [f"{f}={getattr(scene, f):g}" for f in OBSERVATION_FIELDS if getattr(scene, f) != 0]
