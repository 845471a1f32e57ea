"""The channel base (hgchan.channel.base), without a simulation: the event log, the
sender's interface equilibria per slot from the compression law, the choice of model for
a scene (the cheapest that represents it) and its refusals, and the memory check."""

import numpy as np
import pytest

from hgchan.channel import channel_for, registered_channels
from hgchan.channel.base import EVENT_KINDS, EventLog, strain_segments
from hgchan.errors import InputError
from hgchan.network import load_network
from hgchan.physics.compression import compressed_polymer_fraction
from hgchan.scenes import load_scene
from hgchan.transmitter import StrainSchedule


def test_the_event_log_selects_by_kind_and_gel():
    log = EventLog(np.array([1.0, 2.0, 3.0, 4.0]), np.array([0, 1, 0, 1]),
                   np.array(["deswell", "deswell", "reswell", "strain"]),
                   np.array([False, True, False, False]))
    assert log.select("deswell").tolist() == [1.0, 2.0]
    assert log.select("deswell", 1).tolist() == [2.0]
    assert log.select("slide-in").size == 0 and len(log) == 4
    # records count gels from 1 (gel 1 the receiver), as the JSON output does
    assert log.to_records()[1] == {"t": 2.0, "gel": 2, "kind": "deswell", "merged": True}
    assert set(EVENT_KINDS.values()) == {"reswell", "deswell", "slide-in", "slide-out",
                                         "strain"}


def test_strain_segments_are_the_compression_law_per_slot():
    """Stiff sender (m = inf): Phi2 = (1 + E)^3 both ways (1.2^3 = 1.728); a finite m
    (100): the law's root from Phi0 = 1 (swollen) and Phi_inf (deswollen)."""
    sched = StrainSchedule(np.array([0.0, 100.0, 200.0, 300.0]), np.array([0.0, 0.2, 0.0]),
                           np.array([0, 1, 0]))
    t, E, lo, hi = strain_segments(load_scene("paper-send-signal"), sched)
    assert t.tolist() == [0.0, 100.0, 200.0, 300.0] and E.tolist() == [0.0, 0.2, 0.0]
    assert lo == pytest.approx([1.0, 1.728, 1.0]) and hi == pytest.approx([1.0, 1.728, 1.0])
    soft = load_scene("paper-send-signal").replace(m=100.0)
    _, _, lo, hi = strain_segments(soft, sched)
    assert lo[1] == compressed_polymer_fraction(0.2, 1.0, 100.0)
    assert hi[1] == compressed_polymer_fraction(0.2, soft.Phi_inf, 100.0)
    assert lo[0] == 1.0 and hi[0] == pytest.approx(compressed_polymer_fraction(
        0.0, soft.Phi_inf, 100.0))


def test_every_model_is_registered():
    models = registered_channels()
    assert {"reduced", "full", "network", "full-row"} <= set(models)
    assert all(cls.name == name for name, cls in models.items())


def test_the_cheapest_model_that_represents_the_scene_is_taken():
    assert channel_for(load_scene("paper-send-signal")).name == "reduced"
    full = load_scene("paper-send-signal").replace(gel_interior="resolved",
                                                   swelling="poroelastic",
                                                   water="diffusive", Q=None)
    assert channel_for(full).name == "full"
    assert channel_for(load_network("chain-3")).name == "network"    # networks apart
    assert channel_for(load_scene("paper-send-signal"), "reduced", rtol=1e-6).name == \
        "reduced"


def test_a_model_that_cannot_be_used_is_refused_naming_the_field():
    scene = load_scene("paper-send-signal")
    with pytest.raises(InputError) as info:
        channel_for(scene, "spectral")
    assert info.value.field == "model" and "reduced" in info.value.message
    with pytest.raises(InputError) as info:
        channel_for(scene, "network")                  # a two-gel scene: not offered
    assert info.value.field == "model"
    full = scene.replace(gel_interior="resolved", swelling="poroelastic", water="diffusive",
                         Q=None)
    with pytest.raises(InputError) as info:
        channel_for(full, "reduced")
    assert info.value.field == "model" and "cannot represent" in info.value.message


def test_the_memory_check_refuses_before_a_run(monkeypatch):
    monkeypatch.setenv("HGCHAN_MEMORY_LIMIT", "300M")
    ch = channel_for(load_scene("paper-send-signal"))
    assert ch.check_budget(1000.0, 8, rtol=1e-5) < 2**30
    # 1e5 tau: 24 x 7.1e5 x 14 = 239 MB of rows, over the 100 MiB left (hgchan.budget)
    with pytest.raises(InputError) as info:
        ch.check_budget(1e5, 8, rtol=1e-5)
    assert info.value.field == "duration" and "the reduced model" in info.value.message
    # only the final state kept: nothing recorded, nothing refused; the receiver's record
    # alone: 24 x (25 000 + 131 072) x 14 = 52 MB, accepted
    assert ch.check_budget(1e5, 8, rtol=1e-5, record=False) == 0.0
    assert ch.check_budget(1e5, 8, rtol=1e-5, record="receiver") == pytest.approx(
        24 * 156_072 * 14)
