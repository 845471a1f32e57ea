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
    """Every value the Scene field can take (Literal choices, booleans), or for a numeric
    effect its off value and the declared sample "on" value."""
    annotation = Scene.model_fields[field].annotation
    if annotation is bool:
        return [False, True]
    args = typing.get_args(annotation)
    if args and all(isinstance(a, str) for a in args):
        return list(args)
    return [EFFECTS[field].off, EFFECTS[field].on]


def test_every_effect_has_values_to_check():
    # the contract below must never run empty for an effect (a numeric effect without a
    # declared "on" value would be checked at its off value only)
    for field, effect in EFFECTS.items():
        values = scene_values(field)
        assert len(set(values)) >= 2 and effect.off in values, field
        assert all(v is not None for v in values), field


def base_for(model):
    return Scene(**RESOLVED) if model == "full" else Scene()


def scene_for(model, field, value):
    """The base scene of ``model`` with ``field = value``; a network model gets a built-in
    network whose physics is changed without the loader's validation (which refuses the
    same values itself, tested below), so that ``supports`` is what is checked."""
    cls = registered_channels()[model]
    if not getattr(cls, "networks", False):
        return base_for(model).replace(**{field: value})
    from hgchan.network.scene import load_network

    net = load_network("chain-3-full" if model == "full-row" else "chain-3")
    return net.model_copy(update={"physics": net.physics.replace(**{field: value})})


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
            scene = scene_for(model, field, value)
        except ValueError:
            continue  # an invalid combination of effects: the scene itself refuses it
        reason = cls.supports(scene)
        if effect.supported_by(model, value):
            assert reason is None or field not in reason, (value, reason)
        else:
            assert reason is not None and field in reason and repr(value) in reason


@pytest.mark.parametrize("field", sorted(EFFECTS))
def test_a_network_scene_with_an_effect_the_network_lacks_is_refused_on_load(field):
    from hgchan.errors import InputError
    from hgchan.network.scene import load_network

    net = load_network("chain-3")
    for value in scene_values(field):
        if EFFECTS[field].supported_by("network", value):
            continue
        try:
            net.physics.replace(**{field: value})
        except ValueError:
            continue  # the two-gel scene itself refuses this value
        with pytest.raises(InputError) as err:
            net.replace(**{field: value})
        assert err.value.field == field and err.value.value == value


TWO_GEL_MODELS = [m for m in MODELS if not getattr(registered_channels()[m], "networks",
                                                   False)]


@pytest.mark.parametrize("model", TWO_GEL_MODELS)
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


def test_is_reduced_follows_the_declarations():
    """The paper's reduced model (its eq. brusselator_coupled): well-mixed gels, instant
    swelling, a quasi-static linear water profile, the reaction on the gels only, no flow,
    no noise. Written out here, from the paper, not read from the declarations; a scene
    leaves the paper's model exactly when one of these is switched on."""
    paper = {"gel_interior", "swelling", "water", "catalyst_in_water", "advection",
             "chemical_noise"}
    assert Scene().is_reduced
    for field in EFFECTS:
        for value in scene_values(field):
            if value == EFFECTS[field].off:
                continue
            try:
                scene = Scene(**{field: value})
            except ValueError:
                continue
            assert scene.is_reduced == (field not in paper), (field, value)
