"""Rigid point-to-point ICP in 3D and the arc-length correspondence it induces.

When the stroke has no corners the paper aligns it to the curve by ICP, takes the closest
point pair as an anchor and runs an arc-length parameterisation from there, truncated by the
shorter curve. Here the anchor is robust: the arc-length map ``u = k s + delta`` (``k`` near 1)
is fitted to the closest-point parameters of all aligned stroke samples.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from squidgets3d.matching._rigid import kabsch, rotation_angle

# A fixed number of iterations (no early stop): the result is then a continuous function of
# the input, which keeps matching invariant to rigid motions beyond rounding.
ICP_ITERATIONS = 8
# The first iterations are point-to-point (robust far away), then point-to-line Gauss-Newton
# (fast where point-to-point only creeps along the curve), damped for straight curves.
_POINT_TO_POINT = 2
_DAMPING = 1e-3
# Point-to-line steps are stretched by this factor: sliding along a curve converges
# linearly (about 0.6 per step) as only the curvature constrains it.
_OVER_RELAXATION = 1.4
ICP_SAMPLES = 32
# Bounds of the arc-length ratio between matched curve and stroke.
SLOPE_RANGE = (0.6, 1.67)
_SLOPES = np.array([0.65, 0.8, 1.0, 1.25, 1.55])


class IcpResult(NamedTuple):
    """ICP outcome: closest-point parameters before (``u_start``) and after (``u``) [m], RMS
    distances before and after [m], and the rotation ``angle`` [rad] of the alignment."""

    u_start: np.ndarray
    u: np.ndarray
    rms_start: float
    rms: float
    angle: float


class ArcMap(NamedTuple):
    """Correspondence ``u = slope * s + offset`` between stroke and view arc length [m]."""

    slope: float
    offset: float


class _Polyline(NamedTuple):
    """A target polyline with its segments precomputed for repeated projections."""

    vertices: np.ndarray
    squared: np.ndarray
    params: np.ndarray
    starts: np.ndarray
    steps: np.ndarray
    step2: np.ndarray
    units: np.ndarray
    dparams: np.ndarray


def _polyline(vertices: np.ndarray, params: np.ndarray) -> _Polyline:
    steps = np.diff(vertices, axis=0)
    step2 = np.einsum("ij,ij->i", steps, steps)
    # Tangents at the vertices (central differences), blended along each segment: a tangent
    # field without jumps at the vertices keeps ICP a continuous function of its input.
    ends = np.concatenate(
        [
            vertices[1:2] - vertices[:1],
            vertices[2:] - vertices[:-2],
            vertices[-1:] - vertices[-2:-1],
        ]
    )
    units = ends / np.sqrt(np.maximum(np.einsum("ij,ij->i", ends, ends), 1e-300))[:, None]
    return _Polyline(
        vertices,
        np.einsum("ij,ij->i", vertices, vertices),
        params,
        vertices[:-1],
        steps,
        step2,
        units,
        np.diff(params),
    )


def _project(points: np.ndarray, line: _Polyline) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Closest points on the two segments at each point's nearest vertex: ``(q, u, tangent)``
    with ``u`` the polyline parameters and ``tangent`` the (blended) unit tangent there."""
    nearest = np.argmin(line.squared[None, :] - 2.0 * points @ line.vertices.T, axis=1)
    last = line.starts.shape[0] - 1
    lo = np.stack([np.maximum(nearest - 1, 0), np.minimum(nearest, last)])  # (2, n)
    rel = points[None] - line.starts[lo]
    t = np.einsum("kni,kni->kn", rel, line.steps[lo])
    t = np.clip(
        np.divide(t, line.step2[lo], out=np.zeros_like(t), where=line.step2[lo] > 0), 0.0, 1.0
    )
    diff = rel - t[..., None] * line.steps[lo]
    pick = np.argmin(np.einsum("kni,kni->kn", diff, diff), axis=0)
    cols = np.arange(points.shape[0])
    seg = lo[pick, cols]
    tp = t[pick, cols]
    closest = line.starts[seg] + tp[:, None] * line.steps[seg]
    tangent = (1.0 - tp)[:, None] * line.units[seg] + tp[:, None] * line.units[seg + 1]
    tangent /= np.sqrt(np.maximum(np.einsum("ij,ij->i", tangent, tangent), 1e-300))[:, None]
    return closest, line.params[seg] + tp * line.dparams[seg], tangent


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[:, _YZX] * b[:, _ZXY] - a[:, _ZXY] * b[:, _YZX]


_YZX = np.array([1, 2, 0])
_ZXY = np.array([2, 0, 1])


