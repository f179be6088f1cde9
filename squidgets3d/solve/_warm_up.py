"""Compile the solve's numba kernels before the first edit needs them.

The kernels (`constraints/_kernels.py`, `squidgets3d/solve/_kernels.py`) compile on their
first call: a few seconds with an empty cache, well under a second when numba's on-disk
cache is warm. A live session calls :func:`warm_up` before its frame loop (next to the
matcher's), so the first edit does not wait for the compiler.
"""

from __future__ import annotations

import time

import numpy as np

import constraints
from squidgets3d.solve._kernels import curve_residuals


def warm_up() -> float:
    """Call every kernel once on tiny arrays of the types the solve passes; returns the
    seconds it took."""
    start = time.perf_counter()
    constraints.warm_up()
    xpos, xmat = np.zeros((2, 3)), np.tile(np.eye(3).reshape(1, 9), (2, 1))
    ids = np.array([1], dtype=np.int64)
    curve_residuals(
        xpos, xmat, ids, np.zeros((1, 3)), np.zeros((1, 3)), np.ones(1),
        np.empty((1, 3)), np.empty(3), np.empty(1),
    )  # fmt: skip
    return time.perf_counter() - start
