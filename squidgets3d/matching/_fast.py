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
        np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1), out=params[1:])
    return params


def at_arc_length(points: np.ndarray, params: np.ndarray, s: np.ndarray) -> np.ndarray:
    """``polyline.points_at_arc_length(points, s, params=params)`` for checked arrays."""
    query = np.atleast_1d(s)
    if points.shape[0] == 1 or params[-1] <= 0.0:
        return np.repeat(points[:1], query.shape[0], axis=0)
    query = np.minimum(np.maximum(query, 0.0), params[-1])
    below = np.searchsorted(params, query, side="right") - 1
    index = np.minimum(np.maximum(below, 0), points.shape[0] - 2)
    seg = params[index + 1] - params[index]
    frac = np.divide(query - params[index], seg, out=np.zeros_like(query), where=seg > 0)
    return points[index] + frac[:, None] * (points[index + 1] - points[index])


def median_rows(x: np.ndarray) -> np.ndarray:
    """``np.median(x, axis=1)`` of a NaN-free ``(r, n)`` array (same values, less overhead)."""
    n = x.shape[1]
    half = n // 2
    if n % 2:
        return np.partition(x, half, axis=1)[:, half]
    part = np.partition(x, [half - 1, half], axis=1)
    return (part[:, half - 1] + part[:, half]) / 2.0
