"""Compiled kernels of the correspondence energies: the segments' sampling and rigid fits
of ``_energy.score_correspondence``, the corner costs of ``_correspondence.corner_costs_many``
and the regularised Kabsch rotation they share with ``_rigid.kabsch`` (the arrays are tiny:
numpy's per-call overhead was the cost).

Scalar loops, the small products by hand, only the 3 x 3 SVD from ``np.linalg`` (as in
``_icp_kernels``: array expressions would multiply the compile time). One file and constants
as arguments: numba's on-disk cache is rebuilt only when this file changes, so the
interpolation of ``_fast`` is repeated here (the same arithmetic). No fast-math.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def _at_arc_length(points: np.ndarray, params: np.ndarray, q: float, out: np.ndarray) -> None:
    """The point at arc length ``q`` of the polyline ``points (n, 3)`` into ``out (3,)``:
    ``_fast.at_arc_length``'s arithmetic (clipped to the polyline; a polyline of one point
    or of length 0 is its first point)."""
    n = points.shape[0]
    if n == 1 or params[n - 1] <= 0.0:
        for c in range(3):
            out[c] = points[0, c]
        return
    q = min(max(q, 0.0), params[n - 1])
    # The segment: the last vertex at or below the query, clipped to [0, n - 2] (as the
    # parameters are sorted, the count of the inner ones at or below it; a binary search by
    # hand: ``np.searchsorted`` would add to the compile time).
    index, hi = 0, n - 2
    while index < hi:
        mid = (index + hi) // 2
        if params[mid + 1] <= q:
            index = mid + 1
        else:
            hi = mid
    start = params[index]
    seg = params[index + 1] - start
    frac = (q - start) / seg if seg > 0.0 else 0.0
    for c in range(3):
        out[c] = points[index, c] + frac * (points[index + 1, c] - points[index, c])


@numba.njit(cache=True)
def _det3(a: np.ndarray) -> float:
    det: float = (
        a[0, 0] * (a[1, 1] * a[2, 2] - a[1, 2] * a[2, 1])
        - a[0, 1] * (a[1, 0] * a[2, 2] - a[1, 2] * a[2, 0])
        + a[0, 2] * (a[1, 0] * a[2, 1] - a[1, 1] * a[2, 0])
    )
    return det


@numba.njit(cache=True)
def fit_rotation(h: np.ndarray, regularisation: float, rotation: np.ndarray) -> float:
    """The rotation (into ``rotation``) of the Kabsch fit with covariance ``h (3, 3)``
    (source by target; overwritten), pulled towards no rotation by ``regularisation`` (a
    share of the covariance's size added to its diagonal; at least ``_rigid``'s tie-breaker:
    a weakly determined rotation, a straight segment's spin about itself, is then zero
    instead of whatever the noise says); returns its angle [rad] (``_rigid.rotation_angle``)."""
    scale = 0.0  # Frobenius: invariant under rotations
    for r in range(3):
        for c in range(3):
            scale += h[r, c] * h[r, c]
    lift = regularisation * np.sqrt(scale) + 1e-300
    for r in range(3):
        h[r, r] += lift
    left, _, right_t = np.linalg.svd(h)
    # R = V diag(1, 1, d) U^T with d = -1 where V U^T would be a reflection.
    flip = -1.0 if _det3(right_t) * _det3(left) < 0.0 else 1.0
    for r in range(3):
        for c in range(3):
            rotation[r, c] = right_t[0, r] * left[c, 0] + right_t[1, r] * left[c, 1]
            rotation[r, c] += flip * right_t[2, r] * left[c, 2]
    cosine = (rotation[0, 0] + rotation[1, 1] + rotation[2, 2] - 1.0) * 0.5
    angle: float = np.arccos(min(max(cosine, -1.0), 1.0))
    return angle


@numba.njit(cache=True)
def _segment_count(delta_s: float, delta_u: float, spacing: float) -> int:
    """Samples of a segment: the denser side's count (``_energy.sample_segments``)."""
    longest = max(abs(delta_s), abs(delta_u))
    return max(int(np.ceil(longest / spacing - 1e-6)) + 1, 3)


