"""Repository layout: no private name crosses a module boundary inside ``hgchan``.

Every ``src/hgchan/**/*.py`` is parsed with :mod:`ast` (nothing is imported). A private name
is one with a single leading underscore (``_x``; dunders are public protocol). Forbidden:

- ``from hgchan.a import _x`` (absolute or relative) where ``_x`` is a name defined in
  ``hgchan.a``, not a submodule, from any other module;
- ``hgchan.a._x`` or ``alias._x`` attribute access on an imported hgchan module;
- importing a private *module* (``hgchan.a._kernel``) from outside its own package
  ``hgchan.a`` (inside it, e.g. the numba kernel modules of a subpackage, is fine).

And the test tree mirrors ``src/`` (issue 23 item 8): each public module
``src/hgchan/a/b.py`` (no part of its path starts with ``_``) has its own test file
``tests/a/test_b.py``, except the modules on the allow-list :data:`MISSING`, which can only
shrink. Run as a script (``python tests/test_layout.py``) to list the public modules
without their test file, and the test files whose names mirror no module.
"""

from __future__ import annotations

import ast
import functools
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"
TESTS = ROOT / "tests"
PACKAGE = SRC / "hgchan"

#: known violations outside the CLI, each with its owner (to be fixed there, not here):
#: (importing module, "what it reaches") -> owner
ALLOWED: dict[tuple[str, str], str] = {}


def _private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(SRC).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


MODULES = {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def _is_package(module: str) -> bool:
    return module in MODULES and MODULES[module].name == "__init__.py"


def _package_of(module: str) -> str:
    return module if _is_package(module) else module.rpartition(".")[0]


def _private_module_ok(target: str, importer: str) -> bool:
    """A module path with a private part may be imported only from inside that part's
    parent package (``hgchan.channel._kernel`` from within ``hgchan.channel``)."""
    parts = target.split(".")
    for k, part in enumerate(parts):
        if _private(part):
            owner = ".".join(parts[:k])
            if not (importer == owner or importer.startswith(owner + ".")):
                return False
    return True


def _resolve(importer: str, node: ast.ImportFrom) -> str:
    if not node.level:
        return node.module or ""
    base = _package_of(importer).split(".")
    base = base[:len(base) - node.level + 1]
    return ".".join(base + ([node.module] if node.module else []))


def violations_in(module: str, tree: ast.AST) -> list[str]:
    found: list[str] = []
    bound: dict[str, str] = {}  # local name -> hgchan module it is bound to

    def check_module(target: str) -> None:
        if target in MODULES and not _private_module_ok(target, module):
            found.append(f"imports private module {target}")

    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] != "hgchan":
                    continue
                check_module(alias.name)
                if alias.asname:
                    bound[alias.asname] = alias.name
                else:
                    bound["hgchan"] = "hgchan"
        elif isinstance(node, ast.ImportFrom):
            source = _resolve(module, node)
            if source.split(".")[0] != "hgchan":
                continue
            check_module(source)
            for alias in node.names:
                sub = f"{source}.{alias.name}"
                if sub in MODULES:  # a submodule
                    check_module(sub)
                    bound[alias.asname or alias.name] = sub
                elif _private(alias.name) and source != module:
                    found.append(f"from {source} import {alias.name}")
    for node in ast.walk(tree):
        if not isinstance(node, ast.Attribute):
            continue
        chain = []
        value: ast.AST = node
        while isinstance(value, ast.Attribute):
            chain.append(value.attr)
            value = value.value
        if not isinstance(value, ast.Name) or value.id not in bound:
            continue
        path = [bound[value.id], *reversed(chain)]
        # the longest prefix that is a module, then the name reached in it
        for k in range(len(path), 0, -1):
            target = ".".join(path[:k])
            if target in MODULES or k == 1:
                break
        if k < len(path) and _private(path[k]) and target != module:
            found.append(f"{target}.{path[k]}")
    return sorted(set(found))


@functools.cache
def all_violations() -> frozenset[tuple[str, str]]:
    """(module, what it reaches) for every crossing in src/hgchan."""
    return frozenset((module, v) for module, path in MODULES.items()
                     for v in violations_in(module, ast.parse(path.read_text("utf-8"))))


def test_the_checker_finds_each_kind_of_crossing():
    """The rules on small sources (so that a silent checker cannot pass the real test)."""
    cases = {
        "from hgchan.cli.common import _report": ["from hgchan.cli.common import _report"],
        "from .common import _report": ["from hgchan.cli.common import _report"],
        "import hgchan.cli.common as c\nc._report(1)": ["hgchan.cli.common._report"],
        "import hgchan.cli.common\nhgchan.cli.common._report(1)":
            ["hgchan.cli.common._report"],
        "from hgchan.cli import common\ncommon._report(1)": ["hgchan.cli.common._report"],
        "from hgchan.cli.common import report_x, __all__": [],
        "import hgchan.cli.common as c\nc.reported": [],
    }
    for source, expected in cases.items():
        assert violations_in("hgchan.cli.send", ast.parse(source)) == expected, source
    # a module's own names are its own; a private module inside its package is fine
    assert violations_in("hgchan.cli.common", ast.parse(
        "from hgchan.cli.common import _report")) == []
    kernels = [m for m in MODULES if _private(m.rpartition(".")[2])
               and _package_of(m) != "hgchan"]
    assert kernels, "expected private modules (numba kernels) in some subpackage"
    kernel = kernels[0]
    owner = _package_of(kernel)
    inside = f"{owner}.zz_probe"
    assert violations_in(inside, ast.parse(f"import {kernel}")) == []
    assert violations_in("hgchan.cli.send", ast.parse(f"import {kernel}")) == [
        f"imports private module {kernel}"]


