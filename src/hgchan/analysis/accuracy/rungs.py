"""The rungs of the accuracy ladder: which scene, model and options each one runs, or why
none can (an effect no model represents)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from hgchan.analysis.accuracy.models import (DEFAULT_RTOL, full_counterpart,
                                             reduced_counterpart, solver_options)
from hgchan.errors import InputError

if TYPE_CHECKING:
    from hgchan.scenes import Scene

__all__ = ["FULL_RUNGS", "FULL_RUNGS_QUICK", "REDUCED_RTOLS", "REDUCED_RTOLS_QUICK", "RungSpec",
           "availability", "effect_changes", "ladder_specs", "neighbours"]

#: tolerances of the reduced-model ladder (atol = ATOL_FACTOR * rtol, as the CLI)
REDUCED_RTOLS = (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-9)
REDUCED_RTOLS_QUICK = (1e-3, 1e-5, 1e-7)
#: full-model rungs (cells per subdomain, rtol); the last one is the finest
FULL_RUNGS = ((8, 1e-5), (16, 1e-5), (32, 1e-3), (32, 1e-4), (32, 1e-5), (64, 1e-5),
              (32, 1e-6), (64, 1e-6))
FULL_RUNGS_QUICK = ((8, 1e-5), (16, 1e-5), (32, 1e-5))


@dataclass
class RungSpec:
    """One rung to run: a scene, a model and its options.

    Attributes:
        label: short name shown in the table (settings, e.g. ``rtol 1e-05``).
        physics: the physics the rung simulates (rungs with the same physics differ only
            in discretisation); its finest rung is the physics' own reference.
        kind: ``tolerance``, ``grid``, ``effect``, ``parameter``, ``matched``.
        reason: why the rung is not available (then nothing is run).
        steady: also measure the steady period at each protocol level.
        hidden: run only as the physics' reference, not shown as a rung.
    """

    label: str
    physics: str
    kind: str
    scene: Scene | None
    model: str | None = None
    options: dict[str, Any] = field(default_factory=dict)
    reason: str | None = None
    steady: bool = False
    hidden: bool = False
    effect: str = ""

    @property
    def rtol(self) -> float:
        return float(self.options.get("rtol", DEFAULT_RTOL))

    @property
    def cells(self) -> int:
        return int(self.options.get("cells", 0))

    @property
    def fineness(self) -> tuple[int, float]:
        return (self.cells, -self.rtol)


def neighbours(specs: list[Any]) -> tuple[Any, Any, Any]:
    """``(finest, grid, tolerance)`` of rungs of one physics (:class:`RungSpec` or objects
    with a ``spec``): the finest one, the rung at half its cells and the same tolerance,
    and the rung at the same cells and the next looser tolerance (None where missing)."""
    def sp(x: Any) -> RungSpec:
        return x.spec if hasattr(x, "spec") else x

    if not specs:
        return None, None, None
    finest = max(specs, key=lambda x: sp(x).fineness)
    f = sp(finest)
    grid = [x for x in specs if sp(x).rtol == f.rtol and sp(x).cells < f.cells]
    tol = [x for x in specs if sp(x).cells == f.cells and sp(x).rtol > f.rtol]
    return (finest, max(grid, key=lambda x: sp(x).cells) if grid else None,
            min(tol, key=lambda x: sp(x).rtol) if tol else None)


def effect_changes(reduced: Scene) -> list[tuple[str, str, dict[str, Any]]]:
    """``(kind, what, changes)``: one effect (or parameter) switched at a time."""
    out: list[tuple[str, str, dict[str, Any]]] = []
    if reduced.water == "quasi-static":
        out.append(("effect", "water=quasi-static-storage", {"water": "quasi-static-storage"}))
    out.append(("effect", "gap=" + ("exact" if reduced.gap == "ell" else "ell"),
                {"gap": "exact" if reduced.gap == "ell" else "ell"}))
    if math.isinf(reduced.m):
        out.append(("effect", "m=100 (finite stiffness)", {"m": 100.0}))
    else:
        out.append(("effect", "m=inf (stiff gels)", {"m": math.inf}))
    other = "constant" if reduced.rate_law == "linear" else "linear"
    out.append(("effect", f"rate_law={other}", {"rate_law": other}))
    if reduced.measurement_noise == 0:
        out.append(("effect", "measurement_noise=0.01", {"measurement_noise": 0.01}))
    # effects the reduced model has no term for: listed with the engine's reason
    out.append(("effect", "swelling=lumped", {"swelling": "lumped"}))
    out.append(("effect", "catalyst_in_water", {"catalyst_in_water": True}))
    out.append(("effect", "advection", {"advection": True}))
    out.append(("effect", "chemical_noise=0.01", {"chemical_noise": 0.01}))
    out.append(("effect", "gel_interior=resolved", {"gel_interior": "resolved"}))
    out.append(("effect", "swelling=poroelastic", {"swelling": "poroelastic"}))
    out.append(("effect", "water=diffusive", {"water": "diffusive"}))
    if reduced.Q is not None and not math.isclose(reduced.Q, reduced.physical_coupling):
        out.append(("parameter", f"Q=ell/(delta Da)={reduced.physical_coupling:g}",
                    {"Q": None}))
    return out


def availability(scene_changes: dict[str, Any], base: Scene) -> tuple[Scene | None, str | None,
                                                                         str | None]:
    """The changed scene and the model that runs it, or the reason none can."""
    from hgchan.channel import channel_for
    from hgchan.errors import InvalidFields

    try:
        scene = base.replace(**scene_changes)
    except InvalidFields as exc:
        return None, None, f"invalid alone: {'; '.join(exc.lines)}"
    try:
        model = channel_for(scene).name
    except InputError as exc:
        return scene, None, exc.message
    return scene, model, None


def ladder_specs(scene: Scene, *, quick: bool = False, full: bool = True) -> list[RungSpec]:
    """The rungs of :func:`accuracy_ladder` for a scene (module docstring)."""
    reduced = reduced_counterpart(scene)
    fine_rtol = (REDUCED_RTOLS_QUICK if quick else REDUCED_RTOLS)[-1]
    specs: list[RungSpec] = []
    base_physics = "reduced (scene)" if scene.is_reduced else "reduced counterpart"
    for rtol in (REDUCED_RTOLS_QUICK if quick else REDUCED_RTOLS):
        specs.append(RungSpec(f"rtol {rtol:.0e}", base_physics, "tolerance", reduced,
                              "reduced", solver_options(rtol), steady=True))
    for kind, what, changes in effect_changes(reduced):
        sc, model, reason = availability(changes, reduced)
        physics = f"+ {what}"
        if reason is not None:
            specs.append(RungSpec("-", physics, kind, sc, None, reason=reason, effect=what))
            continue
        # a stochastic integrator's step is bounded by its noise step, not the tolerance:
        # no tolerance ladder and no steady runs (cost and decoding only)
        stochastic = sc is not None and sc.chemical_noise > 0
        specs.append(RungSpec(f"rtol {DEFAULT_RTOL:.0e}", physics, kind, sc, model,
                              solver_options(DEFAULT_RTOL), steady=not stochastic, effect=what))
        if not stochastic:
            specs.append(RungSpec(f"rtol {fine_rtol:.0e}", physics, kind, sc, model,
                                  solver_options(fine_rtol), hidden=True, effect=what))
    matched = reduced.replace(water="quasi-static-storage", gap="exact", Q=None)
    what = "storage, exact gap, physical Q"
    specs.append(RungSpec(f"rtol {DEFAULT_RTOL:.0e}", f"matched: {what}", "matched", matched,
                          "reduced", solver_options(DEFAULT_RTOL), steady=True, effect=what))
    specs.append(RungSpec(f"rtol {fine_rtol:.0e}", f"matched: {what}", "matched", matched,
                          "reduced", solver_options(fine_rtol), hidden=True, effect=what))
    if full:
        from hgchan.channel.full import FullChannel

        fscene = full_counterpart(scene)
        reason = FullChannel.supports(fscene)
        rungs = FULL_RUNGS_QUICK if quick else FULL_RUNGS
        physics = "full (scene)" if not scene.is_reduced else "full (physical groups)"
        if reason is not None:
            specs.append(RungSpec("-", physics, "grid", fscene, None, reason=reason))
        else:
            grid = [RungSpec(f"cells {cells} rtol {rtol:.0e}", physics, "grid", fscene,
                             "full", solver_options(rtol, cells=cells)) for cells, rtol in rungs]
            for spec in neighbours(grid):  # steady periods: the reference and neighbours
                if spec is not None:
                    spec.steady = True
            specs.extend(grid)
            if not quick:
                for what, changes in (("no advection" if fscene.advection else "advection",
                                       {"advection": not fscene.advection}),
                                      ("catalyst_in_water", {"catalyst_in_water": True})):
                    sc, model, why = availability(changes, fscene)
                    specs.append(RungSpec("cells 24 rtol 1e-05" if why is None else "-",
                                          f"full + {what}", "effect", sc, model,
                                          solver_options(1e-5, cells=24), reason=why, effect=what))
    return specs
