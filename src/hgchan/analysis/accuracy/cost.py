"""What a measurement costs and where it ran: peak memory under tracemalloc, the machine."""

from __future__ import annotations

import os
import platform
import time
import tracemalloc
from typing import Any

import numpy as np

__all__ = ["machine_info", "measure_peak"]


def machine_info() -> dict[str, Any]:
    """Where a measurement ran: date, platform, CPU, cores, load, library versions."""
    import numba
    import scipy

    cpu = platform.processor() or ""
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        load = [round(x, 2) for x in os.getloadavg()]
    except OSError:
        load = []
    from hgchan import __version__

    return {"date": time.strftime("%Y-%m-%d %H:%M:%S %z"), "platform": platform.platform(),
            "python": platform.python_version(), "cpu": cpu, "nproc": os.cpu_count(),
            "loadavg": load, "numpy": np.__version__, "scipy": scipy.__version__,
            "numba": numba.__version__, "hgchan": __version__}


def measure_peak(func: Any) -> tuple[Any, float]:
    """``func()`` under tracemalloc: its result and the peak traced memory in MiB."""
    was = tracemalloc.is_tracing()
    if was:
        tracemalloc.reset_peak()
        before = tracemalloc.get_traced_memory()[0]
    else:
        tracemalloc.start()
        before = 0
    try:
        out = func()
        peak = tracemalloc.get_traced_memory()[1] - before
    finally:
        if not was:
            tracemalloc.stop()
    return out, peak / 2**20
