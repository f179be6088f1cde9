"""Segment energies of a correspondence (the paper's ``M_l``) and the spatial energy.

Anchors (stroke, view) arc-length pairs split stroke and curve into corresponding segments.
Each pair is resampled to the denser of the two counts, rigidly best fit (Kabsch), and costs
``rotation * angle + residual * mean squared residual / tolerance^2`` (weighted by the
segment's share of the matched stroke). The spatial energy is ``translation`` times the mean
distance of fixed stroke samples from the matched part of the curve (samples beyond the
matched part: from the whole curve), in the depth metric when the eye is known: spatial
proximity, the paper's most reliable cue in scenes with many curves.
"""

from __future__ import annotations

import itertools
from typing import NamedTuple

import numpy as np

from squidgets3d.matching._prepare import CurveView, PreparedStroke
from squidgets3d.matching._rigid import rotation_angle, rotations_from_covariances
from squidgets3d.polyline import closest_points_on_polyline, points_at_arc_length

# Pull of the segments' rigid fits towards no rotation (share of the covariance): rotation the
# segment's shape does not determine (a straight segment spinning about itself) costs nothing.
_ROTATION_PRIOR = 0.05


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
    """Evenly sample each anchor-to-anchor segment, the denser side setting the count."""
    s_parts: list[np.ndarray] = []
    u_parts: list[np.ndarray] = []
    starts: list[int] = []
    total = 0
    for (s0, u0), (s1, u1) in itertools.pairwise(anchors):
        longest = max(abs(s1 - s0), abs(u1 - u0))
        count = max(3, int(np.ceil(longest / spacing - 1e-6)) + 1)
        starts.append(total)
        s_parts.append(np.linspace(s0, s1, count))
        u_parts.append(np.linspace(u0, u1, count))
        total += count
    return Samples(np.concatenate(s_parts), np.concatenate(u_parts), np.array(starts))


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
) -> Scored:
    """The total energy of a correspondence given by ``anchors`` on ``view``."""
    samples = sample_segments(anchors, stroke.spacing)
    p = points_at_arc_length(stroke.points, samples.s, params=stroke.params)
    q = points_at_arc_length(view.points, samples.u, params=view.params)
    counts = np.diff(np.append(samples.starts, samples.s.shape[0]))
    p_mean = np.add.reduceat(p, samples.starts, axis=0) / counts[:, None]
    q_mean = np.add.reduceat(q, samples.starts, axis=0) / counts[:, None]
    seg = np.repeat(np.arange(counts.shape[0]), counts)
    pc = p - p_mean[seg]
    qc = q - q_mean[seg]
    cov = np.add.reduceat(qc[:, :, None] * pc[:, None, :], samples.starts, axis=0)
    rotations = rotations_from_covariances(cov, _ROTATION_PRIOR)
    angles = rotation_angle(rotations)
    fitted = np.einsum("nij,nj->ni", rotations[seg], qc) - pc
    err = fitted @ metric.T
    mse = np.add.reduceat(np.einsum("ij,ij->i", err, err), samples.starts) / counts
    seg_len = np.abs(np.diff(anchors[:, 0]))
    share = seg_len / seg_len.sum() if seg_len.sum() > 0 else np.full(counts.shape, 1 / counts.size)

    # Spatial energy over the fixed stroke samples (the pruning bound averages the same).
    s_k = stroke.spatial_params
    s_lo, s_hi = float(anchors[0, 0]), float(anchors[-1, 0])
    tol = 1e-9 + 1e-6 * stroke.spacing
    inside = (s_k >= s_lo - tol) & (s_k <= s_hi + tol)
    dist = np.empty(s_k.shape[0])
    if np.any(inside):
        # Matched samples: distance to the matched part of the curve (spatial proximity, the
        # paper's most reliable cue in busy scenes), measured on the input polyline.
        part = _matched_part(curve, view, float(anchors[0, 1]), float(anchors[-1, 1]))
        _, _, dist[inside] = closest_points_on_polyline(part, stroke.spatial[inside] @ metric.T)
    if not np.all(inside):
        _, _, d_out = closest_points_on_polyline(
            curve.metric_polyline, stroke.spatial[~inside] @ metric.T
        )
        dist[~inside] = d_out
    terms = {
        "corner": corner_energy,
        "shape": shape_energy,
        "spatial": translation * float(dist.mean()),
        "rotation": rotation * float(share @ angles),
        "residual": residual * float(share @ mse),
    }
    coverage = float(np.clip(abs(anchors[-1, 1] - anchors[0, 1]) / view.length, 0.0, 1.0))
    return Scored(float(sum(terms.values())), terms, view, anchors, coverage)


def _matched_part(curve: CurveGeometry, view: CurveView, u_lo: float, u_hi: float) -> np.ndarray:
    """The input curve (mapped by the depth metric) between view parameters ``u_lo`` and
    ``u_hi`` [m]: ``(p, 3)``, its own vertices inside plus the two end points."""
    params, points = curve.params, curve.metric_polyline
    if curve.closed and u_hi - u_lo >= params[-1] * (1.0 - 1e-9):
        return points  # the whole loop
    a, b = view.to_input(np.array([u_lo, u_hi]))
    if view.sign < 0:
        a, b = b, a
    if not curve.closed or a <= b:
        return _piece(points, params, float(a), float(b))
    # A closed curve's part across its start point: two pieces.
    return np.concatenate(
        [_piece(points, params, float(a), float(params[-1])), _piece(points, params, 0.0, float(b))]
    )


def _piece(points: np.ndarray, params: np.ndarray, a: float, b: float) -> np.ndarray:
    inner = (params > a) & (params < b)
    ends = points_at_arc_length(points, np.array([a, b]), params=params)
    return np.concatenate([ends[:1], points[inner], ends[1:]])
