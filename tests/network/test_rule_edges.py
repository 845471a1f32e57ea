"""The edges of the network rules, one test per rule whose boundary a mutation moved
without any test failing (2026-12-24, a helper's 92 hand mutants of the network and budget
code: 20 real survivors). Each expected value comes from the rule as its docstring or the
docs state it, worked out by hand here; none is read back from the code."""

from __future__ import annotations

import re

import numpy as np
import pytest

from hgchan.errors import InputError
from hgchan.network import load_network, network_from_dict
from hgchan.protocols import load_protocol

BASE = {"A": 1.0, "B": 15.0, "Y_star": 5.0, "Phi_inf": 1.5, "Q": 40.0}


def _edges(gels, edges):
    return network_from_dict({**BASE, "topology": "edges", "gels": gels, "edges": edges})


# ------------------------------------------------------------------ scene validation

def test_an_edge_of_zero_coupling_is_refused():
    """A coupling must be positive (docs/networks.md: "a negative coupling" and a dead
    link are bad input): a triangle whose third edge has Q = 0 names that edge."""
    gels = [{"name": "tx", "role": "sender"}, {"name": "a"}, {"name": "rx", "role": "receiver"}]
    with pytest.raises(InputError) as err:
        _edges(gels, [{"a": "tx", "b": "a", "Q": 40.0}, {"a": "a", "b": "rx", "Q": 40.0},
                      {"a": "tx", "b": "rx", "Q": 0.0}])
    assert err.value.field == "edges[2].Q"


def test_a_negative_row_index_is_refused():
    """``gels[-1].kappa``: Python's negative index would quietly mean the last gel; a
    row index is a number from 0 to N - 1."""
    with pytest.raises(InputError):
        load_network("chain-3", {"gels[-1].kappa": 2.0})


def test_a_relay_cannot_listen_to_itself():
    gels = [{"name": "tx", "role": "sender", "position": 0.0},
            {"name": "h", "role": "relay", "upstream": "h", "position": 26.0},
            {"name": "rx", "role": "receiver", "position": 52.0}]
    with pytest.raises(InputError) as err:
        network_from_dict({**BASE, "topology": "row", "gels": gels})
    assert err.value.field == "gels[1].upstream" and "another gel" in err.value.message


def test_the_clock_bound_is_an_open_interval():
    """clock_error + clock_drift must lie in (-0.1, 0.1): 0.05 + 0.05 is on the bound and
    refused; 0.05 + 0.0499 is inside."""
    def row(drift):
        return network_from_dict({**BASE, "topology": "row", "gels": [
            {"name": "tx", "role": "sender", "position": 0.0, "clock_error": 0.05,
             "clock_drift": drift},
            {"name": "rx", "role": "receiver", "position": 26.0}]})
    with pytest.raises(InputError) as err:
        row(0.05)
    assert "clock_drift" in err.value.field
    assert row(0.0499).n == 2


def test_a_gap_whose_coupling_passes_the_bound_is_refused():
    """Q_ij = Q ell / ell_ij with ell = the reference gap (25 a0 for a row 26 apart; here
    the scene's default) and Q = 40: a gap of 6.7e-4 a0 couples with about 40 * 25 /
    6.7e-4 = 1.49e6, above the bound of 1e6 on any coupling; a gap of 2e-3 a0 (5e5) is
    accepted. The bound is the scene's own (Scene.Q's le)."""
    from hgchan.network.scene import MAX_COUPLING

    assert MAX_COUPLING == 1e6

    def row(gap):
        return network_from_dict({**BASE, "topology": "row", "reference_gap": 25.0, "gels": [
            {"name": "tx", "role": "sender", "position": 0.0},
            {"name": "rx", "role": "receiver", "position": 1.0 + gap}]})
    with pytest.raises(InputError) as err:
        row(6.7e-4)
    assert err.value.field == "gels[1].position" and "Q = 1.49e+06" in err.value.message
    assert row(2e-3).n == 2


def test_n_above_the_maximum_names_the_grid_axis():
    from hgchan.network.scene import MAX_GELS
    from hgchan.network.sweep import parse_axes

    assert parse_axes([f"N={MAX_GELS}"])["N"] == (MAX_GELS,)
    with pytest.raises(InputError) as err:
        parse_axes([f"N={MAX_GELS + 1}"])
    assert err.value.field == "grid.N"


# ------------------------------------------------------------------ link rules

def test_the_nearest_source_is_nearest_in_hops_first():
    """_nearest_source: "the nearest in hops; of several as near, the strongest weakest
    link". rx is one hop from the relay h (Q 0.003) and two from tx (Q 40, 40): h, however
    weak its link."""
    from hgchan.network.link import _nearest_source

    gels = [{"name": "tx", "role": "sender"}, {"name": "a"},
            {"name": "h", "role": "relay", "upstream": "a"},
            {"name": "rx", "role": "receiver"}]
    net = _edges(gels, [{"a": "tx", "b": "a", "Q": 40.0}, {"a": "a", "b": "h", "Q": 10.0},
                        {"a": "a", "b": "rx", "Q": 40.0}, {"a": "h", "b": "rx", "Q": 0.003}])
    assert _nearest_source(net, 3, [0, 2]) == 2


