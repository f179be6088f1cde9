"""Compiled kernels of ``_icp.icp_many``: the whole ICP of the stroke onto one target after
another, as plain loops (the arrays are tiny: numpy's per-call overhead was the cost).

Scalar loops throughout, the small products and the 6 x 6 solve by hand: numba's array
expressions, ``@`` and ``np.linalg`` (but the 3 x 3 SVD) would double the compile time.
One file and constants as arguments: numba's on-disk cache is rebuilt only when this file
changes (not the files of what it calls or reads). Each target is aligned on its own, from
its own arrays, so a target's result cannot depend on its batch. No fast-math.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def _vertex_tangents(columns: np.ndarray) -> np.ndarray:
    """Unit tangents ``(3, m)`` at the vertices ``columns (3, m)``: central differences,
    one-sided at the ends, zero where the neighbours coincide."""
    m = columns.shape[1]
    units = np.zeros((3, m))
    for j in range(m):
        ahead, behind = min(j + 1, m - 1), max(j - 1, 0)
        norm2 = 0.0
        for c in range(3):
            units[c, j] = columns[c, ahead] - columns[c, behind]
            norm2 += units[c, j] * units[c, j]
        if norm2 > 0.0:
            for c in range(3):
                units[c, j] /= np.sqrt(norm2)
    return units


@numba.njit(cache=True)
def _nearest_vertex(x: float, y: float, z: float, columns: np.ndarray, d2: np.ndarray) -> int:
    """The vertex (column of ``columns``) nearest to ``(x, y, z)``, the first of equally near
    ones (like ``argmin``); ``d2`` a buffer of ``m``."""
    for j in range(d2.shape[0]):  # a pass of its own: it vectorises
        dx, dy, dz = x - columns[0, j], y - columns[1, j], z - columns[2, j]
        d2[j] = dx * dx + dy * dy + dz * dz
    nearest = 0
    for j in range(1, d2.shape[0]):
        if d2[j] < d2[nearest]:
            nearest = j
    return nearest


@numba.njit(cache=True)
def _project(
    moved: np.ndarray,
    columns: np.ndarray,
    params: np.ndarray,
    units: np.ndarray,
    closest: np.ndarray,
    u: np.ndarray,
    tangent: np.ndarray,
) -> None:
    """Closest points (into ``closest``) on the two segments at each point's nearest vertex,
    their parameters (``u``) and the unit tangents there (``tangent``), blended between the
    vertex tangents along the segment: no jumps at the vertices."""
    m = columns.shape[1]
    d2 = np.empty(m)
    for i in range(moved.shape[0]):
        p = (moved[i, 0], moved[i, 1], moved[i, 2])
        nearest = _nearest_vertex(p[0], p[1], p[2], columns, d2)
        # The segment ahead of the vertex, then the one behind; the nearer wins (ties: ahead).
        best, seg, along = np.inf, 0, 0.0
        for start in (max(min(nearest, m - 2), 0), max(nearest - 1, 0)):
            end = min(start + 1, m - 1)  # a one-vertex target: a segment of length 0
            step = (columns[0, end] - columns[0, start], columns[1, end] - columns[1, start],
                    columns[2, end] - columns[2, start])  # fmt: skip
            rel = (p[0] - columns[0, start], p[1] - columns[1, start], p[2] - columns[2, start])
            step2 = step[0] * step[0] + step[1] * step[1] + step[2] * step[2]
            a = 0.0
            if step2 > 0.0:
                a = (rel[0] * step[0] + rel[1] * step[1] + rel[2] * step[2]) / step2
                a = min(max(a, 0.0), 1.0)
            off = (rel[0] - a * step[0], rel[1] - a * step[1], rel[2] - a * step[2])
            dist2 = off[0] * off[0] + off[1] * off[1] + off[2] * off[2]
            if dist2 < best:
                best, seg, along = dist2, start, a
                for c in range(3):
                    closest[i, c] = p[c] - off[c]
        end = min(seg + 1, m - 1)
        u[i] = params[seg] + along * (params[end] - params[seg])
        norm2 = 0.0
        for c in range(3):
            tangent[i, c] = (1.0 - along) * units[c, seg] + along * units[c, end]
            norm2 += tangent[i, c] * tangent[i, c]
        for c in range(3):
            tangent[i, c] = tangent[i, c] / np.sqrt(norm2) if norm2 > 0.0 else 0.0


@numba.njit(cache=True)
def _end_weights(
    u: np.ndarray, length: float, spacing: float, open_end: bool, weights: np.ndarray
) -> None:
    """Pair weights fading to 0 over one spacing at the ends of an open target (all 1 for a
    closed one, and where fewer than three pairs would be left)."""
    total = 0.0
    for i in range(u.shape[0]):
        head = min(max(u[i] / spacing, 0.0), 1.0)
        tail = min(max((length - u[i]) / spacing, 0.0), 1.0)
        weights[i] = head * tail
        total += weights[i]
    if not open_end or total < 3.0:
        weights[:] = 1.0


@numba.njit(cache=True)
def _det3(a: np.ndarray) -> float:
    det: float = (
        a[0, 0] * (a[1, 1] * a[2, 2] - a[1, 2] * a[2, 1])
        - a[0, 1] * (a[1, 0] * a[2, 2] - a[1, 2] * a[2, 0])
        + a[0, 2] * (a[1, 0] * a[2, 1] - a[1, 1] * a[2, 0])
    )
    return det


@numba.njit(cache=True)
def _kabsch(
    source: np.ndarray,
    target: np.ndarray,
    weights: np.ndarray,
    tie_breaker: float,
    rotation: np.ndarray,
    shift: np.ndarray,
) -> None:
    """Weighted Kabsch (into ``rotation``, ``shift``): the rigid motion moving ``source`` onto
    ``target``; ``tie_breaker`` is ``_rigid``'s (towards the identity if degenerate)."""
    n = source.shape[0]
    total = 0.0
    for i in range(n):
        total += weights[i]
    cs, ct = np.zeros(3), np.zeros(3)
    for i in range(n):
        for c in range(3):
            cs[c] += weights[i] / total * source[i, c]
            ct[c] += weights[i] / total * target[i, c]
    h = np.zeros((3, 3))
    for i in range(n):
        for r in range(3):
            a = weights[i] / total * (source[i, r] - cs[r])
            for c in range(3):
                h[r, c] += a * (target[i, c] - ct[c])
    scale = 0.0  # Frobenius: invariant under rotations
    for r in range(3):
        for c in range(3):
            scale += h[r, c] * h[r, c]
    for r in range(3):
        h[r, r] += tie_breaker * np.sqrt(scale) + 1e-300
    left, _, right_t = np.linalg.svd(h)
    # R = V diag(1, 1, d) U^T with d = -1 where V U^T would be a reflection.
    flip = -1.0 if _det3(right_t) * _det3(left) < 0.0 else 1.0
    for r in range(3):
        for c in range(3):
            rotation[r, c] = right_t[0, r] * left[c, 0] + right_t[1, r] * left[c, 1]
            rotation[r, c] += flip * right_t[2, r] * left[c, 2]
    for r in range(3):
        shift[r] = ct[r]
        for c in range(3):
            shift[r] -= rotation[r, c] * cs[c]