def _point_to_line_step(
    moved: np.ndarray, closest: np.ndarray, tangent: np.ndarray, weights: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """One damped Gauss-Newton step of point-to-line ICP: ``(R, t)`` reducing the distances of
    the points to the tangent lines at their closest points (sliding along them is free).

    Each point gives two rows, along two unit normals of its tangent (the first towards the
    point), scaled by the square root of its weight; the rotation is about the centroid.
    """
    centre = moved.mean(axis=0)
    x = moved - centre
    offset = moved - closest
    away = offset - tangent * np.einsum("ij,ij->i", offset, tangent)[:, None]
    size = np.sqrt(np.einsum("ij,ij->i", away, away))
    # Where a point sits on its line any normal does: the direction away from the centroid
    # (frame-independent), else the tangent's x-y swap.
    radial = x - tangent * np.einsum("ij,ij->i", x, tangent)[:, None]
    swap = _cross(tangent, tangent[:, _YZX] + np.array([0.0, 0.0, 1e-3]))
    radial_ok = np.einsum("ij,ij->i", radial, radial) > 1e-24
    fallback = np.where(radial_ok[:, None], radial, swap)
    first = np.where((size > 1e-12)[:, None], away, fallback)
    first /= np.sqrt(np.einsum("ij,ij->i", first, first))[:, None]
    second = _cross(tangent, first)
    normals = np.concatenate([first, second])
    root = np.sqrt(np.concatenate([weights, weights]))
    jac = np.concatenate([_cross(np.concatenate([x, x]), normals), normals], axis=1)
    jac *= root[:, None]
    residual = np.einsum("ij,ij->i", np.concatenate([offset, offset]), normals) * root
    hessian = jac.T @ jac
    hessian[_DIAGONAL] += _DAMPING * (np.trace(hessian) / 6.0 + 1e-300)
    step = -np.linalg.solve(hessian, jac.T @ residual) * _OVER_RELAXATION
    w, t = step[:3], step[3:]
    angle = float(np.sqrt(w @ w))
    if angle > 0.0:
        k = np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]]) / angle
        rotation = np.eye(3) + np.sin(angle) * k + (1.0 - np.cos(angle)) * (k @ k)
    else:
        rotation = np.eye(3)
    return rotation, centre + t - rotation @ centre


_DIAGONAL = np.diag_indices(6)


def _end_weights(u: np.ndarray, length: float, spacing: float) -> np.ndarray:
    """Pair weights fading to 0 over ``spacing`` at the ends of an open target (all 1 when
    fewer than three pairs would be left)."""
    weights = np.clip(u / spacing, 0.0, 1.0) * np.clip((length - u) / spacing, 0.0, 1.0)
    return weights if weights.sum() >= 3.0 else np.ones_like(u)


def icp(
    source: np.ndarray,
    target: np.ndarray,
    params: np.ndarray,
    *,
    open_ends: bool,
    spacing: float,
    iterations: int = ICP_ITERATIONS,
) -> IcpResult:
    """ICP of ``source (n, 3)`` onto the polyline ``target (m, 3)`` (parameters ``params``).

    ICP against the closest points on the (densely sampled) polyline (point-to-point, then
    point-to-line), started at the identity (strokes are drawn near what they mean). With
    ``open_ends``, pairs landing on an end of the target fade out over one sample spacing
    (the stroke may run past the curve's end; fading keeps the result continuous).
    Deterministic.

    Returns the closest-point parameters ``(n,)`` [m] of the samples where they are and after
    alignment, the RMS distances [m] to the polyline before and after, and the angle [rad] of
    the alignment.
    """
    line = _polyline(target, params)
    length = float(params[-1])
    closest, u_start, tangent = _project(source, line)
    u = u_start
    rms_start = float(np.sqrt(np.mean(np.sum((source - closest) ** 2, axis=1))))
    moved = source
    ones = np.ones(source.shape[0])
    for iteration in range(iterations):
        if iteration:
            closest, u, tangent = _project(moved, line)
        weights = _end_weights(u, length, spacing) if open_ends else ones
        if iteration < _POINT_TO_POINT:
            step_r, step_t = kabsch(moved, closest, weights)
        else:
            step_r, step_t = _point_to_line_step(moved, closest, tangent, weights)
        moved = moved @ step_r.T + step_t
    if iterations == 0:
        return IcpResult(u_start, u_start, rms_start, rms_start, 0.0)
    closest, u, _ = _project(moved, line)
    rms = float(np.sqrt(np.mean(np.sum((moved - closest) ** 2, axis=1))))
    rotation, _ = kabsch(source, moved)
    return IcpResult(u_start, u, rms_start, rms, float(rotation_angle(rotation)))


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
    offsets = np.median(residual, axis=1)
    spread = np.median(np.abs(residual - offsets[:, None]), axis=1)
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
