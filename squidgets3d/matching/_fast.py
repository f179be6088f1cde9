"""Unchecked versions of ``squidgets3d.polyline`` helpers for the matcher's inner loops.

Same arithmetic (so bit-identical results), without input validation: the matcher's arrays
are already checked, and the checks cost more than the work on these small arrays.
``at_arc_length`` is compiled (numba), its loop the same arithmetic element by element.
"""

from __future__ import annotations

import numba
import numpy as np


def arc_params(points: np.ndarray) -> np.ndarray:
    """``polyline.arc_length_params`` of a checked ``(n, d)`` float array."""
    params = np.zeros(points.shape[0])
    if points.shape[0] > 1:
        steps = points[1:] - points[:-1]  # ``np.diff``
        np.cumsum(np.sqrt(np.add.reduce(steps * steps, axis=1)), out=params[1:])  # ``norm``
    return params


def at_arc_length(points: np.ndarray, params: np.ndarray, s: np.ndarray) -> np.ndarray:
    """``polyline.points_at_arc_length(points, s, params=params)`` for checked arrays
    (``params`` non-decreasing)."""
    query = np.atleast_1d(s)
    if points.shape[0] == 1 or params[-1] <= 0.0:
        return np.repeat(points[:1], query.shape[0], axis=0)
    # One layout and dtype for every call (each new one would be compiled anew).
    return _at_arc_length(
        np.ascontiguousarray(points, dtype=np.float64),
        np.ascontiguousarray(params, dtype=np.float64),
        np.ascontiguousarray(query, dtype=np.float64),
    )


@numba.njit(cache=True)
def _at_arc_length(points: np.ndarray, params: np.ndarray, query: np.ndarray) -> np.ndarray:
    """Compiled (numpy's per-call overhead was most of the cost on these sizes); the same
    arithmetic element by element, no fast-math."""
    n, d = points.shape
    out = np.empty((query.shape[0], d))
    for i in range(query.shape[0]):
        q = min(max(query[i], 0.0), params[n - 1])
        # The segment: the last vertex at or below the query, clipped to [0, n - 2] (as the
        # parameters are sorted, the count of the inner ones at or below it).
        index = np.searchsorted(params[1 : n - 1], q, side="right")
        start = params[index]
        seg = params[index + 1] - start
        frac = (q - start) / seg if seg > 0.0 else 0.0
        for c in range(d):
            out[i, c] = points[index, c] + frac * (points[index + 1, c] - points[index, c])
    return out
