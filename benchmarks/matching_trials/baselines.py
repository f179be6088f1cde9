"""Baseline selectors, each returning curve indices best first.

- nearest: mean distance from the stroke's samples to each curve (closest points);
- protractor: a 3D $1/Protractor-style shape-only recogniser: both resampled to 32 points,
  centred, scaled to unit RMS radius, optimally rotated (Kabsch), both curve directions;
- dtw: open-begin/open-end (subsequence) DTW of the stroke against each curve in place, mean
  point distance along the path (each stroke sample advances 0-6 curve samples), both
  curve directions.
"""

from __future__ import annotations

import numpy as np

from squidgets3d.polyline import (
    close_polyline,
    closest_points_on_polyline,
    drop_duplicate_points,
    resample_by_count,
)


def _poly(curve: np.ndarray, closed: bool) -> np.ndarray:
    return close_polyline(curve) if closed else curve


def nearest(stroke: np.ndarray, curves: list[np.ndarray], closed: list[bool]) -> list[int]:
    samples = resample_by_count(drop_duplicate_points(stroke), 32)
    scores = [
        float(closest_points_on_polyline(_poly(c, f), samples)[2].mean())
        for c, f in zip(curves, closed, strict=True)
    ]
    return list(np.argsort(scores, kind="stable"))


def _normalise(points: np.ndarray) -> np.ndarray:
    centred = points - points.mean(axis=0)
    return centred / max(float(np.sqrt(np.mean(np.sum(centred**2, axis=1)))), 1e-12)


def _aligned_distance(a: np.ndarray, b: np.ndarray) -> float:
    h = a.T @ b
    u, _, vt = np.linalg.svd(h)
    d = np.sign(np.linalg.det(vt.T @ u.T)) or 1.0
    rotation = vt.T @ np.diag([1.0, 1.0, d]) @ u.T
    return float(np.mean(np.linalg.norm(a @ rotation.T - b, axis=1)))


def protractor(stroke: np.ndarray, curves: list[np.ndarray], closed: list[bool]) -> list[int]:
    s = _normalise(resample_by_count(drop_duplicate_points(stroke), 32))
    scores = []
    for curve, is_closed in zip(curves, closed, strict=True):
        c = _normalise(resample_by_count(_poly(curve, is_closed), 32))
        scores.append(min(_aligned_distance(s, c), _aligned_distance(s, c[::-1])))
    return list(np.argsort(scores, kind="stable"))


def _subsequence_dtw(stroke: np.ndarray, curve: np.ndarray, reach: int = 6) -> float:
    """Open-begin, open-end DTW: each stroke sample advances 0..``reach`` curve samples; the
    mean point distance along the best path."""
    cost = np.linalg.norm(stroke[:, None, :] - curve[None, :, :], axis=2)
    acc = cost[0].copy()  # open begin: start anywhere on the curve
    for i in range(1, cost.shape[0]):
        best = acc.copy()
        for step in range(1, reach + 1):
            shifted = np.concatenate([np.full(step, np.inf), acc[:-step]])
            best = np.minimum(best, shifted)
        acc = best + cost[i]
    return float(acc.min() / cost.shape[0])  # open end


def dtw(stroke: np.ndarray, curves: list[np.ndarray], closed: list[bool]) -> list[int]:
    s = resample_by_count(drop_duplicate_points(stroke), 24)
    scores = []
    for curve, is_closed in zip(curves, closed, strict=True):
        poly = _poly(curve, is_closed)
        c = resample_by_count(poly, 48)
        if is_closed:  # unroll twice so a stroke across the start point fits
            c = resample_by_count(np.vstack([poly, poly[1:]]), 96)
        scores.append(min(_subsequence_dtw(s, c), _subsequence_dtw(s, c[::-1])))
    return list(np.argsort(scores, kind="stable"))


BASELINES = {"nearest": nearest, "protractor": protractor, "dtw": dtw}
