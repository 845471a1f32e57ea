"""Effects are declared once (hgchan.effects) and every channel model obeys the declaration.

Contract: for every declared effect and every registered model, a scene whose value of that
effect the model does not implement is refused with a reason naming the field (never run
with the effect silently ignored), and the counterpart scene of a model is accepted by it.
"""

import doctest
import typing

import pytest

import hgchan.effects as effects
from hgchan.channel import registered_channels
from hgchan.effects import EFFECTS, counterpart, unsupported
from hgchan.scenes import Scene, load_scene

MODELS = sorted(registered_channels())
RESOLVED = dict(gel_interior="resolved", swelling="poroelastic", water="diffusive")


def scene_values(field):
    """Every value the Scene field can take (Literal choices, booleans)."""
    annotation = Scene.model_fields[field].annotation
    if annotation is bool:
        return [False, True]
    args = typing.get_args(annotation)
    return list(args) if args and all(isinstance(a, str) for a in args) else []


def base_for(model):
    return Scene(**RESOLVED) if model == "full" else Scene()


def test_doctests():
    assert doctest.testmod(effects).failed == 0


def test_every_switch_field_of_a_scene_is_a_declared_effect():
    switches = [name for name, info in Scene.model_fields.items()
                if (info.json_schema_extra or {}).get("unit") == "switch"
                or info.annotation is bool or typing.get_origin(info.annotation)
                is typing.Literal]
    assert switches, "no switch fields found"
    assert set(switches) <= set(EFFECTS)


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("field", sorted(EFFECTS))
def test_a_model_refuses_every_value_it_does_not_implement(model, field):
    effect = EFFECTS[field]
    cls = registered_channels()[model]
    for value in scene_values(field):
        try:
            scene = base_for(model).replace(**{field: value})
        except ValueError:
            continue  # an invalid combination of effects: the scene itself refuses it
        reason = cls.supports(scene)
        if effect.supported_by(model, value):
            assert reason is None or field not in reason, (value, reason)
        else:
            assert reason is not None and field in reason and repr(value) in reason


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("name", ["paper-send-signal", "short-gap-full", "paper-vary-q"])
def test_counterparts_are_accepted_and_keep_the_groups(model, name):
    scene = load_scene(name)
    mapped, said = counterpart(scene, model)
    if not scene.catalyst_in_water or model == "full":
        assert unsupported(mapped, model) is None
    for group in ("A", "B", "Y_star", "Phi_inf", "m", "Q", "Da", "delta", "ell"):
        assert getattr(mapped, group) == getattr(scene, group)
    assert bool(said) == (unsupported(scene, model) is not None)


def test_full_model_no_longer_ignores_a_reduced_only_effect():
    # before the declaration, FullChannel.supports checked three fields only: a resolved
    # scene with lumped swelling ran on the full model with the lumping ignored
    from hgchan.channel.full import FullChannel

    scene = Scene(**RESOLVED).replace(swelling="lumped")
    assert "swelling = 'lumped'" in FullChannel.supports(scene)
