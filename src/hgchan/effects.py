"""Effects: each declared once, with the models that implement it.

An *effect* is a scene field that switches a piece of physics on or chooses how it is
modelled (``swelling = "lumped"``, ``advection = true``, ...). Its declaration says, per
channel model, which values that model implements, and which value the model uses when a
scene is mapped onto it (:func:`counterpart`). The channels' ``supports`` methods ask
:func:`unsupported`, so a model that does not implement a switched-on effect refuses the
scene with the reason, never ignores it.

Adding an effect is one :func:`declare` call here plus its term in the model kernels that
implement it (and the scene field with its default)::

    declare("evaporation", off=False, implemented={"full": (False, True)},
            description="water leaves the container at the top")

The models' parameter vectors read the scene field where they build their terms.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from hgchan.scenes import Scene

ANY = None
"""``implemented`` value meaning: the model accepts every value (the field does not apply
to it, or it handles all of them)."""


@dataclass(frozen=True)
class Effect:
    """One effect: a scene field, its off value, and what each model implements.

    Attributes:
        field: the scene field.
        off: the value of the paper's reduced model (the default).
        implemented: model name -> the values it implements (``ANY``: all).
        counterpart: model name -> the value a scene takes when mapped onto that model,
            where its own value is not implemented there.
        description: one line for tables.
        why: model name -> why it lacks the other values (ends the refusal's sentence).
        on: a sample value that switches the effect on (for numeric effects, whose other
            values cannot be listed; the effect contract tests run it on every model).
        core: the effect is part of what makes a scene the paper's reduced model at its
            off value (:attr:`hgchan.scenes.Scene.is_reduced`); variants of that model's
            own (the gap, the rate law) and the receiver's sensor are not.
    """

    field: str
    off: Any
    implemented: dict[str, tuple[Any, ...] | None]
    counterpart: dict[str, Any]
    description: str
    why: dict[str, str]
    on: Any = None
    core: bool = False

    def supported_by(self, model: str, value: Any) -> bool:
        values = self.implemented.get(model, (self.off,))
        return values is ANY or value in values


EFFECTS: dict[str, Effect] = {}
"""Every declared effect, by scene field, in declaration order."""


def declare(field: str, *, off: Any, implemented: dict[str, tuple[Any, ...] | None],
            counterpart: dict[str, Any] | None = None, description: str = "",
            why: dict[str, str] | None = None, on: Any = None, core: bool = False
            ) -> Effect:
    """Declare an effect (module docstring); returns it.

    >>> declare("gel_interior", off="well-mixed", implemented={})  # declared below already
    Traceback (most recent call last):
    ...
    ValueError: effect 'gel_interior' is declared twice
    """
    if field in EFFECTS:
        msg = f"effect {field!r} is declared twice"
        raise ValueError(msg)
    effect = Effect(field, off, dict(implemented), dict(counterpart or {}), description,
                    dict(why or {}), on, core)
    EFFECTS[field] = effect
    return effect


def refusal(scene: Scene, model: str) -> tuple[str, Any, str] | None:
    """The first effect of ``scene`` that ``model`` lacks, as ``(field, value, why)``
    (``why`` without the value: what an :class:`~hgchan.errors.InputError` says), or None.

    >>> from hgchan.scenes import Scene
    >>> refusal(Scene(swelling="lumped"), "network")[0]
    'swelling'
    >>> refusal(Scene(), "network") is None
    True
    """
    for effect in EFFECTS.values():
        value = getattr(scene, effect.field)
        if not effect.supported_by(model, value):
            if model in effect.why:
                return effect.field, value, effect.why[model]
            values = effect.implemented.get(model, (effect.off,))
            allowed = ", ".join(repr(v) for v in values) if values else "none"
            return (effect.field, value,
                    f"is not implemented by the {model} model (it implements {allowed})")
    return None


def unsupported(scene: Scene, model: str) -> str | None:
    """Why ``model`` cannot represent ``scene`` (the first effect it lacks), or None."""
    found = refusal(scene, model)
    if found is None:
        return None
    field, value, why = found
    return f"{field} = {value!r} {why}"


def is_core_reduced(scene: Scene) -> bool:
    """Whether every core effect of ``scene`` is at its off value: the paper's reduced
    model (well-mixed, instant, quasi-static, no catalyst in the water, no advection, no
    chemical noise).

    >>> from hgchan.scenes import Scene
    >>> is_core_reduced(Scene()), is_core_reduced(Scene(swelling="lumped"))
    (True, False)
    """
    return all(getattr(scene, e.field) == e.off for e in EFFECTS.values() if e.core)


def active(scene: Scene) -> list[str]:
    """The effects that differ from the paper's reduced model, as ``field=value`` texts."""
    out = []
    for effect in EFFECTS.values():
        value = getattr(scene, effect.field)
        if value != effect.off:
            if isinstance(value, bool):
                out.append(effect.field if value else f"no {effect.field}")
            else:
                out.append(f"{effect.field}={value}")
    return out


def counterpart(scene: Scene, model: str) -> tuple[Scene, list[str]]:
    """The scene mapped onto ``model``: every effect the model does not implement takes the
    model's counterpart value; the physical groups stay. Returns the scene and what was
    switched (``"water: 'quasi-static' -> 'diffusive'"``), empty if nothing was."""
    changes: dict[str, Any] = {}
    said = []
    for effect in EFFECTS.values():
        value = getattr(scene, effect.field)
        if effect.supported_by(model, value):
            continue
        if model not in effect.counterpart:
            continue
        new = effect.counterpart[model]
        changes[effect.field] = new
        said.append(f"{effect.field}: {value!r} -> {new!r}")
    return (scene.replace(**changes) if changes else scene), said


# ------------------------------------------------------------------ the built-in effects

_RESOLVED = {"reduced": "needs a spatially resolved model",
             "full": "is a reduced-model choice (the full model resolves it; ask for the "
                     "full model's counterpart scene with --model full)",
             "full-row": "is a reduced-model choice (the full row model resolves it; the "
                         "reduced network model runs well-mixed gels)",
             "network": "is not implemented by the N-gel network model (it is the "
                        "paper's reduced model generalised to N gels; a row of gels with "
                        "all of the full model's fields runs on the full row model)"}
_NETWORK_REDUCED = "is not implemented by the N-gel network model (the paper's reduced " \
                   "model generalised to N gels)"

declare("gel_interior", why=_RESOLVED, off="well-mixed", core=True,
        implemented={"reduced": ("well-mixed",), "full": ("resolved",),
                     "network": ("well-mixed",), "full-row": ("resolved",)},
        counterpart={"reduced": "well-mixed", "full": "resolved"},
        description="gel interior: well-mixed (ODE) or resolved (PDE)")
declare("swelling", why=_RESOLVED, off="instant", core=True,
        implemented={"reduced": ("instant", "lumped"), "full": ("poroelastic",),
                     "network": ("instant",), "full-row": ("poroelastic",)},
        counterpart={"reduced": "instant", "full": "poroelastic"},
        description="swelling: instant, lumped relaxation at rate 1/Da, poroelastic PDE")
declare("water", why=_RESOLVED, off="quasi-static", core=True,
        implemented={"reduced": ("quasi-static", "quasi-static-storage"),
                     "full": ("diffusive",), "network": ("quasi-static",),
                     "full-row": ("diffusive",)},
        counterpart={"reduced": "quasi-static", "full": "diffusive"},
        description="water: linear profile (coupling Q), with the gap's storage, or diffusion")
declare("catalyst_in_water", off=False, core=True,
        why={"reduced": "needs a resolved water gap", "network": _NETWORK_REDUCED},
        implemented={"reduced": (False,), "full": (False, True), "full-row": (False, True)},
        description="the reaction also runs in the water (not the paper's model)")
declare("advection", off=False, core=True,
        why={"reduced": "needs the interstitial flow of a resolved gel",
             "network": _NETWORK_REDUCED},
        implemented={"reduced": (False,), "full": (False, True), "full-row": (False, True)},
        counterpart={"reduced": False},
        description="advection by the interstitial flow in the gels")
declare("gap", off="ell",
        implemented={"reduced": ("ell", "exact"), "full": ANY, "network": ("ell",),
                     "full-row": ANY},
        why={"network": "is not implemented by the network model (its gaps come from the "
                        "gel positions or the edges' gap lengths)"},
        description="diffusion gap of the reduced model: ell (paper) or ell - a1 - a2; "
                    "the full model resolves the gap")
declare("rate_law", off="linear",
        implemented={"reduced": ("linear", "constant"), "full": ("linear", "constant"),
                     "network": ("linear", "constant"), "full-row": ("linear", "constant")},
        description="reaction rate kappa_i Phi_i (linear) or kappa_i (constant)")
declare("measurement_noise", off=0.0, on=0.05,
        implemented={"reduced": ANY, "full": ANY, "network": ANY, "full-row": ANY},
        description="Gaussian noise on the observed width (the receiver's sensor)")
declare("frame_interval", off=0.0, on=1.0,
        implemented={"reduced": ANY, "full": ANY, "network": ANY, "full-row": ANY},
        description="camera frames: the width sampled every frame_interval tau (the "
                    "receiver's sensor)")
declare("width_quantum", off=0.0, on=0.01,
        implemented={"reduced": ANY, "full": ANY, "network": ANY, "full-row": ANY},
        description="pixel quantisation: the observed width rounded to multiples of "
                    "width_quantum a0 (the receiver's sensor)")
declare("baseline_drift", off=0.0, on=1e-4,
        implemented={"reduced": ANY, "full": ANY, "network": ANY, "full-row": ANY},
        description="linear drift of the observed width, baseline_drift a0 per tau (the "
                    "receiver's sensor; linear, not a random walk: no seed)")
declare("chemical_noise", off=0.0, on=0.01, core=True,
        implemented={"reduced": ANY, "full": ANY, "network": ANY, "full-row": ANY},
        description="chemical Langevin noise of the reactions")
