"""Receivers: the observed width of gel 1 -> one period estimate per symbol window.

Built-in receiver: ``zero-crossing`` (Schmitt-triggered upward crossings of the running
mean, :mod:`hgchan.receiver.zero_crossing`). Importing this package imports every module in
it, which registers its receivers; a new receiver is one new file, see
:mod:`hgchan.receiver.base`.
"""

from __future__ import annotations


from hgchan.registry import import_submodules
from hgchan.receiver.base import (
    STATUSES,
    Receiver,
    WindowPeriod,
    WindowPeriods,
    as_trace,
    as_windows,
    make_receiver,
    receiver_names,
    registered_receivers,
)
from hgchan.receiver.zero_crossing import (
    ESTIMATORS,
    ZeroCrossingReceiver,
    find_upward_crossings,
    measure_periods,
    running_mean,
    swing,
)

import_submodules(__name__, __path__)  # the built-ins register

__all__ = ["ESTIMATORS", "STATUSES", "Receiver", "WindowPeriod", "WindowPeriods",
           "ZeroCrossingReceiver", "as_trace", "as_windows", "find_upward_crossings",
           "make_receiver", "measure_periods", "receiver_names", "registered_receivers",
           "running_mean", "swing"]
