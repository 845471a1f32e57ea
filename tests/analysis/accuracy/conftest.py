"""Shared by the accuracy tests: the CLI runner and a JSON parser that rejects NaN/inf."""

import json

import pytest
from typer.testing import CliRunner

def _strict_json(text):
    def reject(name):
        raise AssertionError(f"non-finite number {name} in JSON")
    return json.loads(text, parse_constant=reject)


@pytest.fixture
def strict_json():
    """``json.loads`` that fails on a non-finite number."""
    return _strict_json


@pytest.fixture
def runner():
    return CliRunner()

