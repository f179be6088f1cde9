"""Preparing polylines for matching: de-duplication, even resampling, tremor smoothing."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from squidgets3d.matching._corners import find_hooks
from squidgets3d.matching._fast import arc_params, at_arc_length
from squidgets3d.matching._prepare_kernels import convolve_reflected

# Samples of the prepared stroke, and the most samples of a prepared curve.
STROKE_SAMPLES = 96
MAX_CURVE_SAMPLES = 400
MAX_CURVE_SPACING = 0.005
# Stroke samples over which the spatial energy (and its pruning bound) is averaged.
SPATIAL_SAMPLES = 24
# Indices of the spatial samples among the prepared samples (evenly spread, both ends).
_SPATIAL_PICK = np.linspace(0.0, STROKE_SAMPLES - 1, SPATIAL_SAMPLES).round().astype(int)
_SPATIAL_PICK.flags.writeable = False


class PreparedStroke(NamedTuple):
    """The stroke resampled evenly (``n`` points), smoothed, end hooks cut off.

    ``points (n, 3)`` [m] smoothed samples; ``params (n,)`` [m] arc length from the first
    sample, measured on the input; ``input_params (n,)`` [m] arc length on the input stroke;
    ``spacing`` [m]; ``spatial (k, 3)`` [m] the samples the spatial energy averages over and
    ``spatial_params (k,)`` their arc length.
    """

    points: np.ndarray
    params: np.ndarray
    input_params: np.ndarray
    spacing: float
    spatial: np.ndarray
    spatial_params: np.ndarray


class CurveView(NamedTuple):
    """A curve (or an unrolled closed curve) resampled, in one traversal direction.

    ``points (m, 3)`` [m]; ``params (m,)`` [m] arc length along the view (from 0 to
    ``length``); an input parameter is ``(offset + sign * u) mod period`` (``period`` is the
    input length for closed curves, ``inf`` for open ones).
    """

    points: np.ndarray
    params: np.ndarray
    length: float
    offset: float
    sign: float
    period: float

    def to_input(self, u: np.ndarray) -> np.ndarray:
        """Input-curve arc-length parameters [m] of view parameters ``u`` [m]."""
        s: np.ndarray = self.offset + self.sign * u
        if np.isfinite(self.period):
            s = np.mod(s, self.period)
        return s


def smooth_polyline(points: np.ndarray, sigma_samples: float) -> np.ndarray:
    """Gaussian smoothing along an evenly sampled polyline, keeping straight lines straight.

    The ends are padded by point reflection (``2 p_0 - p_k``), so the end points stay put and a
    straight line is unchanged.
    """
    n = points.shape[0]
    if sigma_samples <= 0.3 or n < 3:
        return points.copy()
    radius = min(int(np.ceil(3.0 * sigma_samples - 1e-9)), n - 1)
    # The weights by numpy: numba's exp differs in the last bit.
    kernel = np.exp(-0.5 * (np.arange(-radius, radius + 1) / sigma_samples) ** 2)
    kernel /= kernel.sum()
    return convolve_reflected(np.ascontiguousarray(points, dtype=np.float64), kernel)


def _even_smooth(
    points: np.ndarray, input_params: np.ndarray, start: float, end: float, smoothing: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    grid = np.linspace(start, end, STROKE_SAMPLES)
    even = at_arc_length(points, input_params, grid)
    spacing = (end - start) / (STROKE_SAMPLES - 1)
    smooth = smooth_polyline(even, smoothing / spacing) if spacing > 0 else even
    # Arc length is measured on the input (tremor adds under 1 % on the real strokes, while
    # smoothing would cut corners short).
    return smooth, grid - start, grid, spacing


def prepare_stroke(
    points: np.ndarray, *, smoothing: float, min_angle: float, corner_scale: float
) -> PreparedStroke:
    """Resample the (de-duplicated) stroke evenly, smooth it and cut off its end hooks."""
    input_params = arc_params(points)
    length = float(input_params[-1])
    smooth, params, grid, spacing = _even_smooth(points, input_params, 0.0, length, smoothing)
    start, end = find_hooks(smooth, params, spacing, min_angle=min_angle, corner_scale=corner_scale)
    if start > 0.0 or end < float(params[-1]):
        # Back to input arc length (smoothing changes lengths a little), then redo.
        a, b = np.interp([start, end], params, grid)
        smooth, params, grid, spacing = _even_smooth(points, input_params, a, b, smoothing)
    pick = _SPATIAL_PICK
    return PreparedStroke(
        points=smooth,
        params=params,
        input_params=grid,
        spacing=spacing,
        spatial=smooth[pick],
        spatial_params=params[pick],
    )


def curve_spacing(length: float, stroke_spacing: float) -> float:
    """Sample spacing [m] of a curve of ``length`` [m]: the stroke's, at most
    ``MAX_CURVE_SPACING`` (chords then stray < 0.1 mm from curves of radius > 3 cm), capped in
    count."""
    return max(min(stroke_spacing, MAX_CURVE_SPACING), length / (MAX_CURVE_SAMPLES - 1))


def open_view(points: np.ndarray, params: np.ndarray, spacing: float) -> CurveView:
    """The open input curve, resampled at about ``spacing`` [m], forward direction."""
    length = float(params[-1])
    count = max(int(np.ceil(length / spacing - 1e-9)) + 1, 2)
    grid = np.linspace(0.0, length, count)
    return CurveView(
        points=at_arc_length(points, params, grid),
        params=grid,
        length=length,
        offset=0.0,
        sign=1.0,
        period=np.inf,
    )


def reversed_view(view: CurveView) -> CurveView:
    """The same open view traversed from its end to its start."""
    return CurveView(
        points=view.points[::-1].copy(),
        params=view.length - view.params[::-1],
        length=view.length,
        offset=view.offset + view.sign * view.length,
        sign=-view.sign,
        period=view.period,
    )


def closed_view(
    closed_points: np.ndarray, closed_params: np.ndarray, spacing: float, cut: float, sign: float
) -> CurveView:
    """A closed curve unrolled into an open view starting at input parameter ``cut`` [m].

    ``closed_points`` is the polyline with its first point repeated last, ``closed_params``
    its arc length (period ``closed_params[-1]``).
    """
    period = float(closed_params[-1])
    count = max(int(np.ceil(period / spacing - 1e-9)) + 1, 4)
    grid = np.linspace(0.0, period, count)
    s = np.mod(cut + sign * grid, period)
    return CurveView(
        points=at_arc_length(closed_points, closed_params, s),
        params=grid,
        length=period,
        offset=cut,
        sign=sign,
        period=period,
    )


def depth_metric(eye: np.ndarray | None, centre: np.ndarray, depth: float) -> np.ndarray:
    """``(3, 3)`` linear map whose norm weighs error along the view ray by ``depth``.

    Identity without an eye (or with the eye at ``centre``).
    """
    if eye is None:
        return np.eye(3)
    ray = centre - eye
    norm = float(np.linalg.norm(ray))
    if norm <= 1e-9:
        return np.eye(3)
    ray /= norm
    metric: np.ndarray = np.eye(3) - (1.0 - depth) * np.outer(ray, ray)
    return metric
