"""Network scenes (hgchan.network.scene): validation (each refusal one InputError naming
the field), roles, the coupling of each topology worked out by hand, graph distances, and
the dict round trip."""

import numpy as np
import pytest

from hgchan.errors import InputError
from hgchan.network.scene import (
    MAX_GELS,
    NetworkScene,
    is_network_data,
    load_network,
    network_from_dict,
    network_names,
)

BASE = {"Q": 40.0, "ell": 25.0}


def gel(name, role="passive", **kw):
    return {"name": name, "role": role, **kw}


def row(*positions, roles=("sender",), **extra):
    """Gels g0, g1, ... at ``positions``: the first with ``roles``, the last a receiver,
    the others passive."""
    names = [f"g{k}" for k in range(len(positions))]
    gels = [{"name": n, "role": "passive", "position": x} for n, x in zip(names, positions)]
    for k, r in enumerate(roles):
        gels[k]["role"] = r
        if r == "relay":                        # a relay listens to the gel before it
            gels[k]["upstream"] = names[k - 1]
    gels[-1]["role"] = "receiver"
    return network_from_dict({**BASE, "topology": "row", "gels": gels, **extra})


def test_a_row_couples_neighbours_by_their_gap():
    """Q_ij = Q ell_ref / gap, gap = x_j - x_i - 1 (each gel 1 a0 wide). Positions 0, 26
    and 38.5: gaps 25 and 11.5, so Q = 40 and 40 * 25 / 11.5 = 86.96; the outer pair is not
    coupled. The listing order does not matter (only positions do)."""
    net = row(0.0, 26.0, 38.5)
    M = net.coupling_matrix()
    expected = np.array([[0, 40, 0], [40, 0, 40 * 25 / 11.5], [0, 40 * 25 / 11.5, 0]])
    assert np.allclose(M, expected)
    assert np.allclose(M, M.T)
    assert net.hops(0) == {0: 0, 1: 1, 2: 2}


def test_the_reference_gap_rescales_every_coupling():
    # reference_gap = 50 a0: two gels 25 a0 apart couple with 40 * 50 / 25 = 80
    net = row(0.0, 26.0, reference_gap=50.0)
    assert net.ref_gap == 50.0
    assert net.coupling_matrix()[0, 1] == pytest.approx(80.0)


def test_a_quasi_static_pool_is_the_complete_graph_of_g_i_g_j_over_sum_g():
    """G = 10, 20, 30 (sum 60): Q_01 = 200/60, Q_02 = 300/60, Q_12 = 600/60; every gel is one
    hop from every other through the pool; a pool with storage has no direct terms."""
    gels = [gel("a", "sender", G=10.0), gel("b", G=20.0), gel("c", "receiver", G=30.0)]
    net = network_from_dict({**BASE, "topology": "pool", "gels": gels})
    assert net.conductances().tolist() == [10.0, 20.0, 30.0]
    M = net.coupling_matrix()
    assert M[0, 1] == pytest.approx(200 / 60) and M[0, 2] == pytest.approx(5.0)
    assert M[1, 2] == pytest.approx(10.0) and np.all(np.diag(M) == 0)
    assert net.hops(2) == {0: 1, 1: 1, 2: 0}
    stored = network_from_dict({**BASE, "topology": "pool", "gels": gels,
                                "pool": {"volume": 2.0}})
    assert not stored.coupling_matrix().any()


def test_edges_take_a_gap_or_a_coupling_of_their_own():
    gels = [gel("a", "sender"), gel("b"), gel("c", "receiver")]
    net = network_from_dict({**BASE, "topology": "edges", "gels": gels, "edges": [
        {"a": "a", "b": "b", "gap": 50.0}, {"a": "b", "b": "c", "Q": 7.0}]})
    assert net.gel_edges() == [(0, 1, pytest.approx(20.0)), (1, 2, 7.0)]
    assert net.hops(0) == {0: 0, 1: 1, 2: 2}


def test_roles_and_names():
    net = row(0.0, 26.0, 52.0, 78.0, roles=("sender", "relay"))
    assert net.n == 4 and net.names == ["g0", "g1", "g2", "g3"]
    assert (net.senders, net.relays, net.receivers) == ([0], [1], [3])
    assert net.with_role("passive", "receiver") == [2, 3]
    assert net.index("g2") == 2
    assert [g.held for g in net.gels] == [True, True, False, False]


