"""Compile the kernels the test suite uses once, before the tests start (first run only).

Without it a cold run compiles each kernel in every process that first needs it: both
pytest-xdist workers, and the processes that sweep, fault and example tests start, all at
once on two cores. In a plain-install CI run the two compile-heavy sweep tests of
``tests/analysis/sweep/test_chunks.py`` took 250 s each that way, their worker processes
compiling the batch kernel beside the test workers (docs/testing.md, "The default run on
both cores"). Here each kernel family is compiled once, by a tiny run of the public API,
into the numba cache that every later process loads.

``python tests/helpers/_warm.py FAMILY ...`` warms the families named (:data:`FAMILIES`);
``tests/conftest.py`` runs it before a session, split over the usable cores, for the
families whose kernels have no cache entry yet (:func:`cold`). A failure here only costs
the time it would have saved: the tests compile as before, and report real errors
themselves.
"""

from __future__ import annotations

import sys

#: family -> (the kernel module, the dispatchers that show the family is cached)
ENTRIES = {
    "batch": ("hgchan.fastlink._batch", ("run_messages",)),
    "reduced": ("hgchan.channel._reduced_kernel", ("advance", "advance_noisy")),
    "network": ("hgchan.channel._network_kernel", ("advance", "advance_noisy")),
    "full": ("hgchan.channel._full_kernel", ("advance", "advance_noisy")),
    "row": ("hgchan.channel._full_row_kernel", ("advance", "advance_noisy")),
}
#: in the order of their cold compile, the longest first: CPU seconds of one
#: ``python tests/helpers/_warm.py FAMILY`` on an empty ``NUMBA_CACHE_DIR`` (2026-12-24,
#: 2 cores at load 7.5): full 71, row 42, batch 42, reduced 35, network 20
FAMILIES = ("full", "row", "batch", "reduced", "network")


def cold() -> list[str]:
    """The families with a kernel that has neither machine code nor a disk cache entry
    (:func:`hgchan.channel._ahead.has_cached_code`, which imports numba and compiles
    nothing)."""
    import importlib

    from hgchan.channel._ahead import has_cached_code

    found = []
    for family in FAMILIES:
        module, names = ENTRIES[family]
        try:
            mod = importlib.import_module(module)
            if not all(has_cached_code(getattr(mod, n)) for n in names):
                found.append(family)
        except Exception:  # a broken tree: the tests will say what is wrong
            pass
    return found


def warm(family: str) -> None:
    """One tiny run per kernel of ``family``, quiet and noisy."""
    import hgchan
    from hgchan.transmitter import StrainSchedule

    if family == "reduced":
        hgchan.send("P", dtau=60)
        hgchan.send("P", dtau=60, chemical_noise=1e-3)
    elif family == "batch":
        hgchan.sweep({"dtau": [250]}, max_symbols=6, batch=3, target_errors=1)
    elif family == "network":
        hgchan.send_network("P", "chain-3")
        hgchan.send_network("P", "chain-3", chemical_noise=1e-3)
    elif family in ("full", "row"):
        from hgchan.channel import channel_for

        load = hgchan.load_scene if family == "full" else hgchan.load_network
        name = "short-gap-full" if family == "full" else "chain-3-full"
        for noise in (0.0, 1e-3):
            channel = channel_for(load(name, chemical_noise=noise))
            channel.transmit(StrainSchedule.constant(0.0, 20.0))
    else:
        raise ValueError(f"unknown kernel family {family!r}; known: {', '.join(FAMILIES)}")


def main(argv: list[str]) -> int:
    """Warm each family of ``argv``; ``--parent PID`` first: exit when that process dies
    (:func:`hgchan.processes.exit_with_parent`). 1 if one failed (its reason on stderr)."""
    if argv[:1] == ["--parent"]:
        from hgchan.processes import exit_with_parent

        exit_with_parent(int(argv[1]))
        argv = argv[2:]
    failed = 0
    for family in argv:
        try:
            warm(family)
        except Exception as exc:  # noqa: BLE001 (only a cache: report and go on)
            print(f"warming {family}: {type(exc).__name__}: {exc}", file=sys.stderr)
            failed += 1
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
