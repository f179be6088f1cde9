"""Segment energies of a correspondence (the paper's ``M_l``) and the spatial energy.

Anchors (stroke, view) arc-length pairs split stroke and curve into corresponding segments.
Each pair is resampled to the denser of the two counts, rigidly best fit (Kabsch), and costs
``rotation * angle + residual * mean squared residual / tolerance^2`` (weighted by the
segment's share of the matched stroke). The spatial energy is ``translation`` times the mean
distance of fixed stroke samples from the matched part of the curve (samples beyond the
matched part: from the whole curve), in the depth metric when the eye is known: spatial
proximity, the paper's most reliable cue in scenes with many curves.

Both are compiled (numba): the segments' fits in ``_score_kernels``, the spatial distances
here.
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np

from squidgets3d.matching._prepare import CurveView, PreparedStroke
from squidgets3d.matching._rigid import _REGULARISATION
from squidgets3d.matching._score_kernels import sample_segments as _sample_segments
from squidgets3d.matching._score_kernels import segment_fits

# Pull of the segments' rigid fits towards no rotation (share of the covariance): rotation the
# segment's shape does not determine (a straight segment spinning about itself) costs nothing.
_ROTATION_PRIOR = 0.05
# A matched stroke sample's spatial distance is measured to the curve within this window of
# where the correspondence puts it: share of the stroke's length plus a floor [m]. Mid-air
# sizes err by ~16 % (so correspondences drift by up to ~20 % of the length towards the
# ends); the window keeps drawing order (a sample may not claim a far turn of a helix or the
# other side of a loop) without punishing size error. Insensitive between 10 and 40 %.
_WINDOW_SHARE = 0.2
_WINDOW_FLOOR = 0.02


class CurveGeometry(NamedTuple):
    """An input curve: ``polyline (m, 3)`` [m] (closed ones with the first point repeated
    last), its arc length ``params (m,)`` [m], ``metric_polyline (m, 3)`` the polyline mapped
    by the depth metric, ``closed``."""

    polyline: np.ndarray
    params: np.ndarray
    metric_polyline: np.ndarray
    closed: bool


class Scored(NamedTuple):
    """A scored correspondence: total ``energy``, its ``terms``, the ``view`` and ``anchors``
    ``(a, 2)`` (stroke, view) [m] it was made on, and the ``coverage`` of the curve."""

    energy: float
    terms: dict[str, float]
    view: CurveView
    anchors: np.ndarray
    coverage: float


class Samples(NamedTuple):
    """Corresponding samples: stroke ``s (N,)`` and view ``u (N,)`` arc lengths [m],
    ``starts (L,)`` first sample of each segment."""

    s: np.ndarray
    u: np.ndarray
    starts: np.ndarray


def sample_segments(anchors: np.ndarray, spacing: float) -> Samples:
    """Evenly sample each anchor-to-anchor segment, the denser side setting the count (at
    least 3), bit for bit one ``np.linspace`` per segment."""
    return Samples(*_sample_segments(np.ascontiguousarray(anchors, dtype=np.float64), spacing))


def score_correspondence(
    stroke: PreparedStroke,
    view: CurveView,
    curve: CurveGeometry,
    anchors: np.ndarray,
    metric: np.ndarray,
    *,
    translation: float,
    rotation: float,
    residual: float,
    corner_energy: float,
    shape_energy: float,
    limit: float = np.inf,
) -> Scored | None:
    """The total energy of a correspondence given by ``anchors`` on ``view``; None when its
    corner, shape and spatial terms alone exceed ``limit`` (it cannot beat that energy)."""
    if sum([corner_energy, shape_energy]) > limit:
        return None
    # Spatial energy over the fixed stroke samples (the pruning bound averages the same);
    # samples within ``tol`` past the anchors count as matched.
    window = _WINDOW_SHARE * float(stroke.params[-1]) + _WINDOW_FLOOR
    tol = 1e-9 + 1e-6 * stroke.spacing
    c = np.ascontiguousarray  # one layout for every call: each new one compiles anew
    mean = _spatial_mean(
        c(stroke.spatial), c(stroke.spatial_params), c(anchors), c(view.points), c(view.params),
        c(curve.metric_polyline), c(metric), window, tol,
    )  # fmt: skip
    spatial = translation * mean
    if sum([corner_energy, shape_energy, spatial]) > limit:
        # The rest only adds: this correspondence cannot beat ``limit`` (the total sums the
        # same terms in the same order, and rounding is monotonic).
        return None
    # The segments' rigid fits.
    angle, mse = segment_fits(
        c(stroke.points), c(stroke.params), c(view.points), c(view.params), c(anchors),
        stroke.spacing, c(metric), max(_ROTATION_PRIOR, _REGULARISATION),
    )  # fmt: skip
    terms = {
        "corner": corner_energy,
        "shape": shape_energy,
        "spatial": spatial,
        "rotation": rotation * angle,
        "residual": residual * mse,
    }
    coverage = min(max(float(abs(anchors[-1, 1] - anchors[0, 1]) / view.length), 0.0), 1.0)
    return Scored(float(sum(terms.values())), terms, view, anchors, coverage)


# Compiled (numba): numpy's per-call overhead was most of the cost on these sizes. No
# fast-math; the arithmetic of the numpy definitions, element by element.


@numba.njit(cache=True)
def _segment_d2(points: np.ndarray, j: int, x: float, y: float, z: float) -> float:
    """Squared distance of ``(x, y, z)`` from segment ``j`` of ``points`` (as
    ``polyline.closest_points_on_polyline`` computes it)."""
    ax, ay, az = points[j, 0], points[j, 1], points[j, 2]
    bx, by, bz = points[j + 1, 0] - ax, points[j + 1, 1] - ay, points[j + 1, 2] - az
    rx, ry, rz = x - ax, y - ay, z - az
    len2 = bx * bx + by * by + bz * bz
    t = 0.0
    if len2 > 0.0:
        t = min(max((rx * bx + ry * by + rz * bz) / len2, 0.0), 1.0)
    dx, dy, dz = rx - t * bx, ry - t * by, rz - t * bz
    d2: float = dx * dx + dy * dy + dz * dz
    return d2


@numba.njit(cache=True)
def _curve_distances(points: np.ndarray, probes: np.ndarray) -> np.ndarray:
    """Distances ``(k,)`` of ``probes (k, 3)`` from the polyline ``points (m >= 2, 3)``."""
    out = np.empty(probes.shape[0])
    for k in range(probes.shape[0]):
        best = np.inf
        for j in range(points.shape[0] - 1):
            best = min(best, _segment_d2(points, j, probes[k, 0], probes[k, 1], probes[k, 2]))
        out[k] = np.sqrt(best)
    return out


@numba.njit(cache=True)
def _windowed_kernel(
    points: np.ndarray,
    params: np.ndarray,
    probes: np.ndarray,
    u: np.ndarray,
    window: float,
    u_lo: float,
    u_hi: float,
) -> np.ndarray:
    """Distances ``(k,)`` [m] of ``probes (k, 3)`` from the segments of the view ``points``
    (mapped by the depth metric; arc lengths ``params``) within ``window`` [m] of their
    corresponding parameters ``u (k,)`` and inside the matched part ``[u_lo, u_hi]``:
    segment ``j``, clipped to the matched part, is allowed for probe ``k`` when it is not
    empty and meets the window. At least the distance to the whole view, so the pruning
    bound still holds."""
    out = np.empty(probes.shape[0])
    for k in range(probes.shape[0]):
        reach_lo, reach_hi = max(u[k] - window, u_lo), min(u[k] + window, u_hi)
        found, best = False, np.inf
        # From the first segment ending at or past the window (params are sorted; those
        # before it are never allowed) to the last starting before its end.
        for j in range(np.searchsorted(params[1:], reach_lo), points.shape[0] - 1):
            if params[j] > reach_hi:
                break
            seg_lo, seg_hi = max(params[j], u_lo), min(params[j + 1], u_hi)
            if seg_lo <= reach_hi and seg_hi >= reach_lo and seg_hi >= seg_lo:
                found = True
                best = min(best, _segment_d2(points, j, probes[k, 0], probes[k, 1], probes[k, 2]))
        if not found:  # a probe without a segment (a degenerate matched part): the whole view
            return _curve_distances(points, probes)
        out[k] = np.sqrt(best)
    return out


@numba.njit(cache=True)
def _interp(x: float, anchors: np.ndarray) -> float:
    """``np.interp(x, anchors[:, 0], anchors[:, 1])`` of a scalar ``x`` and anchors sorted by
    their first column (the same arithmetic; a binary search by hand: ``np.searchsorted``
    would add to the compile time)."""
    last = anchors.shape[0] - 1
    if x > anchors[last, 0]:
        return float(anchors[last, 1])
    if x < anchors[0, 0]:
        return float(anchors[0, 1])
    j, hi = 0, last  # the last anchor at or below x: anchors[j, 0] <= x < anchors[j + 1, 0]
    while j < hi:
        mid = (j + hi + 1) // 2
        if anchors[mid, 0] <= x:
            j = mid
        else:
            hi = mid - 1
    if j == last or x == anchors[j, 0]:
        return float(anchors[j, 1])
    x0, x1, y0, y1 = anchors[j, 0], anchors[j + 1, 0], anchors[j, 1], anchors[j + 1, 1]
    slope = (y1 - y0) / (x1 - x0)
    y = slope * (x - x0) + y0
    if np.isnan(y):
        y = slope * (x - x1) + y1
        if np.isnan(y) and y0 == y1:
            y = y0
    return float(y)


@numba.njit(cache=True)
def _mapped(points: np.ndarray, metric: np.ndarray) -> np.ndarray:
    """``points @ metric.T``."""
    out = np.empty(points.shape)
    for i in range(points.shape[0]):
        for r in range(3):
            out[i, r] = (
                metric[r, 0] * points[i, 0] + metric[r, 1] * points[i, 1]
                + metric[r, 2] * points[i, 2]
            )  # fmt: skip
    return out


@numba.njit(cache=True)
def _spatial_mean(
    samples: np.ndarray,
    sample_params: np.ndarray,
    anchors: np.ndarray,
    view_points: np.ndarray,
    view_params: np.ndarray,
    curve_points: np.ndarray,
    metric: np.ndarray,
    window: float,
    tol: float,
) -> float:
    """The mean distance [m] in the depth ``metric`` of the stroke's spatial ``samples (k, 3)``
    (arc lengths ``sample_params``) from the curve: the matched ones (within ``tol`` of the
    anchors' stroke range) from the matched part of the view within ``window`` [m] of where
    the correspondence puts them (spatial proximity in drawing order, the paper's most
    reliable cue in busy scenes); the others from the whole curve (``curve_points`` already
    mapped)."""
    k, last = samples.shape[0], anchors.shape[0] - 1
    lo, hi = anchors[0, 0] - tol, anchors[last, 0] + tol
    count = 0
    for i in range(k):
        count += lo <= sample_params[i] <= hi
    probes = _mapped(samples, metric)
    near, far = np.empty((count, 3)), np.empty((k - count, 3))
    u = np.empty(count)
    kn, kf = 0, 0
    for i in range(k):
        if lo <= sample_params[i] <= hi:
            for c in range(3):
                near[kn, c] = probes[i, c]
            u[kn] = _interp(sample_params[i], anchors)
            kn += 1
        else:
            for c in range(3):
                far[kf, c] = probes[i, c]
            kf += 1
    total = 0.0
    if count:
        dist = _windowed_kernel(
            _mapped(view_points, metric), view_params, near, u, window, anchors[0, 1],
            anchors[last, 1],
        )  # fmt: skip
        for i in range(count):
            total += dist[i]
    if count < k:
        dist = _curve_distances(curve_points, far)
        for i in range(k - count):
            total += dist[i]
    mean: float = total / k
    return mean
