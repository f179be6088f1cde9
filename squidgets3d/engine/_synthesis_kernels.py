"""Compiled kernel of `_synthesis.synthesis_score`: mean closest-point distances between a
stroke and a solved curve, scored for every trial edit of a one-stroke search.

`polyline.closest_points_on_polyline` builds (k, n, 3) arrays for a (k,) x (n,) problem
and also returns closest points and parameters the score does not use; this is the same
arithmetic (clamped projection onto each segment, the nearest one kept) as a plain loop.
Readable scalar loops, no fast-math, tested against that function
(tests/engine/test_synthesis_kernels.py).
"""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True)
def mean_distance_to_polyline(vertices: np.ndarray, queries: np.ndarray) -> float:
    """Mean over `queries` (k, 3) of the distance to the open polyline `vertices` (n, 3)
    [m] (n >= 1)."""
    n = vertices.shape[0]
    total = 0.0
    for i in range(queries.shape[0]):
        best = math.inf
        if n == 1:
            best = 0.0
            for c in range(3):
                best += (queries[i, c] - vertices[0, c]) ** 2
        for j in range(n - 1):
            ab0 = vertices[j + 1, 0] - vertices[j, 0]
            ab1 = vertices[j + 1, 1] - vertices[j, 1]
            ab2 = vertices[j + 1, 2] - vertices[j, 2]
            r0 = queries[i, 0] - vertices[j, 0]
            r1 = queries[i, 1] - vertices[j, 1]
            r2 = queries[i, 2] - vertices[j, 2]
            len2 = ab0 * ab0 + ab1 * ab1 + ab2 * ab2
            t = 0.0
            if len2 > 0.0:
                t = min(max((r0 * ab0 + r1 * ab1 + r2 * ab2) / len2, 0.0), 1.0)
            d0, d1, d2 = r0 - t * ab0, r1 - t * ab1, r2 - t * ab2
            dist2 = d0 * d0 + d1 * d1 + d2 * d2
            if dist2 < best:
                best = dist2
        total += math.sqrt(best)
    mean: float = total / queries.shape[0]
    return mean
