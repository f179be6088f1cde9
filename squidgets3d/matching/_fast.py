"""Unchecked versions of ``squidgets3d.polyline`` helpers for the matcher's inner loops.

Same arithmetic (so bit-identical results), without input validation: the matcher's arrays
are already checked, and the checks cost more than the work on these small arrays.
"""

from __future__ import annotations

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
    query = np.minimum(np.maximum(query, 0.0), params[-1])
    # The segment: the last vertex at or below the query, clipped to [0, n - 2] (as the
    # parameters are sorted, the count of the inner ones at or below it).
    index = np.searchsorted(params[1:-1], query, side="right")
    start = params[index]
    seg = params[index + 1] - start
    rel = query - start
    if seg.all():  # all > 0 (sorted)
        frac = rel / seg
    else:
        frac = np.divide(rel, seg, out=np.zeros_like(query), where=seg > 0)
    base = points[index]
    return base + frac[:, None] * (points[index + 1] - base)


def median_rows(x: np.ndarray) -> np.ndarray:
    """``np.median(x, axis=1)`` of a NaN-free ``(r, n)`` array (same values, less overhead)."""
    n = x.shape[1]
    half = n // 2
    if n % 2:
        return np.partition(x, half, axis=1)[:, half]
    part = np.partition(x, [half - 1, half], axis=1)
    return (part[:, half - 1] + part[:, half]) / 2.0
