"""Dense matrices from the full kernels' block storage (for the tests' comparisons)."""

from __future__ import annotations

import numpy as np


def dense_block_tridiagonal(D: np.ndarray, L: np.ndarray, U: np.ndarray,
                            size: int) -> np.ndarray:
    """The ``size`` x ``size`` matrix with the 3x3 blocks ``D[k]`` on the diagonal, ``L[k]``
    left of it and ``U[k]`` right of it (cell k's rows), zero elsewhere."""
    nc = D.shape[0]
    J = np.zeros((size, size))
    for k in range(nc):
        J[3 * k:3 * k + 3, 3 * k:3 * k + 3] = D[k]
        if k > 0:
            J[3 * k:3 * k + 3, 3 * k - 3:3 * k] = L[k]
        if k < nc - 1:
            J[3 * k:3 * k + 3, 3 * k + 3:3 * k + 6] = U[k]
    return J
