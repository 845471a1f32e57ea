"""The network sweep: rows per grid point and gel, resume, and the two limits whose SER is
known without the code: a strongly coupled row decodes everywhere (SER 0), and gels that
barely couple (Q = 1e-5) receive nothing, so they guess: the SER of a guess among three
levels is 2/3."""

from __future__ import annotations

import pytest

from hgchan.errors import InputError
from hgchan.network import load_network
from hgchan.network.sweep import NetworkSweep, parse_axes, run_sweep, sweep_table
from hgchan.protocols import load_protocol


def test_sweep_rows_limits_and_resume(tmp_path):
    path = tmp_path / "net.sqlite"
    spec = NetworkSweep(load_network("chain-3"), load_protocol("paper-ternary"),
                        parse_axes(["N=3,4", "Q=40,1e-5"]), symbols=60, batch=30)
    first = run_sweep(spec, path)
    assert first == {"points": 4, "computed": 4, "skipped": 0}
    rows = sweep_table(path, spec)
    assert len(rows) == 2 + 2 + 3 + 3  # N - 1 decoded gels per point
    for r in rows:
        assert r["symbols"] == 60
        if r["Q"] == 40:
            assert r["errors"] == 0
        else:
            assert 0.4 <= r["ser"] <= 0.95  # a guess: 2/3 expected
    again = run_sweep(spec, path)
    assert again == {"points": 4, "computed": 0, "skipped": 4}
    assert sweep_table(path, spec) == rows


@pytest.mark.parametrize("items, field", [(["M=3"], "grid"), (["N=2,x"], "grid.N"),
                                          (["Q=-1"], "grid.Q")])
def test_bad_axes(items, field):
    with pytest.raises(InputError) as info:
        parse_axes(items)
    assert info.value.field == field


def test_row_axes_refused_on_other_topologies():
    with pytest.raises(InputError, match="not a row"):
        NetworkSweep(load_network("star-1-4"), load_protocol("paper-ternary"),
                     parse_axes(["N=3"]))
    with pytest.raises(InputError, match="is a pool") as info:
        NetworkSweep(load_network("pool-3"), load_protocol("paper-ternary"),
                     parse_axes(["gap=3"]))
    assert info.value.field == "grid.gap"


def _row_with_relay(gaps=(25.0, 25.0, 25.0)):
    """The reviewer's rowrelay.toml: tx, f0 (kappa 2), relay h1 (listening to f0), rx."""
    from hgchan.network.scene import network_from_dict

    gels = [{"name": "tx", "role": "sender"}, {"name": "f0", "role": "passive", "kappa": 2.0},
            {"name": "h1", "role": "relay", "upstream": "f0", "levels": [0.0, 0.1, 0.2],
             "start_offset": 5.0}, {"name": "rx", "role": "receiver"}]
    x = 0.0
    for g, gap in zip(gels, (0.0, *gaps)):
        x += gap + (1.0 if gap else 0.0)
        g["position"] = x
    return network_from_dict({"Q": 40.0, "ell": 25.0, "topology": "row", "gels": gels})


def test_the_gap_axis_rescales_the_scenes_own_gels():
    """Before, ``gap`` rebuilt the row as one sender, passive gels and one receiver: the
    relay, f0's kappa and the relay's levels and offset were dropped, and the gels renamed
    g0..g3 (found by review; this test failed then). Now the scene at its own first gap
    is the scene itself, and another gap scales every gap by the same factor."""
    from hgchan.network.sweep import network_at

    net = _row_with_relay()
    assert network_at(net, {"gap": 25.0}).to_dict() == net.to_dict()
    uneven = _row_with_relay((25.0, 50.0, 10.0))
    wide = network_at(uneven, {"gap": 50.0})
    assert [g.model_dump(exclude={"position"}) for g in wide.gels] == \
        [g.model_dump(exclude={"position"}) for g in uneven.gels]
    gaps = [b.position - a.position - 1.0 for a, b in zip(wide.gels, wide.gels[1:])]
    assert gaps == pytest.approx([50.0, 100.0, 20.0], rel=1e-12)  # x2 each
    # Q_ij = Q ell/gap: twice the gaps, half of every coupling (the model's rule)
    assert wide.coupling_matrix() == pytest.approx(uneven.coupling_matrix() / 2, rel=1e-12)
    two = load_network("two-senders")
    assert network_at(two, {"gap": network_at(two, {}).gels[1].position - 1.0}
                      ).to_dict() == two.to_dict()
    assert len(network_at(two, {"gap": 50.0}).senders) == 2


