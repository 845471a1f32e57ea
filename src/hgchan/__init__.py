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

from __future__ import annotations

from typing import Any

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


def __getattr__(name: str) -> Any:
    module = _PUBLIC.get(name)
    if module is None:
        raise AttributeError(f"module 'hgchan' has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
