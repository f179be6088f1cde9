"""Compiled kernels of ``_corners``: the turning angles' parts and their sharp peaks
(numpy's per-call overhead on these short polylines was the cost).

Kept to this file, few functions (each compiled one costs time at the first call), constants
as arguments: numba's on-disk cache is rebuilt only when this file changes. No fast-math.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def turn_parts(points: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """``(sine, cosine)`` ``(n,)`` of the turn at each sample of ``points (n, 3)`` between
    the chords to ``k`` samples back and ahead, times both chords' lengths (0 within ``k`` of
    an end): the turning angle is their ``arctan2``, taken by numpy (numba's differs in the
    last bit, which decides thresholds)."""
    n = points.shape[0]
    sine, cosine = np.zeros(n), np.zeros(n)
    for i in range(k, n - k):
        b0, b1, b2 = (points[i, 0] - points[i - k, 0], points[i, 1] - points[i - k, 1],
                      points[i, 2] - points[i - k, 2])  # fmt: skip
        a0, a1, a2 = (points[i + k, 0] - points[i, 0], points[i + k, 1] - points[i, 1],
                      points[i + k, 2] - points[i, 2])  # fmt: skip
        c0, c1, c2 = b1 * a2 - b2 * a1, b2 * a0 - b0 * a2, b0 * a1 - b1 * a0
        sine[i] = np.sqrt(c0 * c0 + c1 * c1 + c2 * c2)
        cosine[i] = (b0 * a0 + b2 * a2) + b1 * a1  # numpy's einsum order: bit for bit the same
    return sine, cosine


@numba.njit(cache=True)
def sharp_peaks(
    full: np.ndarray, half: np.ndarray, k: int, min_angle: float, sharpness: float
) -> np.ndarray:
    """The samples where the turn ``full (n,)`` (at scale ``k``) is at least ``min_angle``,
    the largest within ``k`` samples (-1 beyond the ends) and sharp: the turn ``half`` (at
    scale ``k // 2``), its largest within ``k // 2`` samples (0 beyond the ends), is at least
    ``sharpness`` times it."""
    n, h = full.shape[0], k // 2
    found = np.empty(n, dtype=np.int64)
    count = 0
    for i in range(n):
        if full[i] < min_angle:
            continue
        # The window maxima, with -1 (the turn) or 0 (the half-scale turn) beyond the ends.
        peak = -1.0 if i < k or i + k >= n else -np.inf
        for j in range(max(i - k, 0), min(i + k + 1, n)):
            peak = max(peak, full[j])
        sharp = 0.0 if i < h or i + h >= n else -np.inf
        for j in range(max(i - h, 0), min(i + h + 1, n)):
            sharp = max(sharp, half[j])
        if full[i] >= peak and sharp >= sharpness * full[i]:
            found[count] = i
            count += 1
    return found[:count]
