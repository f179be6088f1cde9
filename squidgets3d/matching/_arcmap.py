"""The arc-length correspondence between a stroke and a curve view, fitted robustly.

When the stroke has no corners the paper aligns it to the curve by ICP, takes the closest
point pair as an anchor and runs an arc-length parameterisation from there, truncated by the
shorter curve. Here the anchor is robust: the arc-length map ``u = k s + delta`` (``k`` near 1)
is fitted to the closest-point parameters of all (aligned) stroke samples.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from squidgets3d.matching._fast import median_rows

# Bounds of the arc-length ratio between matched curve and stroke.
SLOPE_RANGE = (0.6, 1.67)
_SLOPES = np.array([0.65, 0.8, 1.0, 1.25, 1.55])


class ArcMap(NamedTuple):
    """Correspondence ``u = slope * s + offset`` between stroke and view arc length [m]."""

    slope: float
    offset: float


def fit_arc_map(
    s: np.ndarray, u: np.ndarray, length: float, *, open_ends: bool, spacing: float
) -> tuple[float, ArcMap]:
    """Fit the arc-length map to closest-point parameters ``u (n,)`` of stroke samples ``s``.

    Robust to closest points that jump (between the turns of a helix, across a bend): each
    direction and a few slopes get the median offset, the one with the least median absolute
    residual wins (slopes far from 1 pay a little), then the map is refitted on its inliers.

    Returns ``(direction, map)``: direction ``+1`` when the stroke runs along the view,
    ``-1`` against it (then the map is for the reversed view, ``u' = length - u``).
    """
    valid = np.ones(s.shape[0], dtype=bool)
    if open_ends:
        valid = (u > 0.25 * spacing) & (u < length - 0.25 * spacing)
        if np.count_nonzero(valid) < 2:
            valid[:] = True
    sv, uv = s[valid], u[valid]
    signed = np.concatenate([_SLOPES, -_SLOPES])
    residual = uv[None, :] - signed[:, None] * sv[None, :]
    offsets = median_rows(residual)
    spread = median_rows(np.abs(residual - offsets[:, None]))
    cost = (spread + 0.05 * spacing) * (1.0 + 0.25 * np.abs(np.log(np.abs(signed))))
    pick = int(np.argmin(cost))
    direction = 1.0 if signed[pick] > 0 else -1.0
    if direction < 0:
        uv = length - uv
    slope = float(abs(signed[pick]))
    offset = float(length - offsets[pick]) if direction < 0 else float(offsets[pick])
    # Refit on the inliers, softly (weights fall off smoothly, so the fit stays continuous).
    scale = 2.0 * spread[pick] + spacing
    weight = 1.0 / (1.0 + ((uv - (slope * sv + offset)) / scale) ** 4)
    total = float(weight.sum())
    mean_s = float(weight @ sv) / total
    mean_u = float(weight @ uv) / total
    ds = sv - mean_s
    var = float(weight @ (ds * ds))
    if var > 0:
        slope = float(np.clip(weight @ (ds * (uv - mean_u)) / var, *SLOPE_RANGE))
        offset = mean_u - slope * mean_s
    return direction, ArcMap(slope, offset)


def unwrap_closed(u: np.ndarray, period: float) -> np.ndarray:
    """Closed-curve parameters ``u`` [m] unwrapped along the stroke (steps in ``(-P/2, P/2]``)."""
    steps = np.diff(u)
    steps = steps - period * np.round(steps / period)
    return np.concatenate([u[:1], u[0] + np.cumsum(steps)])
