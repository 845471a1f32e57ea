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
    with pytest.raises(InputError, match="apply to a row"):
        NetworkSweep(load_network("star-1-4"), load_protocol("paper-ternary"),
                     parse_axes(["N=3"]))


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
