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

from typing import NamedTuple

import numpy as np

from squidgets3d.matching._fast import at_arc_length
from squidgets3d.matching._prepare import CurveView, PreparedStroke
from squidgets3d.matching._rigid import rotation_angle, rotations_from_covariances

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
    """Evenly sample each anchor-to-anchor segment, the denser side setting the count.

    All segments at once, with ``np.linspace``'s arithmetic (``start + i * (delta / div)``,
    the end exactly ``stop``; ``start + (i / div) * delta`` where the step underflows), so
    the samples are bit for bit those of one ``linspace`` per segment.
    """
    start = anchors[:-1].T  # (2, S): stroke and view
    delta = anchors[1:].T - start
    longest = np.maximum(np.abs(delta[0]), np.abs(delta[1]))
    counts = np.maximum(np.ceil(longest / spacing - 1e-6).astype(int) + 1, 3)
    ends = np.cumsum(counts)
    starts = ends - counts
    segment = np.repeat(np.arange(counts.shape[0]), counts)
    index = (np.arange(int(ends[-1])) - starts[segment]).astype(float)
    div = (counts - 1).astype(float)
    step = delta / div
    if np.any(step == 0.0):
        y = np.where(
            step[:, segment] == 0.0,
            (index / div[segment]) * delta[:, segment],
            index * step[:, segment],
        )
    else:
        y = index * step[:, segment]
    y += start[:, segment]
    y[:, ends - 1] = anchors[1:].T
    return Samples(y[0], y[1], starts)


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
    # Spatial energy over the fixed stroke samples (the pruning bound averages the same).
    s_k = stroke.spatial_params
    s_lo, s_hi = float(anchors[0, 0]), float(anchors[-1, 0])
    tol = 1e-9 + 1e-6 * stroke.spacing
    inside = (s_k >= s_lo - tol) & (s_k <= s_hi + tol)
    dist = np.empty(s_k.shape[0])
    if np.any(inside):
        # Matched samples: distance to the matched part of the curve near where the
        # correspondence puts them (spatial proximity in drawing order, the paper's most
        # reliable cue in busy scenes).
        u_k = np.interp(s_k[inside], anchors[:, 0], anchors[:, 1])
        window = _WINDOW_SHARE * float(stroke.params[-1]) + _WINDOW_FLOOR
        dist[inside] = _windowed_distances(
            view,
            stroke.spatial[inside] @ metric.T,
            u_k,
            window,
            float(anchors[0, 1]),
            float(anchors[-1, 1]),
            metric,
        )
    if not np.all(inside):
        # Samples beyond the matched part: distance to the whole curve (as
        # ``polyline.closest_points_on_polyline`` computes it, distances only).
        outside = stroke.spatial[~inside] @ metric.T
        dist[~inside] = np.sqrt(_segment_d2(curve.metric_polyline, outside).min(axis=1))
    spatial = translation * float(dist.mean())
    if sum([corner_energy, shape_energy, spatial]) > limit:
        # The rest only adds: this correspondence cannot beat ``limit`` (the total sums the
        # same terms in the same order, and rounding is monotonic).
        return None
    samples = sample_segments(anchors, stroke.spacing)
    p = at_arc_length(stroke.points, stroke.params, samples.s)
    q = at_arc_length(view.points, view.params, samples.u)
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

    terms = {
        "corner": corner_energy,
        "shape": shape_energy,
        "spatial": spatial,
        "rotation": rotation * float(share @ angles),
        "residual": residual * float(share @ mse),
    }
    coverage = min(max(float(abs(anchors[-1, 1] - anchors[0, 1]) / view.length), 0.0), 1.0)
    return Scored(float(sum(terms.values())), terms, view, anchors, coverage)


def _windowed_distances(
    view: CurveView,
    probes: np.ndarray,
    u: np.ndarray,
    window: float,
    u_lo: float,
    u_hi: float,
    metric: np.ndarray,
) -> np.ndarray:
    """Distances ``(k,)`` [m] (in the depth metric) of ``probes (k, 3)`` (already mapped) from
    the view's segments within ``window`` [m] of their corresponding parameters ``u (k,)``
    and inside the matched part ``[u_lo, u_hi]``. At least the distance to the whole curve,
    so the pruning bound still holds."""
    params = view.params
    reach_hi = np.minimum(u + window, u_hi)
    reach_lo = np.maximum(u - window, u_lo)
    seg_lo = np.maximum(params[:-1], u_lo)
    seg_hi = np.minimum(params[1:], u_hi)
    # Only the segments some sample may use (a contiguous run, as parameters increase).
    usable = np.flatnonzero(
        (seg_lo <= reach_hi.max()) & (seg_hi >= reach_lo.min()) & (seg_hi >= seg_lo)
    )
    if usable.size:
        first, stop = int(usable[0]), int(usable[-1]) + 1
        seg_lo, seg_hi = seg_lo[first:stop], seg_hi[first:stop]
        allowed = (seg_lo[None, :] <= reach_hi[:, None]) & (seg_hi[None, :] >= reach_lo[:, None])
        allowed &= (seg_hi >= seg_lo)[None, :]
        if allowed.any(axis=1).all():
            return np.sqrt(
                np.where(
                    allowed, _segment_d2(view.points[first : stop + 1] @ metric.T, probes), np.inf
                ).min(axis=1)
            )
    # Rows with no segment allowed (a degenerate matched part) fall back to the whole view.
    return np.sqrt(_segment_d2(view.points @ metric.T, probes).min(axis=1))


def _segment_d2(points: np.ndarray, probes: np.ndarray) -> np.ndarray:
    """Squared distances ``(k, m - 1)`` of ``probes (k, 3)`` from the segments of ``points``."""
    a = points[:-1]
    ab = points[1:] - a
    len2 = np.einsum("ij,ij->i", ab, ab)
    rel = probes[:, None, :] - a[None, :, :]
    along = np.einsum("kij,ij->ki", rel, ab)
    if len2.all():  # no zero-length segment (the usual case): a plain division
        t = np.divide(along, len2, out=along)
    else:
        t = np.divide(along, len2, out=np.zeros_like(along), where=len2 > 0)
    np.maximum(t, 0.0, out=t)
    np.minimum(t, 1.0, out=t)
    diff = rel - t[:, :, None] * ab[None, :, :]
    return np.einsum("kij,kij->ki", diff, diff)
