"""The "Extending hgchan" examples (docs/extending.md), run as written: a codec layer and a channel
model, each one class in this file, registered by defining it and used by name.

(The receiver and decoder examples are in tests/test_link.py.) Each extension is checked
against something known independently: the layer's round trip and its symbols for "PRR"
worked out by hand; the toy channel's widths have the strong-coupling period of each
slot's strain by construction, so the formula decoder must read the levels back exactly.
"""

from __future__ import annotations

import numpy as np
import pytest

from hgchan.channel import Channel, ChannelTrace, EventLog, channel_for, registered_channels
from hgchan.encoding.layers.base import ERASURE, Layer
from hgchan.link import send
from hgchan.physics.periods import strong_coupling_period
from hgchan.protocols import load_protocol
from hgchan.scenes import load_scene


# --- README example 1: a codec layer -----------------------------------------------------

class ReverseLayer(Layer):
    """Send each character's digits last first (a toy interleaver)."""

    name = "reverse"

    def encode(self, digits):
        return digits[:, ::-1]

    def decode(self, symbols, n):
        return np.where(symbols < 0, ERASURE, symbols)[:, ::-1]


def test_a_layer_is_one_class_and_a_codec_spec_names_it():
    proto = load_protocol("paper-ternary", {"codec": "letters+reverse"})
    # P = 16 = 121 and R = 18 = 200 in base 3 (the paper's code), reversed per letter
    assert proto.encode("PRR").tolist() == [1, 2, 1, 0, 0, 2, 0, 0, 2]
    tx = send("PRR", load_scene(), proto)
    assert tx.decoded_text == "PRR"


# --- README example 2: a channel model ---------------------------------------------------

def define_formula_channel():
    """The README's channel model. Defined inside a function so that it joins the registry
    only for the test below (a model that supports every scene would otherwise be offered
    to every other test in the session)."""

    class FormulaChannel(Channel):
        """A square-wave receiver width with the strong-coupling period T(E) of each slot's
        strain (:func:`hgchan.physics.periods.strong_coupling_period`): a stand-in for a
        real model, with no chemistry at all."""

        name = "toy-formula"

        @classmethod
        def supports(cls, scene):
            return None

        @classmethod
        def cost(cls):
            return 1e9  # never picked unless asked for by name

        def transmit(self, schedule):
            s = self.scene
            t = np.arange(0.0, schedule.duration, 0.01)
            slot = np.searchsorted(schedule.switch_times, t, side="right") - 1
            E = schedule.levels[slot]
            T = np.array([strong_coupling_period(e, A=s.A, B=s.B, Y_star=s.Y_star,
                                                 Phi_inf=s.Phi_inf, m=s.m) for e in E])
            phase = np.concatenate([[0.0], np.cumsum(np.diff(t) / T[1:])])
            width = np.where((phase % 1.0) < 0.5, 1.0, 1.0 / s.Phi_inf)
            w = np.column_stack([width, width])
            none = np.empty(0)
            return ChannelTrace(scene=s.name, model=self.name, t=t, X=w, Y=w, Phi=1.0 / w,
                                width=w, strain=E,
                                events=EventLog(none, none.astype(int), none,
                                                none.astype(bool)))

    return FormulaChannel


@pytest.fixture
def formula_channel():
    cls = define_formula_channel()
    yield cls
    Channel._registry.pop(cls.name)  # the test's own registration, undone


def test_a_channel_model_is_one_class_picked_by_name(formula_channel):
    assert "toy-formula" in registered_channels()
    assert type(channel_for(load_scene())).__name__ == "ReducedChannel"  # cost: never default
    tx = send("PRR", load_scene(), load_protocol("paper-ternary"), model="toy-formula")
    assert tx.trace.model == "toy-formula"
    assert tx.decoded_text == "PRR"
    # the widths carry the formula's period exactly, so the strain estimates are the levels
    assert np.allclose(tx.decoded.strain, [0.2, 0.4, 0.2, 0.4, 0, 0, 0.4, 0, 0], atol=2e-3)
