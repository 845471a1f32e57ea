"""Scenes: validation, derived Q, presets, TOML round trips."""

import math
import tomllib

import pytest
from pydantic import ValidationError

from hgchan.errors import InputError
from hgchan.scenes import Scene, field_comment, load_scene, preset_names, scene_to_toml


def test_q_is_derived_from_the_physical_groups_when_unset():
    s = Scene(Da=1.0, ell=25.0, delta=0.125)
    assert s.Q is None
    assert s.coupling == pytest.approx(200.0)
    assert Scene(Q=40.0).coupling == 40.0
    assert Scene(Q=40.0).physical_coupling == pytest.approx(200.0)


def test_inf_is_accepted_where_meaningful():
    assert math.isinf(Scene(m=math.inf).m)
    assert math.isinf(Scene.model_validate(tomllib.loads("m = inf")).m)
    with pytest.raises(ValidationError, match="Q"):
        Scene(Q=math.inf)
    with pytest.raises(ValidationError, match="B"):
        Scene(B=math.nan)


def test_m_zero_is_the_free_gel():
    assert Scene(m=0.0).m == 0.0
    assert Scene.model_validate(tomllib.loads("m = 0")).m == 0.0


@pytest.mark.parametrize("changes,field", [
    (dict(E=1.0), "E"), (dict(E=-0.1), "E"), (dict(Q=-1.0), "Q"), (dict(A=0.0), "A"),
    (dict(Phi_inf=0.5), "Phi_inf"), (dict(ell=1.0), "ell"), (dict(m=-1.0), "m"),
    (dict(swelling="sometimes"), "swelling"), (dict(measurement_noise=1.0), "measurement_noise"),
    (dict(bogus=1), "bogus"),
])
def test_bad_values_name_the_field(changes, field):
    with pytest.raises(ValidationError) as info:
        Scene(**changes)
    assert field in str(info.value)


def test_replace_and_load_scene_raise_an_input_error_naming_field_and_value():
    """They raised pydantic's ValidationError (the CLI printed it, Python users got it
    raw): now InvalidFields, an InputError with one line per refused field."""
    from hgchan.errors import InputError, InvalidFields
    from hgchan.scenes import load_scene

    scene = Scene()
    assert scene.replace(Q=3).Q == 3 and scene.replace(Q=3).B == scene.B
    with pytest.raises(InvalidFields) as info:
        scene.replace(Q="x", B=-1)
    err = info.value
    assert isinstance(err, InputError) and (err.field, err.value) == ("scene.B", -1)
    assert err.message.endswith("; also refused: scene.Q")
    assert err.lines == ["scene.B: Input should be greater than 0 (got -1)",
                         "scene.Q: Input should be a valid number, unable to parse string "
                         "as a number (got 'x')"]
    with pytest.raises(InvalidFields) as info:  # a refusal of the whole scene
        load_scene("paper-send-signal", {"advection": True})
    assert info.value.field == "scene" and info.value.value == {"advection": True}
    assert info.value.lines[0].startswith("scene: advection = true needs")


def test_impossible_effect_combination_names_both_switches():
    with pytest.raises(ValidationError, match=r"advection.*swelling"):
        Scene(advection=True, swelling="instant")
    with pytest.raises(ValidationError, match=r"gel_interior.*water"):
        Scene(gel_interior="resolved", water="quasi-static")


def test_presets_exist_and_are_valid():
    names = preset_names()
    assert {"paper-send-signal", "paper-vary-q", "uncoupled"} <= set(names)
    s = load_scene("paper-send-signal")
    assert (s.A, s.B, s.Y_star, s.Phi_inf, s.coupling) == (1.0, 15.0, 5.0, 1.5, 40.0)
    v = load_scene("paper-vary-q")
    assert 0 <= v.E < 1 and v.m == 100.0 and v.Phi_inf == 2.0 and v.B == 5.0
    assert load_scene().name == "paper-send-signal"


@pytest.mark.parametrize("name", preset_names())
def test_toml_round_trip(name, tmp_path):
    scene = load_scene(name)
    text = scene_to_toml(scene)
    path = tmp_path / "scene.toml"
    path.write_text(text)
    assert load_scene(path) == scene
    # every key is documented by the comment line above it
    lines = text.splitlines()
    for key in Scene.model_fields:
        idx = [i for i, line in enumerate(lines)
               if line.startswith(f"{key} = ") or line.startswith(f"# {key} = ")]
        assert len(idx) == 1, key
        assert lines[idx[0] - 1] == f"# {field_comment(Scene, key)}"


def test_every_field_has_description_and_unit():
    for key, info in Scene.model_fields.items():
        assert info.description, key
        assert info.json_schema_extra and info.json_schema_extra.get("unit"), key


