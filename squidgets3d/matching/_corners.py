"""Corner detection on evenly sampled polylines, robust to mid-air tremor.

A sample is a corner when the polyline turns by at least ``min_angle`` between the chord
arriving from ``r`` back and the chord leaving to ``r`` ahead, the turn is a local maximum,
and the turn is *sharp*: measured over half the scale it is still most of the turn (a smooth
arc turns half as much over half the arc; a corner turns about as much). The scale ``r`` is
at least ``corner_scale`` and grows with the polyline (2.5 % of its length), so hand tremor
(about 1 mm) and the slow wobble of mid-air strokes never make corners. Samples within the
scale (or 6 % of the length) of an end are not corners: end hooks are not corners.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from squidgets3d.matching._corners_kernels import sharp_peaks, turn_parts

# Scale of the turn measurement as a share of the polyline's length.
_RELATIVE_SCALE = 0.025
# Least share of the turn that must happen within half the scale (a sharp corner).
_SHARPNESS = 0.68
# End zones without corners, as a share of the length.
_END_SHARE = 0.06
# Share of the length at each end where a sharp turn is a hook, not a corner.
HOOK_SHARE = 0.2
# A hook's tail is at most this long [m], unless it turns back by at least HOOK_ANGLE [rad].
HOOK_LENGTH = 0.045
HOOK_ANGLE = np.radians(120.0)
# At most this many corners are kept (the sharpest), which bounds the DP.
MAX_CORNERS = 8


class Corners(NamedTuple):
    """Corners of a polyline: sample ``indices (c,)``, arc-length ``params (c,)`` [m] and
    turning ``angles (c,)`` [rad], in order along the polyline."""

    indices: np.ndarray
    params: np.ndarray
    angles: np.ndarray


def _sharp_peaks(
    points: np.ndarray, params: np.ndarray, spacing: float, min_angle: float, corner_scale: float
) -> tuple[np.ndarray, np.ndarray, int, np.ndarray]:
    """Samples where the polyline turns sharply by ``min_angle`` or more (local maxima):
    ``(indices, angles, k, turn)``, ``k`` the measurement scale in samples and ``turn`` the
    turning angle at every sample at that scale (empty when there is no scale)."""
    n = points.shape[0]
    length = float(params[-1])
    none = (np.zeros(0, dtype=int), np.zeros(0), 0, np.zeros(0))
    if n < 9 or length <= 0.0 or spacing <= 0.0:
        return none
    scale = max(corner_scale, _RELATIVE_SCALE * length)
    k = max(4, round(scale / spacing))
    if n < 2 * k + 1:
        return none
    points = np.ascontiguousarray(points, dtype=np.float64)
    full = np.arctan2(*turn_parts(points, k))
    if not np.any(full >= min_angle):
        return (*none[:3], full)
    half = np.arctan2(*turn_parts(points, k // 2))
    # Local maxima of the turn within +-k samples; sharp: the half-scale turn near the peak
    # (it may peak a sample off) keeps most of it.
    candidates = sharp_peaks(full, half, k, float(min_angle), _SHARPNESS)
    return candidates, full[candidates], k, full


def find_hooks(
    points: np.ndarray,
    params: np.ndarray,
    spacing: float,
    *,
    min_angle: float,
    corner_scale: float,
) -> tuple[float, float]:
    """Arc-length range ``(start, end)`` [m] of the stroke without its end hooks.

    A hook is a sharp turn within ``HOOK_SHARE`` of the length from an end (the pen landing or
    lifting) whose tail is short (``HOOK_LENGTH``) or turns back (``HOOK_ANGLE``); the part
    beyond it is cut off. Without hooks the range is the whole stroke. (On the CHI 2017 lines,
    hook tails are 1.5-4 cm, and the two longer ones, 6-7 cm, turn back by 135 degrees.)
    """
    length = float(params[-1])
    indices, angles, _, _ = _sharp_peaks(points, params, spacing, min_angle, corner_scale)
    start, end = 0.0, length
    if indices.size:
        at = params[indices]
        hooky = angles >= HOOK_ANGLE
        head = at[(at <= HOOK_SHARE * length) & (hooky | (at <= HOOK_LENGTH))]
        tail = at[(at >= (1.0 - HOOK_SHARE) * length) & (hooky | (at >= length - HOOK_LENGTH))]
        if head.size:
            start = float(head.max())
        if tail.size:
            end = float(tail.min())
    return start, end


def detect_corners(
    points: np.ndarray,
    params: np.ndarray,
    spacing: float,
    *,
    min_angle: float,
    corner_scale: float,
) -> Corners:
    """Corners of an evenly sampled polyline.

    Args:
        points: ``(n, 3)`` [m] samples about ``spacing`` [m] apart.
        params: ``(n,)`` [m] their arc length.
        spacing: [m] sample spacing.
        min_angle: [rad] least turn of a corner.
        corner_scale: [m] least scale of the turn measurement.
    """
    length = float(params[-1])
    candidates, _, k, full = _sharp_peaks(points, params, spacing, min_angle, corner_scale)
    if candidates.size == 0:
        return Corners(np.zeros(0, dtype=int), np.zeros(0), np.zeros(0))
    margin = max(k * spacing, _END_SHARE * length)
    # A few candidates: Python scalars cost less than numpy calls (and than compiling).
    turn = full.tolist()
    at = params[candidates].tolist()
    inside = [j for j, a in enumerate(at) if margin <= a <= length - margin]
    # Non-maximum suppression: strongest first (ties in order along), none within k samples
    # of a kept one.
    kept: list[int] = []
    for j in sorted(inside, key=lambda j: -turn[candidates[j]]):
        index = int(candidates[j])
        if all(abs(index - other) > k for other in kept):
            kept.append(index)
        if len(kept) == MAX_CORNERS:
            break
    kept.sort()
    indices = np.array(kept, dtype=int)
    return Corners(
        indices,
        np.array([float(params[i]) + spacing * _tent_offset(turn, i) for i in kept]),
        full[indices],
    )


def _tent_offset(turn: list[float], i: int) -> float:
    """Sub-sample offset [samples] of the turn peak at ``i``, fitting a tent (the turn of a
    sharp corner falls off linearly on both sides), within half a sample."""
    left, mid, right = turn[max(i - 1, 0)], turn[i], turn[min(i + 1, len(turn) - 1)]
    drop = mid - left if right > left else mid - right
    offset = (right - left) / (2.0 * drop) if drop > 1e-12 else 0.0
    return min(max(offset, -0.5), 0.5)
