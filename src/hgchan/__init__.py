"""hgchan: a chemical communication channel between two responsive BZ hydrogels.

The pipeline, one module or subpackage per stage::

    text --encoding--> symbols --transmitter--> StrainSchedule --channel--> ChannelTrace
    text <--encoding-- symbols <--decoder-- WindowPeriods <--receiver--------'

Heavy modules (numba kernels, py-pde, matplotlib) are imported lazily by the stages that
need them, so ``import hgchan`` and ``hgchan --help`` stay fast.
"""

from __future__ import annotations

__version__ = "0.1.0"

__all__ = ["__version__"]
