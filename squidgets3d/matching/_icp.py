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

from squidgets3d.matching._rigid import cross, rotation_angle, rotations_from_covariances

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
    """``K`` target polylines padded to one vertex count (the last vertex repeated)."""

    vertices: np.ndarray  # (K, M, 3)
    columns: np.ndarray  # (K, 3, M) the vertices transposed
    squared: np.ndarray  # (K, M) their squared norms, infinite for the padding
    params: np.ndarray  # (K, M)
    steps: np.ndarray  # (K, M - 1, 3)
    inverse2: np.ndarray  # (K, M - 1)
    units: np.ndarray  # (K, M, 3) vertex tangents
    dparams: np.ndarray  # (K, M - 1)
    last: np.ndarray  # (K, 1) index of each target's last real segment


def _targets(polylines: list[tuple[np.ndarray, np.ndarray]]) -> _Targets:
    size = max(points.shape[0] for points, _ in polylines)
    vertices = np.empty((len(polylines), size, 3))
    params = np.empty((len(polylines), size))
    last = np.empty((len(polylines), 1), dtype=int)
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
    # The padding is never nearest: a matrix product's rounding may depend on where a column
    # sits (vectorised blocks and their tails), so its copies of the last vertex might not tie
    # with it, and a target's results would depend on the batch it is aligned in.
    squared = np.einsum("kij,kij->ki", vertices, vertices)
    for k, (points, _) in enumerate(polylines):
        squared[k, points.shape[0] :] = np.inf
    return _Targets(
        vertices,
        np.swapaxes(vertices, 1, 2),
        squared,
        params,
        steps,
        np.divide(1.0, step2, out=np.zeros_like(step2), where=step2 > 0),
        units,
        np.diff(params, axis=1),
        last,
    )


def _unit_clip(x: np.ndarray) -> np.ndarray:
    """``x`` clipped to ``[0, 1]`` in place (``np.clip``'s result, without its overhead)."""
    np.maximum(x, 0.0, out=x)
    return np.minimum(x, 1.0, out=x)