def test_a_sender_takes_the_scenes_timing_and_a_relay_its_own_or_zero():
    net = row(0.0, 26.0, 52.0, roles=("sender", "relay"), start_offset=5.0)
    assert net.timing(0)["start_offset"] == 5.0 and net.timing_field(0, "clock_error") == \
        "clock_error"
    assert net.timing(1)["start_offset"] == 0.0
    assert net.clocks_imperfect


def test_to_dict_round_trips_and_replace_validates():
    net = load_network("chain-3")
    again = network_from_dict(net.to_dict())
    assert isinstance(again, NetworkScene) and again == net
    assert net.replace(Q=10.0).physics.Q == 10.0
    with pytest.raises(InputError) as info:
        net.replace(Q=-1.0)
    assert info.value.field == "Q"


def test_the_built_in_networks_load():
    names = network_names()
    assert {"chain-3", "pool-3", "star-1-4"} <= set(names)
    for name in names:
        assert load_network(name).n >= 2
    assert is_network_data({"gels": []}) and not is_network_data({"Q": 1.0})


@pytest.mark.parametrize("data,field", [
    ({"gels": [gel("a", "sender", position=0.0)]}, "gels"),
    ({"gels": [gel("a", "sender", position=0.0), gel("b", "receiver")]}, "gels[1].position"),
    ({"gels": [gel("a", "sender", position=0.0), gel("b", "receiver", position=3.0,
                                                    role2=1)]}, "gels[1].role2"),
    ({"gels": [gel("a", "sender", position=0.0), gel("b", "receiver", position=3.0,
                                                    kappa=0.0)]}, "gels[1].kappa"),
    ({"topology": "ring", "gels": [gel("a", "sender"), gel("b", "receiver")]}, "topology"),
    ({"topology": "edges", "gels": [gel("a", "sender"), gel("b", "receiver")]}, "edges"),
    ({"topology": "edges", "gels": [gel("a", "sender"), gel("b", "receiver")],
      "edges": [{"a": "a", "b": "z", "gap": 3.0}]}, "edges[0].b"),
    ({"topology": "edges", "gels": [gel("a", "sender"), gel("b", "receiver")],
      "edges": [{"a": "a", "b": "b", "gap": 3.0, "Q": 2.0}]}, "edges[0]"),
    ({"topology": "pool", "gels": [gel("a", "sender"), gel("b", "receiver")],
      "pool": {"volume": -1.0}}, "pool.volume"),
    ({"gels": [gel("a", "sender", position=0.0, G=3.0), gel("b", "receiver",
                                                          position=3.0)]}, "gels[0].G"),
])
def test_more_refusals_name_their_field(data, field):
    with pytest.raises(InputError) as info:
        network_from_dict({**BASE, **data})
    assert info.value.field == field
    assert "\n" not in str(info.value)



ROW = {"Q": 40.0, "topology": "row"}


def gels(*specs):
    return [dict(zip(("name", "role", "position"), s)) for s in specs]


@pytest.mark.parametrize("data, field", [
    ({**ROW, "gels": gels(("a", "sender", 0.0), ("b", "receiver", 0.5))}, "gels[1].position"),
    ({**ROW, "gels": gels(("a", "sender", 0.0), ("b", "receiver", 1.0))}, "gels[1].position"),
    ({**ROW, "gels": gels(("a", "sender", 0.0), ("a", "receiver", 5.0))}, "gels[1].name"),
    ({**ROW, "gels": gels(("a", "passive", 0.0), ("b", "receiver", 5.0))}, "gels"),
    ({**ROW, "gels": gels(("a", "sender", 0.0), ("b", "passive", 5.0))}, "gels"),
    ({**ROW, "gels": gels(("a", "sender", 0.0), ("b", "receiver", 5.0),
                           ("c", "relay", 10.0))}, "gels[2].upstream"),
    ({**ROW, "gels": [{"name": "a", "role": "sender", "position": 0.0},
                       {"name": "b", "role": "relay", "position": 5.0, "upstream": "zz"},
                       {"name": "c", "role": "receiver", "position": 10.0}]},
     "gels[1].upstream"),
    ({"topology": "edges", "gels": gels(("a", "sender", None), ("b", "receiver", None),
                                        ("c", "passive", None)),
      "edges": [{"a": "a", "b": "b", "gap": 3.0}]}, "topology"),
    ({"topology": "edges", "gels": gels(("a", "sender", None), ("b", "receiver", None)),
      "edges": [{"a": "a", "b": "b", "Q": -1.0}]}, "edges[0].Q"),
    ({"topology": "edges", "gels": gels(("a", "sender", None), ("b", "receiver", None)),
      "edges": [{"a": "a", "b": "b", "gap": 0.0}]}, "edges[0].gap"),
    ({"topology": "pool", "gels": gels(("a", "sender", None), ("b", "receiver", None)),
      "pool": {"G": -2.0}}, "pool.G"),
    ({**ROW, "Q": -1.0, "gels": gels(("a", "sender", 0.0), ("b", "receiver", 5.0))}, "Q"),
    ({**ROW, "gels": gels(*[(f"g{i}", "sender" if i == 0 else "receiver", 3.0 * i)
                             for i in range(MAX_GELS + 1)])}, "gels"),
])
def test_bad_networks_are_refused_naming_the_field(data, field):
    with pytest.raises(InputError) as info:
        network_from_dict(data)
    assert info.value.field == field
    assert "\n" not in str(info.value)


