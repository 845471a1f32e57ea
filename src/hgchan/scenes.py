"""Scenes: the physical parameters of a two-gel channel and the effects it simulates.

A :class:`Scene` is a validated, flat config (TOML) whose field names follow the symbols of
docs/design.md §2 (``A``, ``B``, ``Y_star``, ``Phi_inf``, ``m``, ``Q``, ``Da``, ``delta``,
``ell``, ``kappa1``, ``kappa2``) plus the effect switches of docs/design.md §6. The channel
engine builds only the terms a scene switches on (:func:`hgchan.channel.channel_for`).

Built-in scenes live in the repository's top-level ``scenes/*.toml`` (``hgchan/_scenes`` in a
wheel, found by :mod:`hgchan.builtin`); a user file is any TOML path.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from hgchan._toml import read_toml, write_toml
from hgchan.builtin import builtin_dir, builtin_paths
from hgchan.errors import InputError, from_validation

#: largest chemical noise a scene accepts (the range of the chemical Langevin equation)
MAX_CHEMICAL_NOISE = 0.1
#: the scene fields of the sender's imperfections (``hgchan.link.sender_schedule``)
SENDER_FIELDS = ("start_offset", "clock_error", "clock_drift", "strain_jitter")


def _f(default: Any, description: str, unit: str = "dimensionless", **kw: Any) -> Any:
    if any(k in kw for k in ("ge", "gt", "le", "lt")):  # a bounded number: finite
        kw.setdefault("allow_inf_nan", False)  # (nan fails no bound: it would say "<= 1e6")
    return Field(default, description=description, json_schema_extra={"unit": unit}, **kw)


def no_bool_for_a_number(model: type[BaseModel], field: str, value: Any) -> Any:
    """``value``, or a ValueError where a boolean stands for a number: pydantic takes
    true/false for 1.0/0.0 in a number field, so a TOML or --set typo (``frame_interval =
    true``) would pass as a number. A ``float | None`` field is a number field too (Q, and a
    network gel's fields: a bool passed them as 1.0, found by review). Every model of a
    scene's fields calls it from a ``mode="before"`` validator of all its fields."""
    annotation = model.model_fields[field].annotation
    if isinstance(value, bool) and (annotation in (float, int) or (
            float in getattr(annotation, "__args__", ()))):
        raise ValueError("must be a number, not a boolean")
    return value


class Scene(BaseModel):
    """Physical groups and effect switches of one simulated two-gel system.

    Time is in units of the reaction time ``t_react = 1/r0`` (tau), lengths in units of the
    swollen gel thickness ``a0``. ``Q`` left unset is derived as ``ell/(delta*Da)``.
    """

    model_config = ConfigDict(extra="forbid", frozen=True, validate_default=True)

    name: str = _f("custom", "scene name", "text")
    description: str = _f("", "what the scene reproduces or tests", "text")

    # Brusselator and gel response
    A: float = _f(1.0, "Brusselator feed A", gt=0, le=100)
    B: float = _f(15.0, "Brusselator feed B (oscillates for B > 1 + A^2)", gt=0, le=500)
    Y_star: float = _f(5.0, "threshold of Y above which a gel deswells", gt=0, le=1e4)
    Phi_inf: float = _f(1.5, "deswollen equilibrium polymer fraction over the swollen one",
                        ge=1, le=10)
    m: float = _f(math.inf, "gel stiffness mu_s/Pi_0 of the compression law of gel 2 "
                            "(inf = stiff, Phi2 = (1+E)^3; 0 = free gel, Phi2 = Phi0)",
                  ge=0, allow_inf_nan=True)
    E: float = _f(0.0, "constant strain of the sender gel for `simulate` and analysis",
                  ge=0, lt=1)
    kappa1: float = _f(1.0, "rate multiplier of gel 1 (receiver)", gt=0, le=1e3)
    kappa2: float = _f(1.0, "rate multiplier of gel 2 (sender)", gt=0, le=1e3)

    # transport
    Q: float | None = _f(None, "coupling strength; unset = ell/(delta*Da)", ge=0, le=1e6)
    Da: float = _f(1.0, "first Damkoehler number t_pore/t_react", gt=0, le=1e3)
    delta: float = _f(0.125, "water-diffusion time over pore time t_diff/t_pore", gt=0,
                      le=1e3)
    ell: float = _f(25.0, "container length over gel thickness L/a0", gt=2, le=1e4)

    # initial state
    X0: float = _f(0.0, "initial concentration of X everywhere", ge=0, le=1e4)
    Y0: float = _f(0.0, "initial concentration of Y everywhere", ge=0, le=1e4)

    # effects (docs/design.md §6)
    gel_interior: Literal["well-mixed", "resolved"] = _f(
        "well-mixed", "gel interior: well-mixed (ODE) or resolved (PDE)", "switch")
    swelling: Literal["instant", "poroelastic", "lumped"] = _f(
        "instant", "swelling: instant Phi = Phi_eq(Y), poroelastic PDE, lumped relaxation",
        "switch")
    water: Literal["quasi-static", "quasi-static-storage", "diffusive"] = _f(
        "quasi-static", "water: linear profile (coupling Q), with lumped gap storage, "
        "or resolved diffusion", "switch")
    catalyst_in_water: bool = _f(
        False, "reaction also in the water; true contradicts the paper's stated model (the "
        "catalyst is bonded to the gels only): a hypothesis, not a reproduction", "switch")
    advection: bool = _f(False, "advection by the interstitial flow in the gels", "switch")
    gap: Literal["ell", "exact"] = _f(
        "ell", "diffusion gap: ell (paper) or ell - a1 - a2 (exact)", "switch")
    rate_law: Literal["linear", "constant"] = _f(
        "linear", "reaction rate kappa_i*Phi_i (linear) or kappa_i (constant)", "switch")
    measurement_noise: float = _f(
        0.0, "measurement noise on the width, sigma as a fraction of the swing", ge=0, lt=1)
    frame_interval: float = _f(
        0.0, "camera frame interval: the width is sampled every frame_interval tau "
        "(0 = the trace itself; must be shorter than the protocol's dtau)", "tau", ge=0,
        allow_inf_nan=False)
    width_quantum: float = _f(
        0.0, "pixel size: the observed width is rounded to multiples of it (0 = exact)",
        "a0", ge=0, le=1, allow_inf_nan=False)
    baseline_drift: float = _f(
        0.0, "linear drift of the observed width's baseline (the sensor's zero)",
        "a0 per tau", ge=-1, le=1, allow_inf_nan=False)
    chemical_noise: float = _f(
        0.0, "chemical Langevin noise amplitude sigma = 1/sqrt(molecules per unit volume), "
        "at most 0.1; costly on the full model (seconds per tau: docs/design.md §3.2)", ge=0)
    seed: int = _f(0, "seed of all random noise", "integer", ge=0, lt=2**63)

    # the sender's timing, as the receiver does not know it (docs/receivers.md)
    start_offset: float = _f(
        0.0, "the sender starts this long after the receiver starts recording (held at its "
        "first level meanwhile)", "tau", ge=0, le=1e6, allow_inf_nan=False)
    clock_error: float = _f(
        0.0, "the sender's clock error: each of its slots lasts (1 + clock_error) dtau",
        gt=-0.1, lt=0.1, allow_inf_nan=False)
    clock_drift: float = _f(
        0.0, "slow drift of the sender's clock: its error goes linearly from clock_error "
        "at the first slot to clock_error + clock_drift at the end of the transmission",
        gt=-0.1, lt=0.1, allow_inf_nan=False)
    strain_jitter: float = _f(
        0.0, "the sender's strain jitter: each slot's strain is its level plus Gaussian "
        "noise of this std (seeded by the noise seed; clipped to [0, 1))", ge=0, le=0.1,
        allow_inf_nan=False)

    @field_validator("*", mode="before")
    @classmethod
    def _no_bool_for_a_number(cls, value: Any, info: Any) -> Any:
        return no_bool_for_a_number(cls, info.field_name, value)

    @field_validator("m", mode="before")
    @classmethod
    def _stiffness_number(cls, m: Any) -> Any:
        # m keeps inf (a stiff gel), so it cannot take allow_inf_nan=False; nan and -inf
        # then reached the bound, whose refusal said "greater than or equal to 0" of nan
        try:
            number = float(m) if isinstance(m, (str, float)) else None
        except ValueError:  # not a number at all: pydantic's own words say so
            number = None
        if number is not None and (math.isnan(number) or number == -math.inf):
            raise ValueError("must be a number >= 0, or inf (a stiff gel, Phi2 = (1+E)^3); "
                             "nan and -inf are neither")
        return m

    @field_validator("chemical_noise")
    @classmethod
    def _langevin_range(cls, sigma: float) -> float:
        if sigma > MAX_CHEMICAL_NOISE:
            raise ValueError(
                f"must be at most {MAX_CHEMICAL_NOISE:g}: the chemical Langevin approximation "
                "holds for many molecules per gel (sigma = 1/sqrt(molecules per unit "
                "volume)); fewer need a discrete stochastic simulation")
        return sigma

    @field_validator("clock_drift")
    @classmethod
    def _clock_at_the_end(cls, drift: float, info: Any) -> float:
        # a field validator, so that the refusal names clock_drift and its value (a model
        # validator's error names the whole scene); clock_error is validated before it
        error = info.data.get("clock_error")
        if error is not None and not -0.1 < error + drift < 0.1:
            raise ValueError(
                f"clock_error + clock_drift = {error + drift:g} (the clock error at the end "
                "of the transmission) must lie in (-0.1, 0.1)")
        return drift

    @model_validator(mode="after")
    def _check_combinations(self) -> Scene:
        if self.advection and self.swelling != "poroelastic":
            raise ValueError(
                f"advection = true needs swelling = 'poroelastic' (got swelling = "
                f"{self.swelling!r}): there is no interstitial flow otherwise")
        if self.gel_interior == "resolved" and self.water != "diffusive":
            raise ValueError(
                f"gel_interior = 'resolved' needs water = 'diffusive' (got water = "
                f"{self.water!r})")
        return self

    @property
    def coupling(self) -> float:
        """The coupling Q used by the reduced model: the scene's ``Q`` or ell/(delta Da)."""
        return self.Q if self.Q is not None else self.physical_coupling

    @property
    def physical_coupling(self) -> float:
        """``Q = ell/(delta Da)`` from the physical groups (docs/design.md §5.2)."""
        return self.ell / (self.delta * self.Da)

    @property
    def is_reduced(self) -> bool:
        """True when every core effect is at the paper's reduced model's value (well-mixed,
        instant, quasi-static, ...): from the declarations (:mod:`hgchan.effects`)."""
        from hgchan.effects import is_core_reduced

        return is_core_reduced(self)

    def replace(self, **changes: Any) -> Scene:
        """A validated copy with some fields changed; a bad value raises
        :class:`~hgchan.errors.InvalidFields` (an ``InputError`` naming the field and the
        value, as the command line does)."""
        return validated({**self.model_dump(), **changes}, changes)


def validated(data: dict[str, Any], given: Any = None) -> Scene:
    """``Scene.model_validate(data)``, pydantic's refusal turned into
    :class:`~hgchan.errors.InvalidFields` (:func:`hgchan.errors.from_validation`; ``given``,
    the changes asked for, stands for the value of a refusal of the whole scene)."""
    from pydantic import ValidationError

    try:
        return Scene.model_validate(data)
    except ValidationError as exc:
        raise from_validation(exc, given) from None


def builtin_scene_dir() -> Path:
    """Directory of the built-in scene files (:func:`hgchan.builtin.builtin_dir`)."""
    return builtin_dir("scenes")


def _preset_paths() -> dict[str, Path]:
    return builtin_paths("scenes")


def preset_names() -> list[str]:
    """Names of the built-in scenes, sorted."""
    return list(_preset_paths())


DEFAULT_SCENE = "paper-send-signal"


def load_scene(name_or_path: str | Path = DEFAULT_SCENE,
               overrides: dict[str, Any] | None = None, *,
               network_hint: str = "send through it with: hgchan network send TEXT "
                                   "--scene {scene}") -> Scene:
    """A preset by name, or a user TOML file, with ``overrides`` applied, validated.

    A network scene (a built-in one, or a file with ``[[gels]]``) is refused, saying
    ``network_hint`` (``{scene}`` the name given): the command to use instead, which
    depends on where the call came from (``hgchan scenes show`` points to ``hgchan
    network show``, Python's ``hgchan.load_scene`` to ``hgchan.load_network``).

    Raises :class:`InputError` for an unknown preset or unreadable/malformed file, and its
    :class:`~hgchan.errors.InvalidFields` for bad values (the CLI prints one line for each
    refused field).
    """
    text = str(name_or_path)
    presets = _preset_paths()
    if text in presets:
        data = read_toml(presets[text], "scene")
    elif text.endswith(".toml") or Path(text).is_file():
        data = read_toml(Path(text), "scene")
        if not data:  # issue 10: an empty file is no mistake, but say what it means
            sys.stderr.write(f"scene file {text} is empty: all defaults\n")
        data.setdefault("name", Path(text).stem)
        if "gels" in data:
            raise InputError("scene", text, "is a network scene (it has [[gels]]); "
                             + network_hint.format(scene=text))
    else:
        from hgchan.network.scene import network_names

        if text in network_names():
            raise InputError("scene", text, "is a network scene; "
                             + network_hint.format(scene=text))
        raise InputError("scene", text,
                         f"unknown scene; presets: {', '.join(presets)}, or a TOML file "
                         f"(network scenes: hgchan network list)")
    return validated({**data, **(overrides or {})}, overrides or data)


def list_scenes() -> list[Scene]:
    return [load_scene(name) for name in preset_names()]


def field_comment(model: type[BaseModel], key: str) -> str:
    """``description [unit]; range`` of a pydantic field, for TOML comments and help."""
    info = model.model_fields[key]
    extra = info.json_schema_extra or {}
    unit = extra.get("unit", "") if isinstance(extra, dict) else ""
    bounds = []
    for meta in info.metadata:
        for attr, sym in (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<=")):
            v = getattr(meta, attr, None)
            if v is not None:
                bounds.append(f"{sym} {v:g}")
    ann = info.annotation
    choices = getattr(ann, "__args__", None)
    if choices and all(isinstance(c, str) for c in choices):
        bounds.append("one of " + ", ".join(repr(c) for c in choices))
    text = info.description or key
    if unit:
        text += f" [{unit}]"
    if bounds:
        text += "; " + ", ".join(bounds)
    return text


def scene_to_toml(scene: Scene) -> str:
    """Valid TOML for a scene, every key commented with its meaning, unit and range."""
    items = [(k, getattr(scene, k), field_comment(Scene, k)) for k in Scene.model_fields]
    header = (f"hgchan scene {scene.name!r}: copy, edit, and pass with --scene FILE.toml\n"
              f"derived: Q = ell/(delta*Da) = {scene.physical_coupling:g}; "
              f"coupling used by the reduced model = {scene.coupling:g}")
    return write_toml(items, header)
