"""Rigid ICP in 3D of the stroke onto several curves at once (batched over the curves).

Point-to-point steps first (robust far away), then damped point-to-line Gauss-Newton steps
(fast where point-to-point only creeps along a curve), started at the identity: strokes are
drawn near what they mean. A fixed number of iterations, tangents blended between vertices
and end pairs that fade out keep the result a continuous function of the input, so matching
stays invariant to rigid motions beyond rounding. Deterministic.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from squidgets3d.matching._rigid import rotation_angle, rotations_from_covariances

ICP_ITERATIONS = 5
_POINT_TO_POINT = 1
_DAMPING = 1e-3
# Point-to-line steps are stretched by this factor: sliding along a curve converges
# linearly (about 0.6 per step) as only the curvature constrains it.
_OVER_RELAXATION = 1.4
# Read-only identities (not rebuilt per step).
_EYE3 = np.eye(3)
_EYE3.flags.writeable = False
_EYE6 = np.eye(6)
_EYE6.flags.writeable = False


class IcpResult(NamedTuple):
    """ICP outcome for one curve: closest-point parameters before (``u_start``) and after
    (``u``) [m], RMS distances before and after [m], rotation ``angle`` [rad] of the fit."""

    u_start: np.ndarray
    u: np.ndarray
    rms_start: float
    rms: float
    angle: float


class _Targets(NamedTuple):
    """``K`` target polylines padded to one vertex count (the last vertex repeated), flattened
    over the targets for gathers (vertex ``j`` of target ``k`` at ``k M + j``, segment ``j``
    at ``k (M - 1) + j``)."""

    columns2: np.ndarray  # (K, 3, M) twice the vertices, transposed
    squared: np.ndarray  # (K, M) their squared norms, infinite for the padding
    vertices: np.ndarray  # (K M, 3)
    params: np.ndarray  # (K M,)
    steps: np.ndarray  # (K (M - 1), 3)
    inverse2: np.ndarray  # (K (M - 1),)
    unit_pairs: np.ndarray  # (K M - 1, 2, 3) the vertex tangents at each vertex and the next
    dparams: np.ndarray  # (K (M - 1),)
    last: np.ndarray  # (K, 1) index of each target's last real segment
    vertex_rows: np.ndarray  # (K, 1, 1) offsets k M
    segment_rows: np.ndarray  # (K, 1, 1) offsets k (M - 1)
    lengths: np.ndarray  # (K, 1) the targets' arc lengths


def _targets(polylines: list[tuple[np.ndarray, np.ndarray]]) -> _Targets:
    count = len(polylines)
    size = max(points.shape[0] for points, _ in polylines)
    vertices = np.empty((count, size, 3))
    params = np.empty((count, size))
    last = np.empty((count, 1), dtype=int)
    for k, (points, u) in enumerate(polylines):
        m = points.shape[0]
        vertices[k, :m], vertices[k, m:] = points, points[-1]
        params[k, :m], params[k, m:] = u, u[-1]
        last[k] = m - 2
    steps = np.diff(vertices, axis=1)
    step2 = np.einsum("kij,kij->ki", steps, steps)
    # Tangents at the vertices (central differences; padding repeats the end, which makes the
    # last one one-sided), blended along each segment: no jumps at the vertices.
    ends = np.concatenate([steps[:, :1], vertices[:, 2:] - vertices[:, :-2], steps[:, -1:]], axis=1)
    norm = np.sqrt(np.einsum("kij,kij->ki", ends, ends))
    units = np.divide(ends, norm[..., None], out=np.zeros_like(ends), where=norm[..., None] > 0)
    units = units.reshape(-1, 3)
    # The padding is never nearest: a matrix product's rounding may depend on where a column
    # sits (vectorised blocks and their tails), so its copies of the last vertex might not tie
    # with it, and a target's results would depend on the batch it is aligned in.
    squared = np.einsum("kij,kij->ki", vertices, vertices)
    for k, (points, _) in enumerate(polylines):
        squared[k, points.shape[0] :] = np.inf
    rows = np.arange(count)[:, None, None]
    # Twice the vertices: scaling by 2 is exact, so ``p @ (2 V)`` is ``2 (p @ V)`` bit for bit.
    return _Targets(
        np.swapaxes(vertices, 1, 2) * 2.0,
        squared,
        vertices.reshape(-1, 3),
        params.reshape(-1),
        steps.reshape(-1, 3),
        np.divide(1.0, step2, out=np.zeros_like(step2), where=step2 > 0).reshape(-1),
        np.stack([units[:-1], units[1:]], axis=1),
        np.diff(params, axis=1).reshape(-1),
        last,
        rows * size,
        rows * (size - 1),
        params[:, -1:],
    )


def _unit_clip(x: np.ndarray) -> np.ndarray:
    """``x`` clipped to ``[0, 1]`` in place (``np.clip``'s result, without its overhead)."""
    np.maximum(x, 0.0, out=x)
    return np.minimum(x, 1.0, out=x)


def _project(
    points: np.ndarray, t: _Targets, with_tangents: bool = True
) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """Closest points ``(K, n, 3)`` on the two segments at each point's nearest vertex, their
    parameters ``(K, n)`` and (``with_tangents``) the blended unit tangents there
    ``(K, n, 3)``."""
    d2 = points @ t.columns2
    np.subtract(t.squared[:, None, :], d2, out=d2)
    nearest = np.argmin(d2, axis=2)[:, None, :]  # never the padding (infinite squared norm)
    # Both candidate segments at once (K, 2, n): the one starting at the vertex ("ahead") and
    # the one ending at it.
    both = np.concatenate([np.minimum(nearest, t.last[..., None]), nearest - 1], axis=1)
    np.maximum(both, 0, out=both)
    vertex = both + t.vertex_rows
    segment = both + t.segment_rows
    rel = points[:, None] - t.vertices[vertex]
    step = t.steps[segment]
    along = _unit_clip(np.einsum("kaij,kaij->kai", rel, step) * t.inverse2[segment])
    offset = rel - along[..., None] * step
    dist2 = np.einsum("kaij,kaij->kai", offset, offset)
    use_b = dist2[:, 1] < dist2[:, 0]
    seg_vertex = np.where(use_b, vertex[:, 1], vertex[:, 0])
    seg = np.where(use_b, segment[:, 1], segment[:, 0])
    tp = np.where(use_b, along[:, 1], along[:, 0])
    closest = points - np.where(use_b[..., None], offset[:, 1], offset[:, 0])
    u = t.params[seg_vertex] + tp * t.dparams[seg]
    if not with_tangents:
        return closest, u, None
    pair = t.unit_pairs[seg_vertex]
    tangent = (1.0 - tp)[..., None] * pair[:, :, 0] + tp[..., None] * pair[:, :, 1]
    norm = np.sqrt(np.einsum("kij,kij->ki", tangent, tangent))[..., None]
    if norm.all():
        return closest, u, np.divide(tangent, norm, out=tangent)
    return closest, u, np.divide(tangent, norm, out=np.zeros_like(tangent), where=norm > 0)


def _kabsch(
    source: np.ndarray, target: np.ndarray, weights: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Batched weighted Kabsch: ``R (K, 3, 3)``, ``t (K, 3)`` moving source onto target."""
    w = weights / weights.sum(axis=1, keepdims=True)
    cs = np.einsum("kn,kni->ki", w, source)
    ct = np.einsum("kn,kni->ki", w, target)
    h = np.einsum("kn,kni,knj->kij", w, source - cs[:, None], target - ct[:, None])
    rotation = rotations_from_covariances(h)
    return rotation, ct - np.einsum("kij,kj->ki", rotation, cs)


# Flat positions in a (6, 6) matrix of the cross-product matrix [v]_x in the upper right
# block (entries -v2, v1, -v0, v2, -v1, v0 at (0,1), (0,2), (1,2), (1,0), (2,0), (2,1)) and
# of its negative in the lower left block.
_SKEW_ORDER = [2, 1, 0, 2, 1, 0]
_SKEW_SIGN = np.array([-1.0, 1.0, -1.0, 1.0, -1.0, 1.0])
_SKEW_SIGN.flags.writeable = False
_SKEW3 = [1, 2, 5, 3, 6, 7]
_UPPER_RIGHT = [4, 5, 11, 9, 15, 16]
_LOWER_LEFT = [19, 20, 26, 24, 30, 31]
_ROTATION_BLOCK = [0, 1, 2, 6, 7, 8, 12, 13, 14]
_SHIFT_BLOCK = [21, 22, 23, 27, 28, 29, 33, 34, 35]


def _skew(v: np.ndarray) -> np.ndarray:
    """Cross-product matrices ``(K, 3, 3)`` of ``v (K, 3)`` (negation and multiplying by 1
    are exact: the same entries as assigning them one by one)."""
    out = np.zeros((v.shape[0], 9))
    out[:, _SKEW3] = v[:, _SKEW_ORDER] * _SKEW_SIGN
    return out.reshape(-1, 3, 3)


def _point_to_line_step(
    moved: np.ndarray, closest: np.ndarray, tangent: np.ndarray, weights: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """One damped Gauss-Newton step of point-to-line ICP per target: ``(R, t)`` reducing the
    weighted squared distances of the points to the tangent lines at their closest points.

    A point ``x`` (about the centroid) with tangent ``t`` has the Jacobian ``J = [-[x]_x, I]``
    and the projection ``N = I - t t^T`` across the tangent, so it adds
    ``J^T J - g g^T`` with ``g = [x × t, t]`` to the normal equations and ``[x × d, d]`` to
    the gradient, ``d`` its offset across the tangent.
    """
    count, n = moved.shape[:2]
    centre = moved.sum(axis=1) / n  # ``mean``'s arithmetic
    offset = moved - closest
    # Side by side (K, n, 15): x, g = [x × t, t] and h = [x × d, d]; one weighted sum gives
    # the first moments of x and the gradient, one weighted outer product the second moments
    # of x and g (each entry the same sum over the points as on its own).
    z = np.empty((count, n, 15))
    x = z[..., :3]
    np.subtract(moved, centre[:, None], out=x)
    z[..., 6:9] = tangent
    np.subtract(
        offset, tangent * np.einsum("kij,kij->ki", offset, tangent)[..., None], out=z[..., 12:]
    )
    # Views (K, n, 2, 6) of [x × t, t] and [x × d, d] (splitting the last axis is a view).
    gh = z[..., 3:].reshape(count, n, 2, 6)
    pair = gh[..., 3:]
    xs = x[:, :, None]
    gh[..., 0] = xs[..., 1] * pair[..., 2] - xs[..., 2] * pair[..., 1]
    gh[..., 1] = xs[..., 2] * pair[..., 0] - xs[..., 0] * pair[..., 2]
    gh[..., 2] = xs[..., 0] * pair[..., 1] - xs[..., 1] * pair[..., 0]
    wsum = weights.sum(axis=1)
    sums = np.einsum("kn,kni->ki", weights, z)
    first = sums[:, :3]
    gradient = sums[:, 9:]
    moments = np.einsum("kn,kni,knj->kij", weights, z[..., :9], z[..., :9])
    second = moments[:, :3, :3]
    hessian = np.zeros((count, 36))
    hessian[:, _ROTATION_BLOCK] = (
        np.trace(second, axis1=1, axis2=2)[:, None, None] * _EYE3 - second
    ).reshape(count, 9)
    skew = first[:, _SKEW_ORDER] * _SKEW_SIGN
    hessian[:, _UPPER_RIGHT] = skew
    hessian[:, _LOWER_LEFT] = -skew
    hessian[:, _SHIFT_BLOCK] = (wsum[:, None, None] * _EYE3).reshape(count, 9)
    hessian = hessian.reshape(count, 6, 6)
    hessian -= moments[:, 3:, 3:]
    damping = _DAMPING * np.trace(hessian, axis1=1, axis2=2) / 6.0 + 1e-300
    hessian += damping[:, None, None] * _EYE6
    step = np.linalg.solve(hessian, gradient[..., None])[..., 0]
    step *= -_OVER_RELAXATION
    w, shift = step[:, :3], step[:, 3:]
    angle = np.sqrt(np.einsum("ki,ki->k", w, w))
    if angle.all():
        axis = w / angle[:, None]
    else:
        axis = np.divide(w, angle[:, None], out=np.zeros_like(w), where=angle[:, None] > 0)
    k = _skew(axis)
    rotation = (
        _EYE3 + np.sin(angle)[:, None, None] * k + (1.0 - np.cos(angle))[:, None, None] * (k @ k)
    )
    return rotation, centre + shift - np.einsum("kij,kj->ki", rotation, centre)


def _end_weights(
    u: np.ndarray, lengths: np.ndarray, spacings: np.ndarray, open_ends: np.ndarray
) -> np.ndarray:
    """Pair weights ``(K, n)`` fading to 0 over one spacing at the ends of open targets (all
    1 for closed ones, and where fewer than three pairs would be left)."""
    weights = _unit_clip(u / spacings) * _unit_clip((lengths - u) / spacings)
    keep = open_ends[:, None] & (weights.sum(axis=1, keepdims=True) >= 3.0)
    return np.where(keep, weights, 1.0)


def icp_many(
    source: np.ndarray,
    targets: list[tuple[np.ndarray, np.ndarray]],
    open_ends: list[bool],
    spacings: list[float],
    iterations: int = ICP_ITERATIONS,
) -> list[IcpResult]:
    """ICP of ``source (n, 3)`` onto each target polyline ``(points (m, 3), params (m,))``.

    ``open_ends[k]``: pairs landing on an end of open target ``k`` fade out over
    ``spacings[k]`` [m] (the stroke may run past the curve's end).
    """
    t = _targets(targets)
    count = len(targets)
    lengths = t.lengths
    spacing = np.array(spacings)[:, None]
    ends = np.array(open_ends, dtype=bool)
    moved = np.broadcast_to(source, (count, *source.shape)).copy()
    closest, u_start, tangent = _project(moved, t, _POINT_TO_POINT == 0)
    rms_start = np.sqrt(np.mean(np.sum((moved - closest) ** 2, axis=2), axis=1))
    u = u_start
    for iteration in range(iterations):
        if iteration:
            closest, u, tangent = _project(moved, t, iteration >= _POINT_TO_POINT)
        weights = _end_weights(u, lengths, spacing, ends)
        if iteration < _POINT_TO_POINT:
            rotation, shift = _kabsch(moved, closest, weights)
        else:
            rotation, shift = _point_to_line_step(moved, closest, tangent, weights)
        moved = np.einsum("kij,knj->kni", rotation, moved) + shift[:, None]
    closest, u, _ = _project(moved, t, False)
    rms = np.sqrt(np.mean(np.sum((moved - closest) ** 2, axis=2), axis=1))
    rotation, _ = _kabsch(np.broadcast_to(source, moved.shape), moved, np.ones(u.shape))
    angles = rotation_angle(rotation)
    return [
        IcpResult(u_start[k], u[k], float(rms_start[k]), float(rms[k]), float(angles[k]))
        for k in range(count)
    ]
