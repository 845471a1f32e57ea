"""hgchan.builtin: every built-in scene, protocol and message is found and loads, in a source
tree and in an installed wheel's layout."""

from __future__ import annotations

import doctest
import importlib.util
import shutil
import tomllib
from pathlib import Path

import pytest

import hgchan.builtin
from hgchan.builtin import KINDS, builtin_dir, builtin_paths
from hgchan.errors import InputError
from hgchan.messages import load_message
from hgchan.protocols import load_protocol
from hgchan.scenes import load_scene, preset_names

#: the repository's top level, found from this file, not from the loader
REPO = Path(__file__).resolve().parents[1]


def repo_names(kind: str) -> list[str]:
    """Stems of the repository's ``<kind>/*.toml``, listed independently of the loader."""
    return sorted(p.stem for p in (REPO / kind).glob("*.toml"))


def test_kinds_are_the_top_level_folders():
    assert KINDS == ("scenes", "protocols", "messages")
    for kind in KINDS:
        assert (REPO / kind).is_dir(), kind
        assert repo_names(kind), kind


@pytest.mark.parametrize("kind", KINDS)
def test_the_builtin_folder_holds_the_repository_files(kind):
    # an editable install reads the top-level folder; a wheel (as in CI) its packaged copy
    # hgchan/_<kind>, which must hold the same files, byte for byte
    folder = builtin_dir(kind)
    assert folder in (REPO / kind, Path(hgchan.__file__).parent / f"_{kind}")
    paths = builtin_paths(kind)
    assert sorted(paths) == repo_names(kind)
    for name, path in paths.items():
        assert path == folder / f"{name}.toml"
        assert path.read_bytes() == (REPO / kind / f"{name}.toml").read_bytes()


def test_scenes_no_longer_live_in_the_package():
    assert not (REPO / "src" / "hgchan" / "presets").exists()
    assert sorted(preset_names()) == repo_names("scenes")


@pytest.mark.parametrize("name", repo_names("scenes"))
def test_every_builtin_scene_loads(name):
    assert load_scene(name).name == name


@pytest.mark.parametrize("name", repo_names("protocols"))
def test_every_builtin_protocol_loads(name):
    assert load_protocol(name).name == name


@pytest.mark.parametrize("name", repo_names("messages"))
def test_every_builtin_message_loads(name):
    with open(REPO / "messages" / f"{name}.toml", "rb") as f:
        expected = tomllib.load(f)["text"]
    assert load_message(name) == expected


def test_unknown_kind_names_the_kind():
    with pytest.raises(InputError) as info:
        builtin_paths("presets")
    assert info.value.field == "kind" and info.value.value == "presets"


# --- the wheel layout, on a fake tree holding a copy of the module ----------------------

def module_at(path: Path):
    """A fresh copy of hgchan.builtin whose ``__file__`` is ``path``."""
    path.parent.mkdir(parents=True, exist_ok=True)
    shutil.copy(hgchan.builtin.__file__, path)
    spec = importlib.util.spec_from_file_location(f"fake_builtin_{abs(hash(path))}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_wheel_layout_uses_the_packaged_folders(tmp_path):
    package = tmp_path / "site-packages" / "hgchan"
    module = module_at(package / "builtin.py")
    for kind in KINDS:
        (package / f"_{kind}").mkdir()
        (package / f"_{kind}" / f"one-{kind}.toml").write_text("")
        (package / f"_{kind}" / "notes.txt").write_text("")  # not a .toml: ignored
    for kind in KINDS:
        assert module.builtin_dir(kind) == package / f"_{kind}"
        assert module.builtin_paths(kind) == {f"one-{kind}": package / f"_{kind}" /
                                              f"one-{kind}.toml"}


def test_packaged_folder_wins_over_the_source_tree(tmp_path):
    package = tmp_path / "repo" / "src" / "hgchan"
    module = module_at(package / "builtin.py")
    (tmp_path / "repo" / "scenes").mkdir()
    (tmp_path / "repo" / "scenes" / "top.toml").write_text("")
    assert list(module.builtin_paths("scenes")) == ["top"]
    (package / "_scenes").mkdir()
    (package / "_scenes" / "packaged.toml").write_text("")
    assert list(module.builtin_paths("scenes")) == ["packaged"]


def test_missing_folder_gives_no_files(tmp_path):
    module = module_at(tmp_path / "repo" / "src" / "hgchan" / "builtin.py")
    assert module.builtin_dir("messages") == tmp_path / "repo" / "messages"
    assert module.builtin_paths("messages") == {}


def test_doctests():
    result = doctest.testmod(hgchan.builtin)
    assert result.attempted > 0 and result.failed == 0
