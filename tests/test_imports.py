"""Imports run one way (issue 23 item 7): from the CLI through plotting, analysis, the
link and the stages, down to the physics. Every ``src/hgchan/**/*.py`` is parsed with
:mod:`ast` (nothing is imported), and every import of an hgchan module, at the top or
inside a function (a lazy import is a dependency too), must go to the module's own layer
or a lower one.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"

#: layers, lowest first; a module belongs to the most specific prefix listed
LAYERS: list[list[str]] = [
    ["hgchan.errors", "hgchan.numeric", "hgchan.registry", "hgchan._toml", "hgchan.builtin",
     "hgchan.signals", "hgchan.processes", "hgchan"],
    ["hgchan.physics", "hgchan.effects", "hgchan.scenes", "hgchan.protocols",
     "hgchan.messages", "hgchan.encoding", "hgchan.transmitter", "hgchan.network.scene",
     "hgchan.network.formula", "hgchan.network"],
    ["hgchan.channel", "hgchan.budget", "hgchan.receiver", "hgchan.decoder"],
    # the link, message by message and compiled (many messages in one call)
    ["hgchan.link", "hgchan.fastlink", "hgchan.network.link", "hgchan.network.diagnostics"],
    ["hgchan.analysis", "hgchan.network.sweep"],
    ["hgchan.plotting"],
    ["hgchan.api", "hgchan.cli", "hgchan._start", "hgchan.__main__"],
]


def layer(module: str) -> int:
    best, rank = -1, -1
    for k, prefixes in enumerate(LAYERS):
        for p in prefixes:
            if (module == p or module.startswith(p + ".")) and len(p) > best:
                best, rank = len(p), k
    return rank


def module_name(path: Path, src: Path = SRC) -> str:
    parts = list(path.relative_to(src).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def imports(path: Path, src: Path = SRC) -> list[tuple[int, str]]:
    tree = ast.parse(path.read_text(), str(path))
    here = module_name(path, src)
    package = here if path.name == "__init__.py" else here.rpartition(".")[0]
    # imports for type checkers only (``if TYPE_CHECKING:``) are not dependencies
    typing_only = {id(n) for block in ast.walk(tree) if isinstance(block, ast.If)
                   and getattr(block.test, "id", getattr(block.test, "attr", "")) ==
                   "TYPE_CHECKING" for stmt in block.body for n in ast.walk(stmt)}
    out = []
    for node in ast.walk(tree):
        if id(node) in typing_only:
            continue
        if isinstance(node, ast.Import):
            out += [(node.lineno, a.name) for a in node.names if a.name.startswith("hgchan")]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")[:len(package.split(".")) - node.level + 1]
                base = ".".join(up + ([base] if base else []))
            if base.startswith("hgchan"):
                # "from hgchan.a import b": b may be a submodule of hgchan.a
                for a in node.names:
                    sub = f"{base}.{a.name}"
                    out.append((node.lineno, sub if layer(sub) != layer(base) and
                                (src / (sub.replace(".", "/") + ".py")).exists()
                                or (src / sub.replace(".", "/")).is_dir() else base))
    return out


def violations() -> list[str]:
    found = []
    for path in sorted((SRC / "hgchan").rglob("*.py")):
        here = module_name(path)
        for line, target in imports(path):
            if layer(target) > layer(here):
                found.append(f"{here}:{line} imports {target} "
                             f"(layer {layer(here)} -> {layer(target)})")
    return found


def test_every_module_has_a_layer():
    for path in (SRC / "hgchan").rglob("*.py"):
        assert layer(module_name(path)) >= 0, path


def test_the_checker_sees_an_upward_import(tmp_path):
    bad = tmp_path / "hgchan" / "scenes.py"
    bad.parent.mkdir()
    bad.write_text("def f():\n    from hgchan.plotting.sweep import write_plots\n"
                   "    from . import link\n")
    (tmp_path / "hgchan" / "link.py").write_text("")
    found = [t for _, t in imports(bad, tmp_path)]
    assert found == ["hgchan.plotting.sweep", "hgchan.link"]
    assert all(layer(t) > layer("hgchan.scenes") for t in found)
    assert layer("hgchan.cli.send") > layer("hgchan.plotting.sweep") > layer(
        "hgchan.analysis.sweep.cells") > layer("hgchan.link") > layer("hgchan.channel.reduced") \
        > layer("hgchan.scenes") > layer("hgchan.errors")
    # the compiled link sits with the link: above the stages it compiles, below analysis
    assert layer("hgchan.fastlink._batch") == layer("hgchan.fastlink.batch") == layer(
        "hgchan.link")
    assert layer("hgchan.analysis.sweep") > layer("hgchan.fastlink.batch") > layer(
        "hgchan.channel.kernels") == layer("hgchan.receiver") == layer("hgchan.decoder")
    kernel = tmp_path / "hgchan" / "channel" / "_kernel.py"
    kernel.parent.mkdir()
    kernel.write_text("from hgchan.fastlink.batch import send_batch\n")
    assert [t for _, t in imports(kernel, tmp_path)] == ["hgchan.fastlink.batch"]
    assert layer("hgchan.fastlink.batch") > layer("hgchan.channel._kernel")


def test_imports_run_one_way():
    assert violations() == []
