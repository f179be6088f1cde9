"""Polyline utilities: arc length, resampling, points at arc length, closest points.

A polyline is an ``(n, 3)`` array of points [m] joined by straight segments. A *closed*
polyline also has the segment from its last point back to its first; its arc-length
parameters then run over ``[0, length)`` and wrap. Everything here is vectorised numpy and
works for any dimension ``d`` (``(n, d)`` points), although the project uses ``d = 3``.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from squidgets3d.errors import InputError

__all__ = [
    "arc_length_params",
    "close_polyline",
    "closest_points_on_polyline",
    "drop_duplicate_points",
    "points_at_arc_length",
    "polyline_length",
    "resample_by_count",
    "resample_to_spacing",
]


def _as_points(points: npt.ArrayLike, name: str = "points") -> np.ndarray:
    array = np.asarray(points, dtype=float)
    if array.ndim != 2 or array.shape[0] < 1:
        raise InputError(f"{name}: expected an (n, d) array with n >= 1, got shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise InputError(f"{name}: contains NaN or infinite values")
    return array


def close_polyline(points: npt.ArrayLike) -> np.ndarray:
    """The closed polyline as an open one: ``(n + 1, d)`` points, the first repeated last."""
    array = _as_points(points)
    return np.concatenate([array, array[:1]], axis=0)


def drop_duplicate_points(points: npt.ArrayLike, tolerance: float = 0.0) -> np.ndarray:
    """Drop each sample that lies within ``tolerance`` [m] of the sample just before it.

    The first point is always kept; with the default ``0.0`` only exact repeats go (the
    tracker repeating a sample). Returns ``(k, d)``, ``1 <= k <= n``.
    """
    array = _as_points(points)
    if array.shape[0] == 1:
        return array.copy()
    step = np.linalg.norm(np.diff(array, axis=0), axis=1)
    keep = np.concatenate([[True], step > tolerance])
    kept: np.ndarray = array[keep]
    return kept


def arc_length_params(points: npt.ArrayLike) -> np.ndarray:
    """Cumulative arc length at each point: ``(n,)`` [m], starting at 0, non-decreasing."""
    array = _as_points(points)
    params = np.zeros(array.shape[0])
    if array.shape[0] > 1:
        np.cumsum(np.linalg.norm(np.diff(array, axis=0), axis=1), out=params[1:])
    return params


def polyline_length(points: npt.ArrayLike) -> float:
    """Total arc length [m] of the open polyline through ``points``."""
    return float(arc_length_params(points)[-1])


def points_at_arc_length(
    points: npt.ArrayLike,
    s: npt.ArrayLike,
    *,
    params: npt.ArrayLike | None = None,
) -> np.ndarray:
    """Points at arc-length parameters ``s`` [m] along the open polyline: ``(k, d)``.

    ``s`` is clamped to ``[0, length]``. ``params`` may pass precomputed
    :func:`arc_length_params` of ``points``.
    """
    array = _as_points(points)
    p = arc_length_params(array) if params is None else np.asarray(params, dtype=float)
    query = np.atleast_1d(np.asarray(s, dtype=float))
    if array.shape[0] == 1 or p[-1] <= 0.0:
        return np.repeat(array[:1], query.shape[0], axis=0)
    query = np.minimum(np.maximum(query, 0.0), p[-1])
    below = np.searchsorted(p, query, side="right") - 1
    index = np.minimum(np.maximum(below, 0), array.shape[0] - 2)
    seg = p[index + 1] - p[index]
    frac = np.divide(query - p[index], seg, out=np.zeros_like(query), where=seg > 0)
    interpolated: np.ndarray = array[index] + frac[:, None] * (array[index + 1] - array[index])
    return interpolated


def resample_by_count(points: npt.ArrayLike, count: int) -> np.ndarray:
    """``count`` points evenly spaced by arc length from the first to the last: ``(count, d)``."""
    if count < 1:
        raise InputError(f"count: expected >= 1, got {count}")
    array = _as_points(points)
    p = arc_length_params(array)
    if count == 1:
        return array[:1].copy()
    return points_at_arc_length(array, np.linspace(0.0, p[-1], count), params=p)


def resample_to_spacing(points: npt.ArrayLike, spacing: float) -> np.ndarray:
    """Resample so consecutive points are at most ``spacing`` [m] apart (evenly, by arc length).

    Keeps both end points; returns ``(k, d)`` with ``k = ceil(length / spacing) + 1``.
    """
    if not np.isfinite(spacing) or spacing <= 0.0:
        raise InputError(f"spacing: expected a positive length [m], got {spacing}")
    array = _as_points(points)
    p = arc_length_params(array)
    count = int(np.ceil(p[-1] / spacing - 1e-9)) + 1
    return points_at_arc_length(array, np.linspace(0.0, p[-1], max(count, 2)), params=p)


def closest_points_on_polyline(
    points: npt.ArrayLike,
    queries: npt.ArrayLike,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Closest point on the open polyline to each query point.

    Args:
        points: ``(n, d)`` polyline vertices [m].
        queries: ``(k, d)`` query points [m] (or one ``(d,)`` point).

    Returns:
        ``(closest, params, distances)``: closest points ``(k, d)`` [m], their arc-length
        parameters ``(k,)`` [m] and the distances ``(k,)`` [m]. Ties go to the earliest segment.
    """
    array = _as_points(points)
    q = np.atleast_2d(np.asarray(queries, dtype=float))
    if q.shape[1] != array.shape[1]:
        raise InputError(
            f"queries: expected dimension {array.shape[1]} like the polyline, got {q.shape}"
        )
    p = arc_length_params(array)
    if array.shape[0] == 1:
        d = np.linalg.norm(q - array[0], axis=1)
        return np.repeat(array[:1], q.shape[0], axis=0), np.zeros(q.shape[0]), d
    a = array[:-1]
    ab = array[1:] - a
    len2 = np.einsum("ij,ij->i", ab, ab)
    rel = q[:, None, :] - a[None, :, :]
    t = np.divide(
        np.einsum("kij,ij->ki", rel, ab),
        len2,
        out=np.zeros((q.shape[0], a.shape[0])),
        where=len2 > 0,
    )
    np.maximum(t, 0.0, out=t)
    np.minimum(t, 1.0, out=t)
    diff = rel - t[:, :, None] * ab[None, :, :]
    dist2 = np.einsum("kij,kij->ki", diff, diff)
    best = np.argmin(dist2, axis=1)
    rows = np.arange(q.shape[0])
    tb = t[rows, best]
    closest = a[best] + tb[:, None] * ab[best]
    params = p[best] + tb * np.sqrt(len2[best])
    return closest, params, np.sqrt(dist2[rows, best])
