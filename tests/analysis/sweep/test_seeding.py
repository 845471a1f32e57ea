"""Seeds of a sweep (hgchan.analysis.sweep.seeding): a cell's generator depends on the
base seed and its key only, by the recipe its docstring states (which stored sweeps rely
on: a change would make resumed runs draw other numbers), and chunks are its children."""

import hashlib
import struct

import numpy as np
import pytest

from hgchan.analysis.sweep import SweepSettings
from hgchan.analysis.sweep.seeding import SEED_LIMIT, cell_rng, check_seed, chunk_rng
from hgchan.errors import InputError
from hgchan.scenes import load_scene

SCENE = load_scene("paper-send-signal")


def documented(seed, key, spawn_key=()):
    """SeedSequence([seed, *the first 16 bytes of sha256(key) as 4 little-endian uint32])."""
    words = struct.unpack("<4I", hashlib.sha256(key.encode()).digest()[:16])
    return np.random.SeedSequence([seed, *words], spawn_key=spawn_key)


def test_a_cells_generator_is_the_documented_one():
    key = "Q=10|dtau=60"
    got = cell_rng(7, key).integers(0, 2**32, 5)
    assert got.tolist() == np.random.default_rng(documented(7, key)).integers(
        0, 2**32, 5).tolist()
    assert got.tolist() == cell_rng(7, key).integers(0, 2**32, 5).tolist()   # reproducible
    assert got.tolist() != cell_rng(8, key).integers(0, 2**32, 5).tolist()
    assert got.tolist() != cell_rng(7, "Q=10|dtau=61").integers(0, 2**32, 5).tolist()


def test_chunk_i_is_the_cells_ith_child():
    key = "cell"
    children = documented(3, key).spawn(4)
    for i in (0, 3):
        want = np.random.default_rng(children[i]).random(3)
        assert chunk_rng(3, key, i).random(3).tolist() == want.tolist()
    assert chunk_rng(3, key, 0).random() != chunk_rng(3, key, 1).random()


@pytest.mark.parametrize("seed", [0, 7, SEED_LIMIT - 1, np.int64(5), 3.0])
def test_good_seeds(seed):
    assert check_seed(seed) == int(seed) and type(check_seed(seed)) is int


@pytest.mark.parametrize("seed", [-1, SEED_LIMIT, 3.5, None])
def test_bad_seeds_name_the_field(seed):
    with pytest.raises(InputError) as info:
        check_seed(seed, field="settings.seed")
    assert info.value.field == "settings.seed" and info.value.value is seed


def test_cell_rng_depends_only_on_seed_and_key():
    a = cell_rng(0, '{"Q":1.0}').integers(0, 1000, 8)
    assert np.array_equal(a, cell_rng(0, '{"Q":1.0}').integers(0, 1000, 8))
    assert not np.array_equal(a, cell_rng(1, '{"Q":1.0}').integers(0, 1000, 8))
    assert not np.array_equal(a, cell_rng(0, '{"Q":2.0}').integers(0, 1000, 8))


@pytest.mark.parametrize("seed", [-1, 2**63, 10**23, 1.5, float("nan"), "7", True])
def test_seeds_outside_int64_are_input_errors(seed):
    with pytest.raises(InputError, match="seed"):
        cell_rng(seed, "cell")
    with pytest.raises(InputError, match="seed"):
        SweepSettings(seed=seed)
    if not isinstance(seed, (str, bool)):
        with pytest.raises(Exception, match="seed"):
            SCENE.replace(seed=seed)