POOL = {"Q": 40.0, "topology": "pool"}


@pytest.mark.parametrize("data, field, value, words", [
    # a gap of 1e-9 a0: Q_ij = 40 * 25 / 1e-9 = 1e12 beyond the scene's bound on Q (1e6);
    # before, the two-gel scene built from it said "scene.Q: ... (got 999999917259.6)"
    ({**ROW, "ell": 25.0, "gels": gels(("tx", "sender", 0.0), ("rx", "receiver", 1 + 1e-9))},
     "gels[1].position", 1 + 1e-9, "above the bound"),
    # an edge's own Q above the scene's bound: before accepted, then exit 3 (step size
    # underflow at tau = 0)
    ({"topology": "edges", "gels": gels(("a", "sender", None), ("b", "receiver", None)),
      "edges": [{"a": "a", "b": "b", "Q": 1e300}]}, "edges[0].Q", 1e300, "(0, 1e+06]"),
    ({"topology": "edges", "Q": 40.0, "ell": 25.0, "gels": gels(
        ("a", "sender", None), ("b", "receiver", None)),
      "edges": [{"a": "a", "b": "b", "gap": 1e-9}]}, "edges[0].gap", 1e-9, "above the bound"),
    ({**POOL, "gels": gels(("a", "sender", None), ("b", "receiver", None)),
      "pool": {"G": 1e300}}, "pool.G", 1e300, "[0, 1e+06]"),
    # the receiver's G = 0 cuts it off (the reviewer's p3.toml); before, the refusal named
    # the sender's part, ['tx']
    ({**POOL, "gels": [{"name": "tx", "role": "sender"},
                       {"name": "rx", "role": "receiver", "G": 0.0}]},
     "gels[1].G", 0.0, "'rx' (receiver) exchanges with nothing"),
    ({**POOL, "pool": {"G": 0.0}, "gels": [{"name": "tx", "role": "sender", "G": 5.0},
                                           {"name": "rx", "role": "receiver"}]},
     "pool.G", 0.0, "'rx'"),
    ({"topology": "edges", "gels": gels(("tx", "sender", None), ("rx", "receiver", None),
                                        ("far", "receiver", None), ("p", "passive", None)),
      "edges": [{"a": "tx", "b": "rx", "gap": 3.0}, {"a": "far", "b": "p", "gap": 3.0}]},
     "topology", "edges", "['far', 'p'] are cut off from the sender 'tx'"),
    # nan passed the pydantic bound's check as "should be <= 1e6"
    ({**ROW, "Q": float("nan"), "gels": gels(("a", "sender", 0.0), ("b", "receiver", 5.0))},
     "Q", None, "must be a finite number"),
])
def test_couplings_are_bounded_and_refusals_name_the_right_field(data, field, value, words):
    """Found by review: every refusal here named another field, or none (exit 3). Each
    bound is the two-gel scene's on Q (1e6), for a gap's, an edge's and a pool's coupling."""
    with pytest.raises(InputError) as info:
        network_from_dict(data)
    assert info.value.field == field
    if value is not None:
        assert info.value.value == value
    assert words in str(info.value) and "\n" not in str(info.value)


def test_the_weakest_coupling_is_the_smallest_link_by_hand():
    """Q_ij = Q ell / gap: gaps of 25 and 50 a0 at Q = 40, ell = 25 give 40 and 20; a
    quasi-static pool of G = 40, 40, 10 gives G_i G_j / sum G = 400/90 for the weakest
    pair; a pool with storage has no gel-gel terms, so its smallest G (10)."""
    assert row(0.0, 26.0, 77.0).weakest_coupling() == pytest.approx(20.0)
    pool = {**BASE, "topology": "pool", "gels": [
        gel("a", "sender", G=40.0), gel("b", G=40.0), gel("c", "receiver", G=10.0)]}
    assert network_from_dict(pool).weakest_coupling() == pytest.approx(400 / 90)
    stored = {**pool, "pool": {"G": 40.0, "volume": 2.0}}
    assert network_from_dict(stored).weakest_coupling() == pytest.approx(10.0)


