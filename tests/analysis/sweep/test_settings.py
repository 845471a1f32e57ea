"""Run settings of a sweep (hgchan.analysis.sweep.settings): validation naming the field,
chunking, and the run key, which must change with what changes a cell's result and stay
put for what does not (so that the cells of older files are resumed, not recomputed)."""

import pytest

from hgchan.analysis.sweep.settings import (
    SETTING_AXES,
    SweepSettings,
    check_setting,
    model_record,
    run_key,
)
from hgchan.errors import InputError
from hgchan.protocols import load_protocol
from hgchan.scenes import load_scene


SCENE = load_scene("paper-send-signal")
PROTOCOL = load_protocol("paper-ternary")
SETTINGS = SweepSettings(max_symbols=20, batch=10)


@pytest.fixture(scope="module")
def inputs():
    return SCENE, PROTOCOL


@pytest.mark.parametrize("batch,chunk_symbols,max_symbols,size,chunks", [
    (50, 1234, 10_000, 1200, 9),     # 1234 -> 24 messages of 50; ceil(10000/1200) = 9
    (50, 10, 200, 50, 4),            # at least one message a chunk
    (7, 10_000, 200, 9996, 1),       # 10000 // 7 = 1428 messages: one chunk holds all
])
def test_chunks_are_whole_messages(batch, chunk_symbols, max_symbols, size, chunks):
    s = SweepSettings(batch=batch, chunk_symbols=chunk_symbols, max_symbols=max_symbols)
    assert (s.chunk_size, s.chunks) == (size, chunks)


@pytest.mark.parametrize("changes,field", [
    (dict(batch=0), "batch"), (dict(noise_seeds=0), "noise_seeds"),
    (dict(noise_seeds=10_001), "noise_seeds"), (dict(chunk_symbols=0), "chunk_symbols"),
    (dict(cells=True), "cells"), (dict(sample_windows=-1), "sample_windows"),
    (dict(rtol=0.0), "rtol"), (dict(rtol=1.0), "rtol"), (dict(seed=-3), "seed"),
    (dict(receiver="eyeball"), "receiver"), (dict(sync="later"), "sync"),
    (dict(decoder="psychic"), "decoder"), (dict(flags="all"), "flags"),
])
def test_bad_settings_name_the_field(changes, field):
    with pytest.raises(InputError) as info:
        SweepSettings(**changes)
    assert info.value.field == field


def test_check_setting_knows_only_the_setting_axes():
    assert SETTING_AXES == ("receiver", "sync", "decoder")
    for key, good in (("receiver", "pll"), ("sync", "preamble"), ("decoder", "viterbi")):
        check_setting(key, good)
    with pytest.raises(InputError) as info:
        check_setting("Q", 10)
    assert info.value.field == "setting"


def test_the_run_key_follows_what_fixes_a_result(inputs):
    scene, proto = inputs
    key = run_key(scene, proto, SweepSettings())
    assert len(key) == 20 and key == run_key(scene, proto, SweepSettings())
    for changed in (SweepSettings(seed=1), SweepSettings(decoder="calibrated"),
                    SweepSettings(receiver="pll"), SweepSettings(rtol=1e-6),
                    SweepSettings(batched=False), SweepSettings(max_symbols=30_000)):
        assert run_key(scene, proto, changed) != key, changed
    assert run_key(scene.replace(Q=10.0), proto, SweepSettings()) != key
    # the per-window sample changes no count: not part of the key
    assert run_key(scene, proto, SweepSettings(sample_windows=0)) == key


def test_fields_added_later_are_left_out_at_their_default(inputs):
    scene, _ = inputs
    record = model_record(scene)
    assert "clock_drift" not in record and "strain_jitter" not in record
    assert model_record(scene.replace(clock_drift=0.01))["clock_drift"] == 0.01


def test_the_full_models_grid_is_passed_when_the_full_model_runs(inputs):
    scene, _ = inputs
    assert SweepSettings(cells=16, model="full").channel_options(scene)["cells"] == 16
    assert SweepSettings(rtol=1e-6).channel_options(scene) == {"rtol": 1e-6, "atol": 1e-9}


def test_run_keys_of_runs_without_setting_axes_are_unchanged():
    assert {"receiver", "sync"}.isdisjoint(SweepSettings().to_dict())
    assert SweepSettings(receiver="hilbert").to_dict()["receiver"] == "hilbert"
    assert run_key(SCENE, PROTOCOL, SweepSettings(sync="preamble", decoder="template")) \
        != run_key(SCENE, PROTOCOL, SweepSettings(decoder="template"))


def test_run_key_ignores_the_grid_but_not_the_settings():
    k = run_key(SCENE, PROTOCOL, SETTINGS)
    assert k == run_key(SCENE, PROTOCOL, SweepSettings(max_symbols=20, batch=10))
    assert k != run_key(SCENE, PROTOCOL, SweepSettings(max_symbols=20, batch=10, seed=1))
    assert k != run_key(SCENE.replace(Q=1.0), PROTOCOL, SETTINGS)


def test_cells_on_a_reduced_scene_is_an_input_error():
    settings = SweepSettings(cells=8)
    with pytest.raises(InputError, match="cells"):
        settings.channel_options(load_scene("paper-send-signal"))
    with pytest.raises(InputError, match="cells"):
        SweepSettings(cells=4)
