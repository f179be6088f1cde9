"""Compiled kernel of ``_validate.check_inputs``: one pass over all curves' vertices (numpy's
whole-array passes over the stacked vertices cost more than the work).

Kept to this file, one function (each compiled one costs time at the first call): numba's
on-disk cache is rebuilt only when this file changes. No fast-math.
"""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True)
def curve_summaries(
    stacked: np.ndarray, starts: np.ndarray
) -> tuple[int, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Of the curves ``k``, the rows ``starts[k]:starts[k + 1]`` of ``stacked (N, 3)``:
    ``(bad, lengths, longest, closing, low, high)``, ``bad`` the first curve with a NaN or
    infinite coordinate (-1 if none), ``lengths (C,)`` their lengths, ``longest (C,)`` their
    longest segment, ``closing (C,)`` the distance from their last vertex to their first and
    ``low``, ``high`` ``(C, 3)`` the corners of their bounding boxes."""
    count, total = starts.shape[0], stacked.shape[0]
    bad = -1
    lengths, longest, closing = np.zeros(count), np.zeros(count), np.zeros(count)
    low, high = np.empty((count, 3)), np.empty((count, 3))
    for k in range(count):
        start = starts[k]
        end = starts[k + 1] if k + 1 < count else total
        # 0 unless a coordinate is NaN or infinite (or a step overflows): no branch per vertex.
        check = stacked[start, 0] * 0.0 + stacked[start, 1] * 0.0 + stacked[start, 2] * 0.0
        length, most = 0.0, 0.0
        lx, ly, lz = stacked[start, 0], stacked[start, 1], stacked[start, 2]
        hx, hy, hz = lx, ly, lz
        for i in range(start + 1, end):
            x, y, z = stacked[i, 0], stacked[i, 1], stacked[i, 2]
            dx, dy, dz = x - stacked[i - 1, 0], y - stacked[i - 1, 1], z - stacked[i - 1, 2]
            step = np.sqrt(dx * dx + dy * dy + dz * dz)
            check += step * 0.0
            length += step
            most = max(most, step)
            # Selects rather than min/max (NaN-aware, they do not vectorise); the box of a
            # curve with NaN is never used.
            lx, ly, lz = x if x < lx else lx, y if y < ly else ly, z if z < lz else lz
            hx, hy, hz = x if x > hx else hx, y if y > hy else hy, z if z > hz else hz
        if bad < 0 and check != 0.0:  # NaN or infinite, or a finite step overflowed?
            for i in range(start, end):
                for c in range(3):
                    if not math.isfinite(stacked[i, c]):
                        bad = k
        lengths[k], longest[k] = length, most
        last = end - 1
        dx = stacked[last, 0] - stacked[start, 0]
        dy = stacked[last, 1] - stacked[start, 1]
        dz = stacked[last, 2] - stacked[start, 2]
        closing[k] = np.sqrt(dx * dx + dy * dy + dz * dz)
        low[k, 0], low[k, 1], low[k, 2] = lx, ly, lz
        high[k, 0], high[k, 1], high[k, 2] = hx, hy, hz
    return bad, lengths, longest, closing, low, high