@pytest.mark.parametrize("field, value, words", [
    ("m", float("nan"), "or inf"),              # m keeps inf: not "must be finite"
    ("m", float("-inf"), "or inf"),
    ("name", float("nan"), "valid string"),     # a text field: not "must be finite"
    ("swelling", float("inf"), "'instant'"),    # a switch says its choices
    ("catalyst_in_water", float("nan"), "valid boolean"),
    ("Q", float("nan"), "finite"),              # a bounded number: finite
    ("A", float("-inf"), "finite"),
    ("B", "abc", "valid number"),
])
def test_a_non_finite_or_text_value_is_refused_for_the_right_reason(field, value, words):
    """Every scene field at nan, inf, -inf or a string: one InputError naming the field and
    the value, with the field's own reason. Before, every non-finite value of any field was
    said to be "must be a finite number" (of a string field, of m which takes inf)."""
    with pytest.raises(InputError) as err:
        load_network("chain-3", {field: value})
    assert err.value.field == field
    assert words in err.value.message
    assert repr(value) in str(err.value)


def test_a_refusal_of_the_whole_physics_table_quotes_the_change_asked_for():
    # advection needs poroelastic swelling: a model-wide refusal, whose pydantic input is
    # the whole table; the value quoted is the change, as for a two-gel scene
    with pytest.raises(InputError) as err:
        load_network("chain-3", {"advection": True})
    assert err.value.value == {"advection": True}


def _shown_keys(name):
    """Every key ``hgchan network show NAME`` prints, as ``--set`` names it, with its
    value: the top-level ones, ``gels[k].FIELD``, ``edges[k].FIELD``, ``pool.FIELD``."""
    import tomllib

    from hgchan.network.scene import builtin_network_dir

    data = tomllib.loads((builtin_network_dir() / f"{name}.toml").read_text())
    keys = {}
    for key, value in data.items():
        if key in ("gels", "edges"):
            for k, row_ in enumerate(value):
                keys.update({f"{key}[{k}].{f}": v for f, v in row_.items()})
        elif key == "pool":
            keys.update({f"pool.{f}": v for f, v in value.items()})
        keys[key] = value
    return keys


@pytest.mark.parametrize("name", network_names())
def test_every_key_network_show_prints_can_be_set(name):
    """Issue 19: --set topology=... and --set reference_gap=... said "unknown key", and no
    gel, edge or pool field could be set. Each key the scene file shows, set to the value
    it has, must give the same scene (only Q of a pool with a [pool] table, or of an edge
    list whose every edge has its own Q, is refused: it changes nothing there, the next
    tests)."""
    net = load_network(name)
    unchanged = net.to_dict()
    q_unused = net.topology == "pool" or (net.topology == "edges"
                                          and all(e.Q is not None for e in net.edges))
    for key, value in _shown_keys(name).items():
        if key == "Q" and q_unused:
            continue
        assert load_network(name, {key: value}).to_dict() == unchanged, key


def test_a_gel_field_set_by_index_or_name_changes_the_couplings_by_hand():
    """chain-3: gels at 0, 26, 52 (each 1 a0 wide), Q = 40 at the reference gap 25. Moving
    g2 to 30 gives gaps 29 and 21: Q = 40*25/29 and 40*25/21. reference_gap = 50 doubles
    every coupling (40*50/25 = 80). A gel may be named by index or by name."""
    moved = load_network("chain-3", {"gels[1].position": 30.0})
    M = moved.coupling_matrix()
    assert M[0, 1] == pytest.approx(40 * 25 / 29) and M[1, 2] == pytest.approx(40 * 25 / 21)
    assert load_network("chain-3", {"gels[g2].position": 30.0}).to_dict() == moved.to_dict()
    doubled = load_network("chain-3", {"reference_gap": 50.0}).coupling_matrix()
    assert doubled[0, 1] == pytest.approx(80.0) and doubled[1, 2] == pytest.approx(80.0)
    assert load_network("chain-3", {"gels[rx].kappa": 1.2}).gels[2].kappa == 1.2
    assert load_network("pool-3", {"pool.G": 10.0}).conductances().tolist() == [10.0] * 3


