import numpy as np
import pytest


@pytest.fixture
def rng():
    return np.random.default_rng(0)


@pytest.fixture(scope="session")
def reference_period():
    """``reference_period(E, scene="paper-send-signal", **changes)``: the steady period of
    gel 1 (median spacing of its deswell switches after the first third of 600 tau) from
    the independent integration of the reduced model
    (:func:`hgchan.analysis.accuracy.hard_cases.reference_switches`: the paper's equations
    written out, scipy LSODA at rtol 1e-10), not from hgchan's kernel. Cached per call."""
    from functools import lru_cache

    from hgchan.analysis.accuracy.hard_cases import reference_switches
    from hgchan.scenes import load_scene

    @lru_cache(maxsize=None)
    def period(E, scene="paper-send-signal", duration=600.0, **changes):
        sc = load_scene(scene).replace(**changes) if changes else load_scene(scene)
        t = np.array([t for t, g, mode in reference_switches(sc, E, duration)
                      if g == 0 and mode == 0])
        return float(np.median(np.diff(t[t > duration / 3])))

    return period
