"""Compiled kernels of the curve-fit solve's linearisation (`_gauss_newton.Linearizer`).

The solve evaluates a handful of curve points at every trial pose; numpy's per-call
overhead on (k, 3) arrays was most of that cost. Readable scalar loops, no fast-math; one
file and constants as arguments (numba's on-disk cache is rebuilt only when this file
changes). Each kernel is tested against the plain numpy evaluation of its definition
(tests/solve/test_solve_kernels.py).
"""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True)
def curve_residuals(
    xpos: np.ndarray,
    xmat: np.ndarray,
    bodies: np.ndarray,
    local: np.ndarray,
    targets: np.ndarray,
    sqrt_w: np.ndarray,
    world: np.ndarray,
    e: np.ndarray,
    distances: np.ndarray,
) -> None:
    """The curve points at the current kinematics and their weighted residuals.

    For point i on body b = bodies[i] with body-frame offset local[i] (3,):
    world[i] = xpos[b] + R_b local[i] (R_b = xmat[b] as 3 x 3, row-major),
    e[3i:3i+3] = sqrt_w[i] (world[i] - targets[i]), distances[i] = |world[i] - targets[i]|."""
    for i in range(bodies.shape[0]):
        b = bodies[i]
        d2 = 0.0
        for r in range(3):
            p = xpos[b, r]
            for c in range(3):
                p += xmat[b, 3 * r + c] * local[i, c]
            world[i, r] = p
            diff = p - targets[i, r]
            d2 += diff * diff
            e[3 * i + r] = sqrt_w[i] * diff
        distances[i] = math.sqrt(d2)