def test_a_row_rewritten_as_edges_is_the_same_network():
    """--set topology=edges with the row's gaps as edges: the coupling matrix is the row's
    (Q = 40 per 25-a0 gap); the row's positions are dropped, not left to be ignored."""
    edges = [{"a": "tx", "b": "g2", "gap": 25.0}, {"a": "g2", "b": "rx", "gap": 25.0}]
    net = load_network("chain-3", {"topology": "edges", "edges": edges})
    assert net.topology == "edges" and all(g.position is None for g in net.gels)
    assert np.array_equal(net.coupling_matrix(), load_network("chain-3").coupling_matrix())
    pooled = load_network("chain-3", {"topology": "pool"})  # G defaults to the scene's Q
    assert pooled.conductances().tolist() == [40.0] * 3


@pytest.mark.parametrize("name, changes, field, words", [
    ("chain-3", {"topology": "edges"}, "topology", "[[edges]]"),
    ("relay-row", {"topology": "row"}, "topology", "position"),
    ("chain-3", {"gels[3].kappa": 1.0}, "gels[3].kappa", "3 gels"),
    ("chain-3", {"gels[zz].kappa": 1.0}, "gels[zz].kappa", "names no row"),
    ("chain-3", {"gels[--1].kappa": 1.0}, "gels[--1].kappa", "names no row"),  # was exit 1
    ("chain-3", {"gels[\u00b2].kappa": 1.0}, "gels[\u00b2].kappa", "names no row"),  # "²"
    ("chain-3", {"gels[\u0661].kappa": 1.0}, "gels[\u0661].kappa", "names no row"),  # not 1
    ("chain-3", {"gels[1].colour": "red"}, "gels[1].colour", "extra"),
    ("chain-3", {"pool.G": 3.0}, "pool", "ignore"),           # a pool on a row
    ("chain-3", {"edges": [{"a": "tx", "b": "rx", "Q": 1.0}]}, "edges", "ignore"),
    ("pool-3", {"gels[0].position": 0.0}, "gels[0].position", "ignore"),
    ("pool-3", {"reference_gap": 3.0}, "reference_gap", "pool"),
    ("relay-row", {"reference_gap": 3.0}, "reference_gap", "Q of its own"),
    ("pool-3", {"Q": 3.0}, "Q", "pool.G"),                    # Q is unused there
    ("relay-row", {"Q": 1e-6}, "Q", "edges[k].Q"),            # every edge has its own Q
    ("relay-row", {"edges": 0}, "edges", "list"),
])
def test_a_change_that_cannot_work_is_refused_naming_the_field(name, changes, field, words):
    with pytest.raises(InputError) as err:
        load_network(name, changes)
    assert err.value.field == field and words in err.value.message


@pytest.mark.parametrize("name, key", [
    ("chain-3", "gels[0].clock_error"),   # said "should be less than 0.1" of true
    ("chain-3", "gels[0].kappa"), ("chain-3", "gels[0].position"),
    ("relay-row", "edges[0].Q"), ("pool-3", "pool.G"), ("pool-3", "gels[1].G"),
    ("chain-3", "reference_gap"),
])
def test_a_boolean_is_no_number_in_a_network_field(name, key):
    """pydantic takes true for 1.0 in a number field: a gel's kappa or G, an edge's Q, a
    reference gap ran as 1.0 (and clock_error = true was refused as "less than 0.1")."""
    with pytest.raises(InputError) as err:
        load_network(name, {key: True})
    assert err.value.field == key and err.value.value is True
    assert "boolean" in err.value.message or key == "reference_gap"


@pytest.mark.parametrize("changes, field, words", [
    ({"kappa1": 2.0}, "kappa1", "gels[k].kappa"),   # a network never reads them: they ran
    ({"kappa2": 2.0}, "kappa2", "gels[k].kappa"),   # and changed nothing
    ({"E": 0.1}, "E", "levels"),
    ({"gels[0].levels": [0.0, 0.1, 0.1]}, "gels[0].levels", "strictly increasing"),
    ({"gels[0].levels": [0.1]}, "gels[0].levels", "at least two"),
    ({"Q": 0.0}, "Q", "couples no gap"),             # named topology before
])
def test_a_value_a_network_cannot_use_is_refused(changes, field, words):
    with pytest.raises(InputError) as err:
        load_network("chain-3", changes)
    assert err.value.field == field and words in err.value.message


def test_a_name_given_twice_names_both_gels():
    """--set gels[1].name=rx on chain-3 (tx, g2, rx) named only gels[2], the gel that was
    not changed; the refusal names both."""
    with pytest.raises(InputError) as err:
        load_network("chain-3", {"gels[1].name": "rx"})
    assert err.value.field == "gels[2].name" and "gels[1]" in err.value.message
