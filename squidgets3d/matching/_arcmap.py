"""The arc-length correspondence between a stroke and a curve view, fitted robustly.

When the stroke has no corners the paper aligns it to the curve by ICP, takes the closest
point pair as an anchor and runs an arc-length parameterisation from there, truncated by the
shorter curve. Here the anchor is robust: the arc-length map ``u = k s + delta`` (``k`` near 1)
is fitted to the closest-point parameters of all (aligned) stroke samples.
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np

# Bounds of the arc-length ratio between matched curve and stroke.
SLOPE_RANGE = (0.6, 1.67)
_SLOPES = np.array([0.65, 0.8, 1.0, 1.25, 1.55])
# Both directions; slopes far from 1 pay a little (as a factor of the spread).
_SIGNED = np.concatenate([_SLOPES, -_SLOPES])
_SLOPE_PENALTY = 1.0 + 0.25 * np.abs(np.log(np.abs(_SIGNED)))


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
    direction, slope, offset = _fit(
        np.ascontiguousarray(s, dtype=np.float64),
        np.ascontiguousarray(u, dtype=np.float64),
        length,
        open_ends,
        spacing,
        _SIGNED,
        _SLOPE_PENALTY,
        *SLOPE_RANGE,
    )
    return direction, ArcMap(slope, offset)


@numba.njit(cache=True)
def _median(x: np.ndarray, count: int) -> float:
    """``np.median`` of the first ``count > 0`` of ``x`` (NaN-free; sorted in place by
    insertion, the arrays are short: ``np.sort`` would add much to the compile time)."""
    for i in range(1, count):
        value, j = x[i], i
        while j > 0 and x[j - 1] > value:
            x[j] = x[j - 1]
            j -= 1
        x[j] = value
    half = count // 2
    if count % 2:
        return float(x[half])
    return float((x[half - 1] + x[half]) / 2.0)


@numba.njit(cache=True)
def _fit(
    s: np.ndarray,
    u: np.ndarray,
    length: float,
    open_ends: bool,
    spacing: float,
    signed: np.ndarray,
    penalty: np.ndarray,
    slope_lo: float,
    slope_hi: float,
) -> tuple[float, float, float]:
    """:func:`fit_arc_map` (compiled: numpy's per-call overhead was the cost), returning
    ``(direction, slope, offset)``; ``signed`` the slopes tried (both directions) and
    ``penalty`` their cost factors."""
    # The samples whose closest points are not at an open view's ends (all if under two).
    n = s.shape[0]
    inner = 0
    for i in range(n):
        if open_ends and u[i] > 0.25 * spacing and u[i] < length - 0.25 * spacing:
            inner += 1
    sv, uv = np.empty(n), np.empty(n)
    count = 0
    for i in range(n):
        if inner < 2 or (u[i] > 0.25 * spacing and u[i] < length - 0.25 * spacing):
            sv[count], uv[count] = s[i], u[i]
            count += 1
    residual, work = np.empty(count), np.empty(count)
    pick, best, pick_offset, pick_spread = 0, np.inf, 0.0, 0.0
    for r in range(signed.shape[0]):
        for i in range(count):
            residual[i] = uv[i] - signed[r] * sv[i]
            work[i] = residual[i]
        offset = _median(work, count)
        for i in range(count):
            work[i] = abs(residual[i] - offset)
        spread = _median(work, count)
        cost = (spread + 0.05 * spacing) * penalty[r]
        if cost < best:  # the first of equal costs, as ``argmin``
            pick, best, pick_offset, pick_spread = r, cost, offset, spread
    direction = 1.0 if signed[pick] > 0 else -1.0
    if direction < 0:
        for i in range(count):
            uv[i] = length - uv[i]
    slope = abs(signed[pick])
    offset = length - pick_offset if direction < 0 else pick_offset
    # Refit on the inliers, softly (weights fall off smoothly, so the fit stays continuous).
    scale = 2.0 * pick_spread + spacing
    weight = np.empty(count)
    total, sum_s, sum_u = 0.0, 0.0, 0.0
    for i in range(count):
        weight[i] = 1.0 / (1.0 + ((uv[i] - (slope * sv[i] + offset)) / scale) ** 4.0)
        total += weight[i]
        sum_s += weight[i] * sv[i]
        sum_u += weight[i] * uv[i]
    mean_s, mean_u = sum_s / total, sum_u / total
    var, cov = 0.0, 0.0
    for i in range(count):
        ds = sv[i] - mean_s
        var += weight[i] * (ds * ds)
        cov += weight[i] * (ds * (uv[i] - mean_u))
    if var > 0:
        slope = min(max(cov / var, slope_lo), slope_hi)
        offset = mean_u - slope * mean_s
    return direction, slope, offset


def unwrap_closed(u: np.ndarray, period: float) -> np.ndarray:
    """Closed-curve parameters ``u`` [m] unwrapped along the stroke (steps in ``(-P/2, P/2]``)."""
    steps = np.diff(u)
    steps = steps - period * np.round(steps / period)
    return np.concatenate([u[:1], u[0] + np.cumsum(steps)])
