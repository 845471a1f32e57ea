"""What a measurement costs and where it ran (hgchan.analysis.accuracy.cost): the peak
memory of a call under tracemalloc, against an allocation of known size."""

import os
import tracemalloc

import numpy as np

from hgchan.analysis.accuracy.cost import machine_info, measure_peak


def test_the_peak_of_a_known_allocation():
    """An array of 4 Mi float64 is 32 MiB: the peak holds it (plus a little), and the
    call's result comes back."""
    out, peak = measure_peak(lambda: float(np.ones(4 * 2**20).sum()))
    assert out == 4 * 2**20
    assert 32.0 <= peak < 40.0


def test_an_outer_trace_is_left_running_and_counted_from_its_level():
    tracemalloc.start()
    try:
        keep = np.ones(2**20)                              # 8 MiB held outside the call
        _, peak = measure_peak(lambda: np.zeros(2**20).sum() + 1)
        assert tracemalloc.is_tracing()
        assert 8.0 <= peak < 12.0                          # not the 16 MiB in all
        del keep
    finally:
        tracemalloc.stop()
    _, small = measure_peak(lambda: 1 + 1)
    assert small < 0.1 and not tracemalloc.is_tracing()


def test_machine_info_says_where():
    info = machine_info()
    assert info["nproc"] == os.cpu_count() and info["numpy"] == np.__version__
    assert set(info) >= {"date", "platform", "python", "cpu", "loadavg", "scipy", "numba",
                         "hgchan"}
    assert len(info["loadavg"]) in (0, 3) and all(x >= 0 for x in info["loadavg"])
