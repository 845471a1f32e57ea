"""Repository layout: no private name crosses a module boundary inside ``hgchan``.

Every ``src/hgchan/**/*.py`` is parsed with :mod:`ast` (nothing is imported). A private name
is one with a single leading underscore (``_x``; dunders are public protocol). Forbidden:

- ``from hgchan.a import _x`` (absolute or relative) where ``_x`` is a name defined in
  ``hgchan.a``, not a submodule, from any other module;
- ``hgchan.a._x`` or ``alias._x`` attribute access on an imported hgchan module;
- importing a private *module* (``hgchan.a._kernel``) from outside its own package
  ``hgchan.a`` (inside it, e.g. the numba kernel modules of a subpackage, is fine).
"""

from __future__ import annotations

import ast
import functools
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"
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