def test_overrides_and_user_files(tmp_path):
    s = load_scene("paper-send-signal", {"Q": 10.0, "m": math.inf})
    assert s.coupling == 10.0
    user = tmp_path / "mine.toml"
    user.write_text("B = 20.0\nQ = 5.0\n")
    mine = load_scene(str(user))
    assert (mine.B, mine.Q, mine.name) == (20.0, 5.0, "mine")


def test_unknown_preset_and_bad_files(tmp_path):
    with pytest.raises(InputError, match="unknown scene"):
        load_scene("no-such-scene")
    bad = tmp_path / "bad.toml"
    bad.write_text("B = = 3")
    with pytest.raises(InputError, match="not valid TOML"):
        load_scene(bad)
    with pytest.raises(InputError, match="cannot be read"):
        load_scene(tmp_path / "missing.toml")


def test_reduced_flag_follows_the_effects():
    assert Scene().is_reduced
    assert not Scene(swelling="lumped").is_reduced
    assert not Scene(water="diffusive").is_reduced


def test_paper_fig2_both_gels_shrink_and_reswell():
    # The paper's figure 2: no strain, both gels free (m = 0). Independent expectation: a
    # free gel at equilibrium has width a0/Phi0 with Phi0 in {1, Phi_inf}, so each width
    # must visit both 1 and 1/Phi_inf = 0.5 (within 2 %) and alternate between them
    # repeatedly. With m = inf (the old preset) gel 2 stayed at width 1 and failed this.
    import numpy as np

    from hgchan.channel import channel_for
    from hgchan.transmitter import StrainSchedule

    sc = load_scene("paper-fig2")
    assert sc.m == 0.0 and sc.E == 0.0
    trace = channel_for(sc, "full", cells=12).transmit(StrainSchedule.constant(0.0, 400.0))
    for gel in (0, 1):
        w = trace.width[:, gel]
        band = np.where(w > 0.98, 1, np.where(w < 1.02 / sc.Phi_inf, -1, 0))
        visits = band[band != 0]
        assert np.count_nonzero(np.diff(visits)) >= 6, f"gel {gel + 1} width does not switch"


def test_scene_toml_says_catalyst_in_water_is_not_the_papers_model():
    text = scene_to_toml(load_scene("paper-fig2"))
    lines = text.splitlines()
    k = next(i for i, ln in enumerate(lines) if ln.startswith("catalyst_in_water"))
    assert "contradicts the paper's stated model" in lines[k - 1]


def test_a_network_scene_given_to_the_two_gel_loader_says_where_it_goes():
    from pathlib import Path

    from hgchan.errors import InputError
    from hgchan.network.scene import builtin_network_dir

    for name in ("chain-3", str(Path(builtin_network_dir()) / "chain-3.toml")):
        with pytest.raises(InputError) as err:
            load_scene(name)
        assert err.value.field == "scene" and "hgchan network send" in str(err.value)


@pytest.mark.parametrize("field", ["Q", "B", "Da", "kappa1", "measurement_noise"])
def test_nan_in_a_bounded_field_is_refused_as_not_finite(field):
    """nan fails no bound (every comparison with it is false), so a refusal that quotes a
    bound ("should be <= 1e6", as for Q before) misleads: it must say the number is not
    finite. m keeps inf (a stiff gel)."""
    from hgchan.errors import InputError

    with pytest.raises(InputError) as err:
        load_scene("paper-send-signal").replace(**{field: float("nan")})
    assert err.value.field == f"scene.{field}" and "finite" in str(err.value)
    assert load_scene("paper-send-signal").replace(m=float("inf")).m == float("inf")


@pytest.mark.parametrize("value", [math.nan, -math.inf, "nan", "-inf"])
def test_m_at_nan_or_minus_inf_says_what_m_accepts(value):
    """m keeps inf (a stiff gel), so it cannot refuse every non-finite number; nan and -inf
    reached the bound, and the refusal said "greater than or equal to 0" of nan (issue 21).
    It must say what m accepts: a number >= 0, or inf."""
    from hgchan.errors import InputError

    with pytest.raises(InputError) as err:
        load_scene("paper-send-signal").replace(m=value)
    assert err.value.field == "scene.m" and repr(err.value.value) == repr(value)
    assert "or inf" in err.value.message and "greater than" not in err.value.message
    assert math.isinf(load_scene("paper-send-signal").replace(m="inf").m)


def test_a_boolean_is_no_coupling():
    """Q is ``float | None``: the check that refuses true for a number looked at plain float
    fields only, so --set Q=true ran with Q = 1.0."""
    from hgchan.errors import InputError

    with pytest.raises(InputError) as err:
        load_scene("paper-send-signal").replace(Q=True)
    assert err.value.field == "scene.Q" and "boolean" in err.value.message