@numba.njit(cache=True)
def _solve_spd(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a^-1 b`` for a symmetric positive definite ``a`` (Cholesky, overwriting ``a``)."""
    n = b.shape[0]
    for j in range(n):
        for k in range(j):
            a[j, j] -= a[j, k] * a[j, k]
        a[j, j] = np.sqrt(a[j, j])
        for i in range(j + 1, n):
            for k in range(j):
                a[i, j] -= a[i, k] * a[j, k]
            a[i, j] /= a[j, j]
    x = b.copy()
    for i in range(n):  # L y = b
        for k in range(i):
            x[i] -= a[i, k] * x[k]
        x[i] /= a[i, i]
    for i in range(n - 1, -1, -1):  # L^T x = y
        for k in range(i + 1, n):
            x[i] -= a[k, i] * x[k]
        x[i] /= a[i, i]
    return x


@numba.njit(cache=True)
def _point_to_line_step(
    moved: np.ndarray,
    closest: np.ndarray,
    tangent: np.ndarray,
    weights: np.ndarray,
    damping: float,
    relaxation: float,
    rotation: np.ndarray,
    shift: np.ndarray,
) -> None:
    """One damped Gauss-Newton step of point-to-line ICP, stretched by ``relaxation`` (into
    ``rotation``, ``shift``): reducing the weighted squared distances of the points to the
    tangent lines at their closest points.

    A point ``x`` (about the centroid) with tangent ``t`` has the Jacobian ``J = [-[x]_x, I]``
    and the projection ``N = I - t t^T`` across the tangent, so it adds ``J^T J - g g^T``
    with ``g = [x × t, t]`` to the normal equations and ``[x × d, d]`` to the gradient, ``d``
    its offset across the tangent.
    """
    n = moved.shape[0]
    centre = np.zeros(3)
    for i in range(n):
        for c in range(3):
            centre[c] += moved[i, c]
    for c in range(3):
        centre[c] /= n
    hessian, gradient, first = np.zeros((6, 6)), np.zeros(6), np.zeros(3)
    x, d, g = np.empty(3), np.empty(3), np.empty(6)
    wsum = 0.0
    for i in range(n):
        wi = weights[i]
        across = 0.0
        for c in range(3):
            x[c] = moved[i, c] - centre[c]
            d[c] = moved[i, c] - closest[i, c]
            across += d[c] * tangent[i, c]
        norm2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2]
        for r in range(3):
            d[r] -= across * tangent[i, r]
            g[3 + r] = tangent[i, r]
        for r in range(3):
            a, b = (r + 1) % 3, (r + 2) % 3  # cross products: (x × v)_r = x_a v_b - x_b v_a
            g[r] = x[a] * g[3 + b] - x[b] * g[3 + a]
            gradient[r] += wi * (x[a] * d[b] - x[b] * d[a])
            gradient[3 + r] += wi * d[r]
            first[r] += wi * x[r]
            hessian[r, r] += wi * norm2  # the rotation block of J^T J: |x|^2 I - x x^T
            for c in range(3):
                hessian[r, c] -= wi * x[r] * x[c]
        for r in range(6):
            for c in range(6):
                hessian[r, c] -= wi * g[r] * g[c]
        wsum += wi
    # The rest of J^T J: [first]_x above the diagonal, its transpose below, wsum I.
    for r in range(3):
        a, b = (r + 1) % 3, (r + 2) % 3
        hessian[r, 3 + a] -= first[b]
        hessian[r, 3 + b] += first[a]
        hessian[3 + a, r] -= first[b]
        hessian[3 + b, r] += first[a]
        hessian[3 + r, 3 + r] += wsum
    # Damping relative to the problem's scale (invariant under rigid motions); the matrix is
    # then positive definite (a sum of J^T N J, N a projection, plus the damping).
    lift = damping * np.trace(hessian) / 6.0 + 1e-300
    for r in range(6):
        hessian[r, r] += lift
    step = _solve_spd(hessian, gradient)
    # The rotation by the vector step[:3] about the centroid (Rodrigues: for the unit axis a,
    # cos I + sin [a]_x + (1 - cos) a a^T).
    for r in range(6):
        step[r] *= -relaxation
    angle = np.sqrt(step[0] * step[0] + step[1] * step[1] + step[2] * step[2])
    axis = np.zeros(3)
    for c in range(3):
        axis[c] = step[c] / angle if angle > 0.0 else 0.0
    cos, sin = np.cos(angle), np.sin(angle)
    for r in range(3):
        for c in range(3):
            rotation[r, c] = (1.0 - cos) * axis[r] * axis[c]
        a, b = (r + 1) % 3, (r + 2) % 3
        rotation[r, r] += cos
        rotation[r, a] -= sin * axis[b]
        rotation[r, b] += sin * axis[a]
    for r in range(3):
        shift[r] = centre[r] + step[3 + r]
        for c in range(3):
            shift[r] -= rotation[r, c] * centre[c]


@numba.njit(cache=True)
def _move(points: np.ndarray, rotation: np.ndarray, shift: np.ndarray) -> None:
    """``points`` rigidly moved in place: ``R p + t``."""
    for i in range(points.shape[0]):
        x, y, z = points[i, 0], points[i, 1], points[i, 2]
        for r in range(3):
            points[i, r] = rotation[r, 0] * x + rotation[r, 1] * y + rotation[r, 2] * z + shift[r]


@numba.njit(cache=True)
def _rms(a: np.ndarray, b: np.ndarray) -> float:
    total = 0.0
    for i in range(a.shape[0]):
        for c in range(3):
            total += (a[i, c] - b[i, c]) ** 2
    rms: float = np.sqrt(total / a.shape[0])
    return rms


@numba.njit(cache=True)
def icp_batch(
    source: np.ndarray,
    points: np.ndarray,
    params: np.ndarray,
    offsets: np.ndarray,
    open_ends: np.ndarray,
    spacings: np.ndarray,
    iterations: int,
    to_point: int,
    damping: float,
    relaxation: float,
    tie_breaker: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """ICP of ``source (n, 3)`` onto each target ``k``, the rows ``offsets[k]:offsets[k + 1]``
    of ``points (., 3)`` and ``params``: ``to_point`` point-to-point steps, then point-to-line
    ones (``damping``, ``relaxation``), ``iterations`` in all. Returns the parameters before
    and after, ``u_start`` and ``u`` ``(K, n)``, and ``(K, 3)`` the rms before and after and
    the rotation angle of the fit (Kabsch of the source onto its moved copy)."""
    count, n = offsets.shape[0] - 1, source.shape[0]
    u_start, u, stats = np.empty((count, n)), np.empty((count, n)), np.empty((count, 3))
    moved, closest, tangent = np.empty((n, 3)), np.empty((n, 3)), np.zeros((n, 3))
    weights, uniform = np.empty(n), np.ones(n)
    rotation, shift = np.empty((3, 3)), np.empty(3)
    for k in range(count):
        m = offsets[k + 1] - offsets[k]
        columns = np.empty((3, m))
        for j in range(m):
            for c in range(3):
                columns[c, j] = points[offsets[k] + j, c]
        vparams = params[offsets[k] : offsets[k + 1]]
        units = _vertex_tangents(columns)
        for i in range(n):
            for c in range(3):
                moved[i, c] = source[i, c]
        _project(moved, columns, vparams, units, closest, u_start[k], tangent)
        stats[k, 0] = _rms(moved, closest)
        for i in range(n):
            u[k, i] = u_start[k, i]
        for iteration in range(iterations):
            to_line = iteration >= to_point
            if iteration:
                _project(moved, columns, vparams, units, closest, u[k], tangent)
            _end_weights(u[k], vparams[-1], spacings[k], open_ends[k], weights)
            if to_line:
                _point_to_line_step(
                    moved, closest, tangent, weights, damping, relaxation, rotation, shift
                )
            else:
                _kabsch(moved, closest, weights, tie_breaker, rotation, shift)
            _move(moved, rotation, shift)
        _project(moved, columns, vparams, units, closest, u[k], tangent)
        stats[k, 1] = _rms(moved, closest)
        _kabsch(source, moved, uniform, tie_breaker, rotation, shift)
        cosine = (rotation[0, 0] + rotation[1, 1] + rotation[2, 2] - 1.0) * 0.5
        stats[k, 2] = np.arccos(min(max(cosine, -1.0), 1.0))
    return u_start, u, stats