def test_a_path_width_is_the_best_shortest_paths_weakest_link():
    """A diamond tx -40- a -40- rx and tx -0.003- b -40- rx: two shortest paths of two
    hops, weakest links 40 and 0.003; the width is the best of them, 40."""
    from hgchan.network.link import _path_widths

    gels = [{"name": "tx", "role": "sender"}, {"name": "a"}, {"name": "b"},
            {"name": "rx", "role": "receiver"}]
    net = _edges(gels, [{"a": "tx", "b": "a", "Q": 40.0}, {"a": "tx", "b": "b", "Q": 0.003},
                        {"a": "a", "b": "rx", "Q": 40.0}, {"a": "b", "b": "rx", "Q": 40.0}])
    w = _path_widths(net, 0)
    assert w[3] == 40.0 and w[2] == 0.003 and w[1] == 40.0


def test_backflow_warns_above_the_threshold_only():
    """Relays were measured to work across links up to Q = 0.01 (docs/networks.md §10):
    a link of exactly 0.01 gets no warning, 0.0101 does."""
    from hgchan.network.link import RELAY_BACK_COUPLING, relay_backflow

    assert RELAY_BACK_COUPLING == 0.01
    assert relay_backflow(load_network("relay-row", {"edges[2].Q": 0.01})) == []
    assert len(relay_backflow(load_network("relay-row", {"edges[2].Q": 0.0101}))) == 1


def test_a_held_gel_cannot_be_decoded():
    """``--at h1`` on relay-row: a held gel's width follows its actuator, so decoding it
    says nothing about the channel; refused naming ``at``."""
    from hgchan.network.link import decode_targets

    with pytest.raises(InputError) as err:
        decode_targets(load_network("relay-row"), ["h1"])
    assert err.value.field == "at"


def test_a_relay_re_sends_an_erasure_as_symbol_zero():
    """delayed's docstring: ``lead`` idle slots at the first level, then the symbols, an
    erasure (-1) sent as symbol 0: lead 1 and [-1, 2] play [0, 0, 2]."""
    from hgchan.network.link import delayed

    pr = load_protocol("paper-ternary")
    sched = delayed(np.array([-1, 2]), 1, 0, np.asarray(pr.levels), pr)
    assert list(sched.symbols) == [0, 0, 2]


def test_relays_decode_after_the_relay_whose_frame_they_re_play():
    """_relay_order: a relay comes after its source relay, whatever the hops. relay-row's
    h1 (index 2, nearer the sender) given h2 (index 4) as its source must come after it."""
    from hgchan.network.link import _relay_order

    net = load_network("relay-row")
    assert [net.names[k] for k in (2, 4)] == ["h1", "h2"]
    assert _relay_order(net, {2: 4, 4: 0}) == [4, 2]
    assert _relay_order(net, {2: 0, 4: 2}) == [2, 4]


# ------------------------------------------------------------------ diagnostics

def _log(times):
    """A trace whose gel i deswells at ``times[i]``."""
    from types import SimpleNamespace

    from hgchan.channel.base import EventLog

    t = np.concatenate([np.asarray(x, float) for x in times])
    gel = np.concatenate([np.full(len(x), i) for i, x in enumerate(times)])
    order = np.argsort(t, kind="stable")
    log = EventLog(t[order], gel[order], np.array(["deswell"] * t.size)[order],
                   np.zeros(t.size, bool))
    return SimpleNamespace(t=np.array([0.0, 1000.0]), events=log)


def _pair():
    return network_from_dict({**BASE, "topology": "row", "gels": [
        {"name": "tx", "role": "sender", "position": 0.0},
        {"name": "rx", "role": "receiver", "position": 26.0}]})


def test_a_gel_three_percent_slower_is_not_locked():
    """Mean periods within tol = 1 % is one of the locking tests: periods 50 and 51.5
    (3 % apart) over the window [500, 1000] slip by 0.3 cycles (a drift of 1.9 rad, below
    pi, so only the period test can tell), and the cycle counts 10 and 10 agree."""
    from hgchan.network.diagnostics import locking_table

    rows = locking_table(_pair(), _log([np.arange(0.0, 1000.0, 50.0),
                                        np.arange(0.0, 1000.0, 51.5)]))
    assert rows[1]["ratio"] == pytest.approx(51.5 / 50.0, rel=1e-9)
    assert rows[1]["phase_drift"] < np.pi
    assert rows[1]["locked"] is False


def test_a_gel_whose_phase_swings_by_more_than_pi_is_not_locked():
    """Same mean period as the sender (deswells at 50 k + 15 sin(2 pi k / 10): the first
    and last in the window [500, 1000], k = 10 and 20, fall on 500 and 1000 exactly, so
    the mean period is 50 and the ratio 1), but over the window's one cycle of the swing
    the phase difference ranges over about 2 * 2 pi 15/50 = 1.2 pi: above pi, so not
    locked (1:1 locking is a bounded phase difference)."""
    from hgchan.network.diagnostics import locking_table

    k = np.arange(0, 21)
    rows = locking_table(_pair(), _log([np.arange(0.0, 1000.0, 50.0),
                                        50.0 * k + 15.0 * np.sin(2 * np.pi * k / 10)]))
    assert rows[1]["ratio"] == pytest.approx(1.0, abs=1e-9)
    assert np.pi < rows[1]["phase_drift"] < 2 * np.pi
    assert rows[1]["locked"] is False
