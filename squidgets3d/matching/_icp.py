"""Rigid point-to-point ICP in 3D and the arc-length correspondence it induces.

When the stroke has no corners the paper aligns it to the curve by ICP, takes the closest
point pair as an anchor and runs an arc-length parameterisation from there, truncated by the
shorter curve. Here the anchor is robust: the arc-length map ``u = k s + delta`` (``k`` near 1)
is fitted to the closest-point parameters of all aligned stroke samples.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from squidgets3d.matching._rigid import kabsch

ICP_ITERATIONS = 20
# The first iterations are point-to-point (robust far away), then point-to-line Gauss-Newton
# (fast where point-to-point only creeps along the curve), damped for straight curves.
_POINT_TO_POINT = 2
_DAMPING = 1e-3
ICP_SAMPLES = 32
# Converged when no sample moves more than this share of the sample spacing.
_TOLERANCE = 1e-3
# Bounds of the arc-length ratio between matched curve and stroke.
SLOPE_RANGE = (0.6, 1.67)


class ArcMap(NamedTuple):
    """Correspondence ``u = slope * s + offset`` between stroke and view arc length [m]."""

    slope: float
    offset: float


def project_near(
    points: np.ndarray, vertices: np.ndarray, params: np.ndarray, nearest: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Project ``points (n, 3)`` onto the two polyline segments at their nearest vertices.

    Returns the projections ``(n, 3)``, their parameters ``(n,)`` interpolated in
    ``params (m,)`` (the polyline's arc-length parameters) and the unit directions ``(n, 3)``
    of the segments they lie on.
    """
    last = vertices.shape[0] - 1
    best_q = vertices[nearest]
    best_u = params[nearest]
    best_d = np.full(points.shape[0], np.inf)
    best_dir = np.zeros_like(points)
    for lo in (np.maximum(nearest - 1, 0), np.minimum(nearest, last - 1)):
        a = vertices[lo]
        ab = vertices[lo + 1] - a
        len2 = np.einsum("ij,ij->i", ab, ab)
        t = np.einsum("ij,ij->i", points - a, ab)
        t = np.clip(np.divide(t, len2, out=np.zeros_like(t), where=len2 > 0), 0.0, 1.0)
        q = a + t[:, None] * ab
        d = np.einsum("ij,ij->i", points - q, points - q)
        better = d < best_d
        best_q = np.where(better[:, None], q, best_q)
        best_u = np.where(better, params[lo] + t * (params[lo + 1] - params[lo]), best_u)
        best_d = np.where(better, d, best_d)
        unit = ab / np.sqrt(np.maximum(len2, 1e-300))[:, None]
        best_dir = np.where(better[:, None], unit, best_dir)
    return best_q, best_u, best_dir


def _point_to_line_step(
    moved: np.ndarray, closest: np.ndarray, tangent: np.ndarray, damping: float
) -> tuple[np.ndarray, np.ndarray]:
    """One Gauss-Newton step of point-to-line ICP: ``(R, t)`` reducing the distances of the
    points to the tangent lines at their closest points (sliding along the curve is free)."""
    centre = moved.mean(axis=0)
    x = moved - centre
    normal = np.eye(3)[None, :, :] - tangent[:, :, None] * tangent[:, None, :]
    # Residual r = N (x + w × x + t - q); Jacobian wrt (w, t) is N [-[x]x, I].
    skew = np.zeros((x.shape[0], 3, 3))
    skew[:, 0, 1], skew[:, 0, 2], skew[:, 1, 2] = -x[:, 2], x[:, 1], -x[:, 0]
    skew[:, 1, 0], skew[:, 2, 0], skew[:, 2, 1] = x[:, 2], -x[:, 1], x[:, 0]
    jac = np.concatenate([-skew, np.broadcast_to(np.eye(3), skew.shape)], axis=2)
    jac = normal @ jac
    residual = np.einsum("nij,nj->ni", normal, moved - closest)
    hessian = np.einsum("nki,nkj->ij", jac, jac)
    gradient = np.einsum("nki,nk->i", jac, residual)
    hessian[np.diag_indices(6)] += damping * (np.trace(hessian) / 6.0 + 1e-300)
    step = -np.linalg.solve(hessian, gradient)
    w, t = step[:3], step[3:]
    angle = float(np.linalg.norm(w))
    if angle > 0.0:
        k = np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]]) / angle
        rotation = np.eye(3) + np.sin(angle) * k + (1.0 - np.cos(angle)) * (k @ k)
    else:
        rotation = np.eye(3)
    return rotation, centre + t - rotation @ centre