def _project(points: np.ndarray, t: _Targets) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Closest points ``(K, n, 3)`` on the two segments at each point's nearest vertex, their
    parameters ``(K, n)`` and the blended unit tangents there ``(K, n, 3)``."""
    count, n = points.shape[:2]
    size = t.vertices.shape[1]
    d2 = t.squared[:, None, :] - 2.0 * points @ t.columns
    nearest = np.argmin(d2, axis=2)  # never the padding (its squared norm is infinite)
    # Both candidate segments at once: the one starting at the vertex ("ahead", first half)
    # and the one ending at it; gathered by flat index (vertex j of target k at k M + j,
    # segment j at k (M - 1) + j).
    rows = np.arange(count)[:, None]
    both = np.concatenate([np.minimum(nearest, t.last), np.maximum(nearest - 1, 0)], axis=1)
    vertex = both + rows * size
    segment = both + rows * (size - 1)
    rel = np.concatenate([points, points], axis=1) - t.vertices.reshape(-1, 3)[vertex]
    step = t.steps.reshape(-1, 3)[segment]
    along = _unit_clip(np.einsum("kij,kij->ki", rel, step) * t.inverse2.reshape(-1)[segment])
    offset = rel - along[..., None] * step
    dist2 = np.einsum("kij,kij->ki", offset, offset)
    use_b = dist2[:, n:] < dist2[:, :n]
    seg_vertex = np.where(use_b, vertex[:, n:], vertex[:, :n])
    seg = np.where(use_b, segment[:, n:], segment[:, :n])
    tp = np.where(use_b, along[:, n:], along[:, :n])
    closest = points - np.where(use_b[..., None], offset[:, n:], offset[:, :n])
    units = t.units.reshape(-1, 3)
    tangent = (1.0 - tp)[..., None] * units[seg_vertex] + tp[..., None] * units[seg_vertex + 1]
    norm = np.sqrt(np.einsum("kij,kij->ki", tangent, tangent))
    tangent = np.divide(
        tangent, norm[..., None], out=np.zeros_like(tangent), where=norm[..., None] > 0
    )
    return closest, t.params.reshape(-1)[seg_vertex] + tp * t.dparams.reshape(-1)[seg], tangent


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


def _skew(v: np.ndarray) -> np.ndarray:
    out = np.zeros((*v.shape, 3))
    out[..., 0, 1], out[..., 0, 2], out[..., 1, 2] = -v[..., 2], v[..., 1], -v[..., 0]
    out[..., 1, 0], out[..., 2, 0], out[..., 2, 1] = v[..., 2], -v[..., 1], v[..., 0]
    return out


def _point_to_line_step(
    moved: np.ndarray, closest: np.ndarray, tangent: np.ndarray, weights: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """One damped Gauss-Newton step of point-to-line ICP per target: ``(R, t)`` reducing the
    weighted squared distances of the points to the tangent lines at their closest points.

    A point ``x`` (about the centroid) with tangent ``t`` has the Jacobian ``J = [-[x]_x, I]``
    and the projection ``N = I - t t^T`` across the tangent, so it adds
    ``J^T N J = J^T J - g g^T`` with ``g = [x × t, t]`` to the normal equations and
    ``[x × d, d]`` to the gradient, ``d`` its offset across the tangent.
    """
    centre = moved.mean(axis=1)
    x = moved - centre[:, None]
    offset = moved - closest
    across = offset - tangent * np.einsum("kij,kij->ki", offset, tangent)[..., None]
    wsum = weights.sum(axis=1)
    first = np.einsum("kn,kni->ki", weights, x)
    second = np.einsum("kn,kni,knj->kij", weights, x, x)
    hessian = np.zeros((moved.shape[0], 6, 6))
    hessian[:, :3, :3] = np.trace(second, axis1=1, axis2=2)[:, None, None] * _EYE3 - second
    hessian[:, :3, 3:] = _skew(first)
    hessian[:, 3:, :3] = -hessian[:, :3, 3:]
    hessian[:, 3:, 3:] = wsum[:, None, None] * _EYE3
    g = np.concatenate([cross(x, tangent), tangent], axis=2)
    hessian -= np.einsum("kn,kni,knj->kij", weights, g, g)
    gradient = np.concatenate(
        [
            np.einsum("kn,kni->ki", weights, cross(x, across)),
            np.einsum("kn,kni->ki", weights, across),
        ],
        axis=1,
    )
    damping = _DAMPING * np.trace(hessian, axis1=1, axis2=2) / 6.0 + 1e-300
    hessian += damping[:, None, None] * _EYE6
    step = -np.linalg.solve(hessian, gradient[..., None])[..., 0] * _OVER_RELAXATION
    w, shift = step[:, :3], step[:, 3:]
    angle = np.sqrt(np.einsum("ki,ki->k", w, w))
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
    lengths = t.params[:, -1:]
    spacing = np.array(spacings)[:, None]
    ends = np.array(open_ends, dtype=bool)
    moved = np.broadcast_to(source, (count, *source.shape)).copy()
    closest, u_start, tangent = _project(moved, t)
    rms_start = np.sqrt(np.mean(np.sum((moved - closest) ** 2, axis=2), axis=1))
    u = u_start
    for iteration in range(iterations):
        if iteration:
            closest, u, tangent = _project(moved, t)
        weights = _end_weights(u, lengths, spacing, ends)
        if iteration < _POINT_TO_POINT:
            rotation, shift = _kabsch(moved, closest, weights)
        else:
            rotation, shift = _point_to_line_step(moved, closest, tangent, weights)
        moved = np.einsum("kij,knj->kni", rotation, moved) + shift[:, None]
    closest, u, _ = _project(moved, t)
    rms = np.sqrt(np.mean(np.sum((moved - closest) ** 2, axis=2), axis=1))
    rotation, _ = _kabsch(np.broadcast_to(source, moved.shape), moved, np.ones(u.shape))
    angles = rotation_angle(rotation)
    return [
        IcpResult(u_start[k], u[k], float(rms_start[k]), float(rms[k]), float(angles[k]))
        for k in range(count)
    ]
