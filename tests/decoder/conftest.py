"""Shared by the decoder tests: the paper's scene and ternary protocol, and synthetic
window periods (what a receiver hands a decoder: ``.periods``, one per window)."""

from types import SimpleNamespace

import numpy as np
import pytest

from hgchan.protocols import load_protocol
from hgchan.scenes import load_scene


@pytest.fixture
def scene():
    return load_scene("paper-send-signal")


@pytest.fixture
def proto():
    return load_protocol("paper-ternary")


@pytest.fixture
def window_periods():
    """``window_periods([T0, T1, ...])``: a stand-in for the receiver's WindowPeriods."""
    return lambda periods: SimpleNamespace(periods=np.asarray(periods, dtype=float))
