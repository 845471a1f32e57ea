"""Every module's doctests, in the default run (issue 23 item 8).

The modules are imported by name, as the rest of the tests import them (one copy of each
registry), and each module's docstring examples run with doctest; a module without
examples passes trivially, so the test also checks that examples exist across the package
(they are the documentation of the public functions: komm's style).
"""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

import hgchan

#: modules not imported here: the entry points run the CLI when imported
SKIP = {"hgchan.__main__", "hgchan.cli.__main__"}


def modules():
    names = ["hgchan"]
    for info in pkgutil.walk_packages(hgchan.__path__, "hgchan."):
        if info.name not in SKIP:
            names.append(info.name)
    return names


@pytest.mark.parametrize("name", modules())
def test_module_doctests(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS
                             | doctest.NORMALIZE_WHITESPACE, verbose=False)
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples failed"


def test_the_public_functions_have_examples():
    counts = {}
    finder = doctest.DocTestFinder()
    for name in modules():
        module = importlib.import_module(name)
        counts[name] = sum(len(t.examples) for t in finder.find(module))
    with_examples = [n for n, c in counts.items() if c]
    assert len(with_examples) >= 40, with_examples
