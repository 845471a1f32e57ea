"""What the accuracy analyses share: the reduced and full counterparts of a scene, the
default solver options, and a simulated steady period."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from hgchan.errors import InputError
from hgchan.numeric import finite_or_none, steady_period

if TYPE_CHECKING:
    from hgchan.scenes import Scene

__all__ = ["ATOL_FACTOR", "DEFAULT_RTOL", "FULL_EFFECTS", "REDUCED_EFFECTS", "effects_text",
           "estimated_period", "finite_list", "full_counterpart", "options_label",
           "reduced_counterpart", "simulated_period", "solver_options"]

#: the CLI's default relative tolerance (atol = ATOL_FACTOR * rtol)
DEFAULT_RTOL = 1e-5
ATOL_FACTOR = 1e-3
#: the reduced model's fields (docs/design.md §3): the reduced counterpart of a full scene
REDUCED_EFFECTS = dict(gel_interior="well-mixed", swelling="instant", water="quasi-static",
                       advection=False, catalyst_in_water=False)
FULL_EFFECTS = dict(gel_interior="resolved", swelling="poroelastic", water="diffusive",
                    advection=True)


def finite_list(xs: Any) -> list[float | None]:
    """:func:`~hgchan.numeric.finite_or_none` of every element (flattened; JSON-ready).

    >>> finite_list([1, float("inf"), 2.5])
    [1.0, None, 2.5]
    """
    return [finite_or_none(x) for x in np.ravel(np.asarray(xs, dtype=float))]


def reduced_counterpart(scene: Scene) -> Scene:
    """The scene with the reduced model's effects (a reduced scene is returned unchanged)."""
    if scene.is_reduced:
        return scene
    changes: dict[str, Any] = dict(REDUCED_EFFECTS)
    if scene.gel_interior == "resolved" and scene.water == "diffusive":
        changes["Q"] = None  # the physical groups give Q
    return scene.replace(**changes)


def full_counterpart(scene: Scene) -> Scene:
    """The scene's physical groups with the full model's effects switched on."""
    if scene.gel_interior == "resolved":
        return scene
    return scene.replace(Q=None, **FULL_EFFECTS)


def effects_text(scene: Scene) -> str:
    """Effects that differ from the paper's reduced model, ``"none"`` for that model."""
    from hgchan.effects import active

    return ", ".join(active(scene)) or "none (paper's reduced model)"


def estimated_period(scene: Scene, strain: float) -> float:
    """A rough period (for run lengths): storage weighting where the gap stores species."""
    from hgchan.physics.periods import single_oscillator_period, strong_coupling_period

    stores = scene.gel_interior == "resolved" or scene.water == "quasi-static-storage"
    try:
        return strong_coupling_period(
            strain, A=scene.A, B=scene.B, Y_star=scene.Y_star, Phi_inf=scene.Phi_inf,
            m=scene.m, weighting="storage" if stores else "volume", kappa1=scene.kappa1,
            kappa2=scene.kappa2, rate_law=scene.rate_law, ell=scene.ell)
    except InputError:
        return single_oscillator_period(scene.A, scene.B, min(scene.kappa1, scene.kappa2))


def simulated_period(scene: Scene, strain: float, *, model: str | None = None,
                     periods: int = 3, **options: Any) -> float:
    """Steady period of the receiver's width at one strain (nan if it does not oscillate).

    Runs ``periods + 1.5`` estimated periods from the scene's initial state, drops the first
    period after the first upward crossing and returns the median of the rest; the run is
    doubled (twice at most) while fewer than two periods are seen.
    """
    from hgchan.channel import channel_for
    from hgchan.receiver import find_upward_crossings
    from hgchan.transmitter import StrainSchedule

    duration = 1.15 * (periods + 1.5) * estimated_period(scene, strain)
    for attempt in range(3):
        trace = channel_for(scene, model, **options).transmit(
            StrainSchedule.constant(strain, duration))
        c = find_upward_crossings(trace.t, trace.receiver_width)
        T, n = steady_period(c[1:])  # the first period after the first crossing dropped
        if n >= 1 and (n >= 2 or attempt == 2):
            return T
        duration *= 2.0
    return math.nan


def solver_options(rtol: float, **extra: Any) -> dict[str, Any]:
    """Channel options at ``rtol`` with ``atol = ATOL_FACTOR * rtol`` (as the CLI).

    >>> solver_options(1e-5, cells=8) == {"rtol": 1e-5, "atol": 1e-5 * ATOL_FACTOR, "cells": 8}
    True
    """
    return {"rtol": rtol, "atol": rtol * ATOL_FACTOR, **extra}


def options_label(opts: dict[str, Any]) -> str:
    """Short text of channel options.

    >>> options_label({"cells": 32, "rtol": 1e-6})
    'cells 32 rtol 1e-06'
    """
    parts = []
    if "cells" in opts:
        parts.append(f"cells {opts['cells']}")
    parts.append(f"rtol {opts.get('rtol', DEFAULT_RTOL):.0e}")
    return " ".join(parts)