def test_the_gap_axis_scales_the_edges_gaps_and_keeps_their_own_couplings():
    from hgchan.network.scene import network_from_dict
    from hgchan.network.sweep import network_at

    net = network_from_dict({"Q": 40.0, "ell": 25.0, "topology": "edges", "gels": [
        {"name": "a", "role": "sender"}, {"name": "b"}, {"name": "c", "role": "receiver"}],
        "edges": [{"a": "a", "b": "b", "gap": 10.0}, {"a": "b", "b": "c", "Q": 3.0},
                  {"a": "a", "b": "c", "gap": 30.0}]})
    out = network_at(net, {"gap": 20.0})
    assert [(e.gap, e.Q) for e in out.edges] == [(20.0, None), (None, 3.0), (60.0, None)]


def test_the_N_axis_refuses_a_row_it_would_have_to_drop_something_from():
    """Before, ``N`` rebuilt any row as one sender, passive gels and one receiver (the
    reviewer's rowrelay and two-senders lost their relay and second sender; this test
    failed then). Now only a plain row grows, keeping its names and spacing."""
    from hgchan.network.sweep import network_at

    cases = [(_row_with_relay(), "roles"), (load_network("two-senders"), "roles"),
             (load_network("chain-3").replace(gels=[
                 {"name": "tx", "role": "sender", "position": 0.0, "kappa": 2.0},
                 {"name": "rx", "role": "receiver", "position": 26.0}]), "kappa"),
             (load_network("chain-3").replace(gels=[
                 {"name": "tx", "role": "sender", "position": 0.0},
                 {"name": "p", "position": 26.0},
                 {"name": "rx", "role": "receiver", "position": 62.0}]), "unequal gaps")]
    for net, why in cases:
        with pytest.raises(InputError, match=why) as info:
            NetworkSweep(net, load_protocol("paper-ternary"), parse_axes(["N=5"]))
        assert info.value.field == "grid.N" and info.value.value == 5
    chain = load_network("chain-3")
    assert network_at(chain, {"N": 3}).to_dict() == chain.to_dict()
    grown = network_at(chain, {"N": 5})
    assert [g.role for g in grown.gels] == ["sender"] + ["passive"] * 3 + ["receiver"]
    assert [g.position for g in grown.gels] == [0.0, 26.0, 52.0, 78.0, 104.0]
    # chain-3's own names kept, and each new gel named by its place in the row (g2 is
    # chain-3's second gel; the new ones had been g2_2 and g3 before)
    assert grown.names == ["tx", "g2", "g3", "g4", "rx"]


def _rows(path, spec):
    return sorted((tuple(sorted((k, v) for k, v in r.items() if k not in ("ser_low",
                   "ser_high"))) for r in sweep_table(path, spec)))


def test_a_process_pool_and_a_dask_cluster_give_the_serial_counts(tmp_path):
    """The executors only compute: each point's messages come from its own seeded stream,
    so two workers and a local Dask cluster store the very counts of the serial run."""
    spec = NetworkSweep(load_network("chain-3"), load_protocol("paper-ternary"),
                        parse_axes(["N=3", "Q=40,0.01"]), symbols=30, batch=30)
    serial = tmp_path / "serial.sqlite"
    run_sweep(spec, serial)
    pool = tmp_path / "pool.sqlite"
    assert run_sweep(spec, pool, workers=2)["computed"] == 2
    assert _rows(pool, spec) == _rows(serial, spec)
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        dask = tmp_path / "dask.sqlite"
        assert run_sweep(spec, dask, scheduler=client)["computed"] == 2
    assert _rows(dask, spec) == _rows(serial, spec)


