"""Compiled kernel of ``_prepare``: the convolution smoothing the resampled stroke (numpy's
per-call overhead on these short polylines was the cost).

Kept to this file: numba's on-disk cache is rebuilt only when this file changes. No fast-math.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def convolve_reflected(points: np.ndarray, kernel: np.ndarray) -> np.ndarray:
    """``points (n, 3)`` convolved with the symmetric ``kernel (2 r + 1,)`` (``r < n``), the
    ends padded by point reflection (``2 p_0 - p_k``); each sum in the kernel's order."""
    n, radius = points.shape[0], (kernel.shape[0] - 1) // 2
    out = np.zeros((n, 3))
    for i in range(n):
        for j in range(2 * radius + 1):
            at = i + j - radius
            for c in range(3):
                if at < 0:
                    value = 2.0 * points[0, c] - points[-at, c]
                elif at >= n:
                    value = 2.0 * points[n - 1, c] - points[2 * (n - 1) - at, c]
                else:
                    value = points[at, c]
                out[i, c] += kernel[j] * value
    return out
