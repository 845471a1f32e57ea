"""Seeds of a sweep: every cell (and every chunk of a cell) its own random generator.

Reproducibility: a cell's random numbers come from
``numpy.random.default_rng(SeedSequence([seed, *sha256(cell_key)[:16]]))``, so a cell's
result depends only on the base seed, the run settings and its own grid values — not on the
order cells run in, on the number of workers or on the executor (local processes or Dask).
From that generator each message draws its symbols, then its measurement-noise seeds
(:mod:`~hgchan.analysis.sweep.cells`). Chunk ``i`` of a cell split into chunks draws from
the ``i``-th child of the cell's seed sequence (:func:`chunk_rng`).
"""

from __future__ import annotations

import hashlib
import struct
from typing import Any

import numpy as np

from hgchan.errors import InputError

__all__ = ["SEED_LIMIT", "cell_rng", "check_seed", "chunk_rng"]


#: seeds lie in [0, SEED_LIMIT): they must fit a signed 64-bit integer (numba's int64)
SEED_LIMIT = 2**63


def check_seed(seed: Any, field: str = "seed") -> int:
    """``seed`` as an int if it is an integer in [0, 2**63), else an :class:`InputError`.

    >>> check_seed(7)
    7
    >>> check_seed(-1)
    Traceback (most recent call last):
    ...
    hgchan.errors.InputError: seed: must be an integer in [0, 2**63) (got -1)
    """
    try:
        ok = (not isinstance(seed, (bool, str)) and int(seed) == seed
              and 0 <= int(seed) < SEED_LIMIT)
    except (TypeError, ValueError, OverflowError):
        ok = False
    if not ok:
        raise InputError(field, seed, "must be an integer in [0, 2**63)")
    return int(seed)


def cell_rng(seed: int, cell_key: str) -> np.random.Generator:
    """The random generator of one cell: from the base seed and the cell key only.

    Raises:
        InputError: ``seed`` is not an integer in [0, 2**63).
    """
    return np.random.default_rng(_cell_seed(seed, cell_key))


def _cell_seed(seed: int, cell_key: str, spawn_key: tuple[int, ...] = ()) -> Any:
    seed = check_seed(seed)
    words = struct.unpack("<4I", hashlib.sha256(cell_key.encode()).digest()[:16])
    return np.random.SeedSequence([int(seed), *words], spawn_key=spawn_key)


def chunk_rng(seed: int, cell_key: str, chunk: int) -> np.random.Generator:
    """The random generator of chunk ``chunk`` of a cell split into chunks: the
    ``chunk``-th child of the cell's seed sequence (``SeedSequence.spawn``), so a chunk's
    messages depend only on the base seed, the cell key and the chunk index, not on the
    worker that computes it or on the other chunks.

    >>> cell = np.random.SeedSequence([0, 1, 2, 3, 4])
    >>> child = cell.spawn(3)[2]
    >>> child.spawn_key
    (2,)
    """
    return np.random.default_rng(_cell_seed(seed, cell_key, (int(chunk),)))
