"""hgchan: a chemical communication channel between responsive BZ hydrogels, two or many.

From Python (:mod:`hgchan.api`)::

    import hgchan

    tx = hgchan.send("PRR")                 # text -> channel -> text: a Transmission
    tx.ok, tx.decoded_text, tx.symbol_errors
    table = hgchan.sweep({"Q": [1, 10, 40], "dtau": [60, 120]})   # a pandas DataFrame
    net = hgchan.send_network("PRR", "chain-3")                   # N gels

The pipeline, one module or subpackage per stage::

    text --encoding--> symbols --transmitter--> StrainSchedule --channel--> ChannelTrace
    text <--encoding-- symbols <--decoder-- WindowPeriods <--receiver--------'

Heavy modules (numba kernels, py-pde, matplotlib, pandas) are imported lazily by the
stages that need them, so ``import hgchan`` and ``hgchan --help`` stay fast: the names
below are loaded on first use.
"""

import sys as _sys  # no ``from __future__`` here: it imports a module, before the line below

# The hgchan command notes its stop signals from this line on (hgchan._early): set here,
# before any import (the C module _signal imports nothing), and undone at once by
# _early.adopt when the process is not the command after all.
if any(a.replace("\\", "/").rsplit("/", 1)[-1] in ("hgchan", "-mhgchan")
       for a in getattr(_sys, "orig_argv", ())[1:]):
    try:
        import _signal as _sig

        _noted: list[int] = []
        _before = {s: _sig.getsignal(s) for s in (
            getattr(_sig, n) for n in ("SIGINT", "SIGTERM", "SIGHUP", "SIGQUIT")
            if hasattr(_sig, n))}
        for _s, _h in _before.items():
            if _h != _sig.SIG_IGN:
                _sig.signal(_s, lambda signum, frame: _noted.append(signum))
    except (ImportError, ValueError, OSError):  # another interpreter; not the main thread
        pass
    else:
        from hgchan import _early

        _early.adopt(_before, _noted)

__version__ = "0.1.0"

#: the public names and the module each comes from (loaded on first use, PEP 562)
_PUBLIC = {
    "send": "hgchan.api", "sweep": "hgchan.api", "send_network": "hgchan.api",
    "load_scene": "hgchan.api", "load_protocol": "hgchan.api", "load_network": "hgchan.api",
    "paper": "hgchan.api",
    "Scene": "hgchan.scenes", "Protocol": "hgchan.protocols",
    "NetworkScene": "hgchan.network.scene", "Transmission": "hgchan.link",
    "InputError": "hgchan.errors", "NumericalError": "hgchan.errors",
}

__all__ = ["__version__", *_PUBLIC]


def __getattr__(name: str) -> object:
    module = _PUBLIC.get(name)
    if module is None:
        raise AttributeError(f"module 'hgchan' has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