@numba.njit(cache=True)
def _linspace(start: float, stop: float, count: int, index: int) -> float:
    """Sample ``index`` of ``np.linspace(start, stop, count)``, bit for bit."""
    if index == count - 1:
        return stop
    div = float(count - 1)
    delta = stop - start
    step = delta / div
    if step == 0.0:  # the step underflowed
        return (index / div) * delta + start
    return index * step + start


@numba.njit(cache=True)
def sample_segments(
    anchors: np.ndarray, spacing: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Stroke and view arc lengths ``(s, u)`` of the samples of the segments between
    consecutive ``anchors (a, 2)`` (evenly, the denser side setting the count, bit for bit one
    ``np.linspace`` per segment) and ``starts``, the first sample of each segment."""
    count = anchors.shape[0] - 1
    starts = np.empty(count, dtype=np.int64)
    total = 0
    for j in range(count):
        starts[j] = total
        total += _segment_count(
            anchors[j + 1, 0] - anchors[j, 0], anchors[j + 1, 1] - anchors[j, 1], spacing
        )
    s, u = np.empty(total), np.empty(total)
    for j in range(count):
        n = (starts[j + 1] if j + 1 < count else total) - starts[j]
        for i in range(n):
            s[starts[j] + i] = _linspace(anchors[j, 0], anchors[j + 1, 0], n, i)
            u[starts[j] + i] = _linspace(anchors[j, 1], anchors[j + 1, 1], n, i)
    return s, u, starts


@numba.njit(cache=True)
def segment_fits(
    stroke_points: np.ndarray,
    stroke_params: np.ndarray,
    view_points: np.ndarray,
    view_params: np.ndarray,
    anchors: np.ndarray,
    spacing: float,
    metric: np.ndarray,
    regularisation: float,
) -> tuple[float, float]:
    """Rigid fits of the segments between consecutive ``anchors (a, 2)`` (stroke, view) arc
    lengths: each segment sampled evenly on both sides (``_energy.sample_segments``), the
    view's samples rotated (``regularisation``: ``_rigid``'s pull towards no rotation) onto
    the stroke's about their centroids. Returns the rotation angle [rad] and the mean
    squared residual [m^2] (in the depth ``metric``) of the fits, averaged over the segments
    weighted by their share of the matched stroke (equally if it has length 0)."""
    s, u, starts = sample_segments(anchors, spacing)
    count = starts.shape[0]
    ends = np.empty(count, dtype=np.int64)
    for j in range(count):
        ends[j] = starts[j + 1] if j + 1 < count else s.shape[0]
    angles, mse = np.empty(count), np.empty(count)
    p, q = np.empty((s.shape[0], 3)), np.empty((s.shape[0], 3))
    p_mean, q_mean = np.empty(3), np.empty(3)
    h, rotation, err = np.empty((3, 3)), np.empty((3, 3)), np.empty(3)
    for j in range(count):
        # The segment's samples, from the start of the buffers.
        n = ends[j] - starts[j]
        for i in range(n):
            _at_arc_length(stroke_points, stroke_params, s[starts[j] + i], p[i])
            _at_arc_length(view_points, view_params, u[starts[j] + i], q[i])
        for c in range(3):
            p_mean[c], q_mean[c] = 0.0, 0.0
            for i in range(n):
                p_mean[c] += p[i, c]
                q_mean[c] += q[i, c]
            p_mean[c] /= n
            q_mean[c] /= n
        for i in range(n):
            for c in range(3):
                p[i, c] -= p_mean[c]
                q[i, c] -= q_mean[c]
        for r in range(3):
            for c in range(3):
                h[r, c] = 0.0
                for i in range(n):
                    h[r, c] += q[i, r] * p[i, c]
        angles[j] = fit_rotation(h, regularisation, rotation)
        total = 0.0
        for i in range(n):
            for r in range(3):  # the residual R q - p, mapped by the metric
                err[r] = 0.0
                for c in range(3):
                    err[r] += rotation[r, c] * q[i, c]
                err[r] -= p[i, r]
            for r in range(3):
                mapped = metric[r, 0] * err[0] + metric[r, 1] * err[1] + metric[r, 2] * err[2]
                total += mapped * mapped
        mse[j] = total / n
    matched = 0.0
    for j in range(count):
        matched += abs(anchors[j + 1, 0] - anchors[j, 0])
    angle, residual = 0.0, 0.0
    for j in range(count):
        share = abs(anchors[j + 1, 0] - anchors[j, 0]) / matched if matched > 0 else 1.0 / count
        angle += share * angles[j]
        residual += share * mse[j]
    return angle, residual


@numba.njit(cache=True)
def _unit_chord(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    """The unit vector from ``a`` to ``b`` into ``out`` (zero where they coincide)."""
    norm2 = 0.0
    for c in range(3):
        out[c] = b[c] - a[c]
        norm2 += out[c] * out[c]
    norm = np.sqrt(norm2)
    for c in range(3):
        out[c] = out[c] / norm if norm > 0.0 else 0.0


@numba.njit(cache=True)
def corner_costs(
    stroke_points: np.ndarray,
    stroke_params: np.ndarray,
    a: np.ndarray,
    view_points: np.ndarray,
    view_params: np.ndarray,
    b: np.ndarray,
    metric: np.ndarray,
    translation: float,
    rotation: float,
    regularisation: float,
) -> np.ndarray:
    """``_correspondence.corner_costs_many`` of one view: ``(m, k)`` energies of matching
    stroke corner ``i`` (arc length ``a[i]``) to view corner ``j`` (``b[j]``): ``translation``
    times their distance in the depth ``metric`` plus ``rotation`` times the angle between
    their corner frames (the chords to the neighbouring corners or ends, the view's over the
    same arc lengths from its corner)."""
    m, k = a.shape[0], b.shape[0]
    length_p = stroke_params[stroke_params.shape[0] - 1]
    costs = np.empty((m, k))
    po, pb, pf = np.empty((m, 3)), np.empty(3), np.empty(3)
    u_b, u_f = np.empty((m, 3)), np.empty((m, 3))
    back, ahead = np.empty(m), np.empty(m)
    for i in range(m):
        back[i] = a[i] - (a[i - 1] if i > 0 else 0.0)
        ahead[i] = (a[i + 1] if i < m - 1 else length_p) - a[i]
        _at_arc_length(stroke_points, stroke_params, a[i], po[i])
        _at_arc_length(stroke_points, stroke_params, a[i] - back[i], pb)
        _at_arc_length(stroke_points, stroke_params, a[i] + ahead[i], pf)
        _unit_chord(po[i], pb, u_b[i])
        _unit_chord(po[i], pf, u_f[i])
    qo, qb, qf = np.empty(3), np.empty(3), np.empty(3)
    v_b, v_f, offset = np.empty(3), np.empty(3), np.empty(3)
    h, fitted = np.empty((3, 3)), np.empty((3, 3))
    for j in range(k):
        _at_arc_length(view_points, view_params, b[j], qo)
        for i in range(m):
            _at_arc_length(view_points, view_params, b[j] - back[i], qb)
            _at_arc_length(view_points, view_params, b[j] + ahead[i], qf)
            _unit_chord(qo, qb, v_b)
            _unit_chord(qo, qf, v_f)
            for r in range(3):
                for c in range(3):
                    h[r, c] = u_b[i, r] * v_b[c] + u_f[i, r] * v_f[c]
            angle = fit_rotation(h, regularisation, fitted)
            for c in range(3):
                offset[c] = po[i, c] - qo[c]
            norm2 = 0.0
            for r in range(3):
                mapped = metric[r, 0] * offset[0] + metric[r, 1] * offset[1]
                mapped += metric[r, 2] * offset[2]
                norm2 += mapped * mapped
            costs[i, j] = translation * np.sqrt(norm2) + rotation * angle
    return costs