def icp(
    source: np.ndarray, target: np.ndarray, params: np.ndarray, *, open_ends: bool,
    spacing: float, iterations: int = ICP_ITERATIONS,
) -> tuple[np.ndarray, np.ndarray, float, float]:
    """ICP of ``source (n, 3)`` onto the polyline ``target (m, 3)`` (parameters ``params``).

    ICP against the closest points on the (densely sampled) polyline (point-to-point, then
    point-to-line), started at the identity (strokes are drawn near what they mean). With
    ``open_ends``, pairs landing on an end of the target are left out (the stroke may run
    past the curve's end) unless fewer than three pairs would remain. Deterministic.

    Returns ``(u_start, u, rms_start, rms)``: the closest-point parameters ``(n,)`` [m] of the
    samples where they are and after alignment, and the RMS distances [m] to the polyline
    before and after.
    """
    target_sq = np.einsum("ij,ij->i", target, target)
    length = float(params[-1])
    nearest = np.argmin(target_sq[None, :] - 2.0 * source @ target.T, axis=1)
    closest, u_start, tangent = project_near(source, target, params, nearest)
    u = u_start
    rms_start = float(np.sqrt(np.mean(np.sum((source - closest) ** 2, axis=1))))
    moved = source
    for iteration in range(iterations):
        if iteration:
            nearest = np.argmin(target_sq[None, :] - 2.0 * moved @ target.T, axis=1)
            closest, u, tangent = project_near(moved, target, params, nearest)
        keep = slice(None)
        if open_ends:
            inner = (u > 1e-9 * length) & (u < length * (1.0 - 1e-9))
            if np.count_nonzero(inner) >= 3:
                keep = inner
        if iteration < _POINT_TO_POINT:
            step_r, step_t = kabsch(moved[keep], closest[keep])
        else:
            step_r, step_t = _point_to_line_step(
                moved[keep], closest[keep], tangent[keep], _DAMPING
            )
        new = moved @ step_r.T + step_t
        shift = float(np.max(np.abs(new - moved)))
        moved = new
        if shift < _TOLERANCE * spacing and iteration >= _POINT_TO_POINT:
            break
    if iterations == 0:
        return u_start, u_start, rms_start, rms_start
    nearest = np.argmin(target_sq[None, :] - 2.0 * moved @ target.T, axis=1)
    closest, u, _ = project_near(moved, target, params, nearest)
    rms = float(np.sqrt(np.mean(np.sum((moved - closest) ** 2, axis=1))))
    return u_start, u, rms_start, rms


def fit_arc_map(
    s: np.ndarray, u: np.ndarray, length: float, *, open_ends: bool, spacing: float
) -> tuple[float, ArcMap]:
    """Fit the arc-length map to closest-point parameters ``u (n,)`` of stroke samples ``s``.

    Returns ``(direction, map)``: direction ``+1`` when the stroke runs along the view,
    ``-1`` against it (then the map is for the reversed view, ``u' = length - u``).
    """
    valid = np.ones(s.shape[0], dtype=bool)
    if open_ends:
        valid = (u > 0.25 * spacing) & (u < length - 0.25 * spacing)
        if np.count_nonzero(valid) < 2:
            valid[:] = True
    sv, uv = s[valid], u[valid]
    ds = sv - sv.mean()
    var = float(ds @ ds)
    raw = float(ds @ (uv - uv.mean())) / var if var > 0 else 1.0
    direction = 1.0 if raw >= 0.0 else -1.0
    if direction < 0:
        uv = length - uv
    slope = float(np.clip(abs(raw), *SLOPE_RANGE))
    offset = float(np.median(uv - slope * sv))
    return direction, ArcMap(slope, offset)


def unwrap_closed(u: np.ndarray, period: float) -> np.ndarray:
    """Closed-curve parameters ``u`` [m] unwrapped along the stroke (steps in ``(-P/2, P/2]``)."""
    steps = np.diff(u)
    steps = steps - period * np.round(steps / period)
    return np.concatenate([u[:1], u[0] + np.cumsum(steps)])