def test_no_private_name_crosses_a_module_boundary():
    found = all_violations()
    new = sorted(k for k in found if k not in ALLOWED)
    assert not new, "private names used across modules:\n" + "\n".join(
        f"  {m}: {v}" for m, v in new)


@pytest.mark.parametrize("key", sorted(ALLOWED) or [None])
def test_allow_list_has_no_stale_entries(key):
    if key is None:
        pytest.skip("nothing allowed")
    assert key in all_violations(), f"{key} is fixed: remove it from ALLOWED"


def test_cli_has_no_allowed_exceptions():
    assert not [k for k in ALLOWED if k[0].startswith("hgchan.cli")]


# -- the test tree mirrors src/ --------------------------------------------------------

#: public modules (paths under src/hgchan) still without their own ``tests/a/test_b.py``.
#: The list can only shrink: a module that gets its test file must leave it
#: (test_missing_list_has_no_stale_entries), and a new module must come with its test
#: file (test_every_public_module_has_its_test_file). 67 of 119 modules were on it at the
#: start of issue 23's test-tree work (2026-12-23); none is now. Should a module ever have
#: to wait for its tests, list it here with the reason in a comment.
MISSING: frozenset[str] = frozenset()


def public_modules() -> list[str]:
    """Paths of the public modules under src/hgchan (``"receiver/pll.py"``): no part of the
    path starts with ``_`` (so neither ``__init__.py`` nor the private kernels)."""
    return sorted(str(p.relative_to(PACKAGE).as_posix()) for p in PACKAGE.rglob("*.py")
                  if not any(part.startswith("_") for part in p.relative_to(PACKAGE).parts))


def mirror_of(module: str) -> str:
    """The test file of ``module``: ``"a/b.py"`` -> ``"a/test_b.py"`` (under tests/)."""
    path = Path(module)
    return (path.parent / f"test_{path.stem}.py").as_posix()


def unmirrored_modules() -> list[str]:
    """Public modules whose mirrored test file does not exist."""
    return [m for m in public_modules() if not (TESTS / mirror_of(m)).is_file()]


def unmatched_test_files() -> dict[str, str]:
    """Test files whose name mirrors no public module, each with what it is instead:
    ``"contract"`` (runs every registered variant), ``"private module"`` (``test_x.py``
    beside ``_x.py``), ``"names a module elsewhere: ..."`` (probably in the wrong folder),
    or ``"topic"`` (a theme across modules: faults, hard cases, the CLI...)."""
    mirrors = {mirror_of(m) for m in public_modules()}
    stems: dict[str, list[str]] = {}
    for m in public_modules():
        stems.setdefault(Path(m).stem, []).append(m)
    out: dict[str, str] = {}
    for p in sorted(TESTS.rglob("test_*.py")):
        rel = p.relative_to(TESTS).as_posix()
        if rel in mirrors:
            continue
        name = p.stem.removeprefix("test_")
        folder = PACKAGE / p.parent.relative_to(TESTS)
        if name == "contract":
            out[rel] = "contract"
        elif (folder / f"_{name}.py").is_file():
            out[rel] = "private module"
        elif name in stems:
            out[rel] = "names a module elsewhere: " + ", ".join(stems[name])
        else:
            out[rel] = "topic"
    return out


def test_the_mirror_rule_on_known_paths():
    """The rule on paths whose test file is known (so that a wrong rule cannot pass)."""
    assert mirror_of("receiver/pll.py") == "receiver/test_pll.py"
    assert mirror_of("api.py") == "test_api.py"
    assert mirror_of("encoding/layers/gray.py") == "encoding/layers/test_gray.py"
    modules = public_modules()
    assert "api.py" in modules and "encoding/layers/gray.py" in modules
    assert not [m for m in modules if "/_" in f"/{m}"], "a private module counted as public"
    assert "channel/_rodas.py" not in modules and "receiver/__init__.py" not in modules
    # tests/test_layout.py mirrors no module: it must be found as such
    assert unmatched_test_files()["test_layout.py"] == "topic"


def test_every_public_module_has_its_test_file():
    """A public module ``src/hgchan/a/b.py`` has ``tests/a/test_b.py`` unless it is on
    :data:`MISSING` (which a new module must not join: write its tests instead)."""
    new = [m for m in unmirrored_modules() if m not in MISSING]
    assert not new, ("public modules without their test file (tests/a/test_b.py):\n"
                     + "\n".join(f"  {m} -> tests/{mirror_of(m)}" for m in new))


def test_missing_list_has_no_stale_entries():
    """Every entry of :data:`MISSING` is a public module that still lacks its test file:
    the list can only shrink."""
    unmirrored = set(unmirrored_modules())
    stale = sorted(m for m in MISSING if m not in unmirrored)
    assert not stale, ("these modules have their test file now (or are gone): remove them "
                       "from MISSING:\n" + "\n".join(f"  {m}" for m in stale))


def main() -> int:
    """Print the public modules without their test file and the unmatched test files."""
    modules, missing = public_modules(), unmirrored_modules()
    print(f"{len(missing)} of {len(modules)} public modules lack their test file:")
    for m in missing:
        print(f"  src/hgchan/{m}  ->  tests/{mirror_of(m)}")
    unmatched = unmatched_test_files()
    print(f"\n{len(unmatched)} test files mirror no public module:")
    for rel, what in unmatched.items():
        print(f"  tests/{rel}  ({what})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