def test_each_batch_of_a_noisy_point_draws_its_own_noise(monkeypatch):
    """With noise on, every batch runs with its own seed (the scene's one seed would repeat
    the same noise in every batch, and the tally's symbols would not be independent);
    without noise the scene's seed is left alone. The seeds come from the point's stream,
    so a rerun repeats them."""
    import hgchan.network.link as link
    from hgchan.network.sweep import run_point

    seen: list[int] = []
    real = link.send_network_symbols

    def spy(msgs, net, *args, **kwargs):
        seen.append(net.physics.seed)
        return real(msgs, net, *args, **kwargs)

    monkeypatch.setattr(link, "send_network_symbols", spy)
    noisy = load_network("chain-3").replace(measurement_noise=0.01)
    spec = NetworkSweep(noisy, load_protocol("paper-ternary"), parse_axes(["Q=40"]),
                        symbols=30, batch=10)
    records = run_point(spec, {"Q": 40.0})
    assert len(seen) == 3 and len(set(seen)) == 3
    assert all(r["noise_seeds"] == 3 for r in records.values())
    first = list(seen)
    seen.clear()
    run_point(spec, {"Q": 40.0})
    assert seen == first
    seen.clear()
    reseeded = NetworkSweep(noisy.replace(seed=5), load_protocol("paper-ternary"),
                            parse_axes(["Q=40"]), symbols=30, batch=10)
    run_point(reseeded, {"Q": 40.0})
    assert len(set(seen) & set(first)) == 0  # the scene's seed sets the noise too
    seen.clear()
    quiet = NetworkSweep(load_network("chain-3"), load_protocol("paper-ternary"),
                         parse_axes(["Q=40"]), symbols=20, batch=10)
    assert all(r["noise_seeds"] == 0 for r in run_point(quiet, {"Q": 40.0}).values())
    assert seen == [0, 0]


def test_noise_axes_set_the_scene_fields_and_zero_is_allowed():
    from hgchan.network.sweep import network_at

    grid = parse_axes(["measurement_noise=0,0.05", "chemical_noise=0.01"])
    assert grid == {"measurement_noise": (0.0, 0.05), "chemical_noise": (0.01,)}
    net = network_at(load_network("chain-3"), {"measurement_noise": 0.05,
                                               "chemical_noise": 0.01})
    assert net.physics.measurement_noise == 0.05 and net.physics.chemical_noise == 0.01
    with pytest.raises(InputError) as info:
        parse_axes(["chemical_noise=-0.1"])
    assert info.value.field == "grid.chemical_noise"
    with pytest.raises(InputError) as info:
        parse_axes(["Q=0"])  # a coupling stays positive
    assert info.value.field == "grid.Q"


@pytest.mark.parametrize("items, field", [(["Q=1", "Q=2"], "grid"), (["N=100"], "grid.N")])
def test_an_axis_twice_or_a_row_too_long_is_refused_naming_the_axis(items, field):
    # the second Q replaced the first unsaid; N = 100 was refused as "gels" (no axis named)
    with pytest.raises(InputError) as info:
        parse_axes(items)
    assert info.value.field == field


@pytest.mark.parametrize("scene, grid, seed, field", [
    ("chain-3", {"dtau": (1e-4,)}, 0, "grid.dtau"),  # below the protocol's bound: ran
    ("chain-3", {"Q": (40.0,)}, -1, "seed"),          # numpy's ValueError: exit 1
    ("pool-3", {"Q": (1.0, 10.0)}, 0, "grid.Q"),       # its [pool] gives G: Q unused
    ("relay-row", {"Q": (1.0, 2.0)}, 0, "grid.Q"),     # each edge has its own Q: unused
])
def test_a_sweep_that_cannot_mean_what_it_says_is_refused(scene, grid, seed, field):
    with pytest.raises(InputError) as info:
        NetworkSweep(load_network(scene), load_protocol("paper-ternary"), grid, symbols=3,
                     batch=3, seed=seed)
    assert info.value.field == field


def test_a_results_file_with_another_grid_lists_only_this_grids_rows(tmp_path):
    """The run key is the scene, protocol and budget, not the axes: a file holding the
    points of a Q sweep and then a dtau sweep of the same scene made the second table look
    up a 'dtau' its first rows lack (KeyError, exit 1). Each lists its own points."""
    path = tmp_path / "two.sqlite"
    specs = [NetworkSweep(load_network("chain-3"), load_protocol("paper-ternary"), grid,
                          symbols=3, batch=3, at=("rx",))
             for grid in ({"Q": (40.0,)}, {"dtau": (250.0,)})]
    for spec in specs:
        run_sweep(spec, path)
    for spec in specs:
        rows = sweep_table(path, spec)
        assert [(set(r) & set(spec.grid), r["gel"]) for r in rows] == [(set(spec.grid), "rx")]
