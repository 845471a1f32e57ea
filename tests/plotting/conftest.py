"""Shared by the plotting tests: catch a figure before it is saved, to compare what it
draws with what it was given."""

import pytest


@pytest.fixture
def catch_figures(monkeypatch):
    """``caught = catch_figures(module)``: ``module.save_figure`` appends the figure to
    ``caught`` (and returns the path) instead of writing and closing it."""
    def catch(module):
        caught = []
        monkeypatch.setattr(module, "save_figure",
                            lambda fig, path: caught.append(fig) or path)
        return caught
    return catch
