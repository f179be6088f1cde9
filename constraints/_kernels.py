"""Compiled kernels of the constraint rows the solve evaluates at every trial pose.

The arrays are tiny (a few bodies, a few geom pairs): numpy's per-call overhead was the
cost (a planted pair of feet took ~0.1 ms per evaluation, most of it in 3-vector calls).
Readable scalar loops, no fast-math; one file and constants as arguments, so numba's
on-disk cache is rebuilt only when this file changes. Each kernel is tested against the
plain numpy evaluation of its definition (tests/constraints/test_constraint_kernels.py).
"""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True)
def _rotation_log(r: np.ndarray, out: np.ndarray) -> None:
    """Rotation vector of the 3 x 3 rotation `r` into `out` (3,), angle in [0, pi]: the
    unit quaternion (Shepperd's method: from its largest component), w >= 0, then
    `2 atan2(|v|, w) v / |v|` (`2 v` for |v| < 1e-12, as `_so3.rotation_log`)."""
    trace = r[0, 0] + r[1, 1] + r[2, 2]
    if trace > 0.0:
        s = 0.5 / math.sqrt(trace + 1.0)
        w = 0.25 / s
        x = (r[2, 1] - r[1, 2]) * s
        y = (r[0, 2] - r[2, 0]) * s
        z = (r[1, 0] - r[0, 1]) * s
    elif r[0, 0] > r[1, 1] and r[0, 0] > r[2, 2]:
        s = 2.0 * math.sqrt(1.0 + r[0, 0] - r[1, 1] - r[2, 2])
        w = (r[2, 1] - r[1, 2]) / s
        x = 0.25 * s
        y = (r[0, 1] + r[1, 0]) / s
        z = (r[0, 2] + r[2, 0]) / s
    elif r[1, 1] > r[2, 2]:
        s = 2.0 * math.sqrt(1.0 + r[1, 1] - r[0, 0] - r[2, 2])
        w = (r[0, 2] - r[2, 0]) / s
        x = (r[0, 1] + r[1, 0]) / s
        y = 0.25 * s
        z = (r[1, 2] + r[2, 1]) / s
    else:
        s = 2.0 * math.sqrt(1.0 + r[2, 2] - r[0, 0] - r[1, 1])
        w = (r[1, 0] - r[0, 1]) / s
        x = (r[0, 2] + r[2, 0]) / s
        y = (r[1, 2] + r[2, 1]) / s
        z = 0.25 * s
    norm = math.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / norm, x / norm, y / norm, z / norm
    if w < 0.0:
        w, x, y, z = -w, -x, -y, -z
    v = math.sqrt(x * x + y * y + z * z)
    scale = 2.0 if v < 1e-12 else 2.0 * math.atan2(v, w) / v
    out[0], out[1], out[2] = scale * x, scale * y, scale * z


@numba.njit(cache=True)
def _left_jacobian_inverse(phi: np.ndarray, out: np.ndarray) -> None:
    """Inverse left Jacobian of SO(3) at `phi` (3,) into `out` (3, 3):
    `I - K/2 + c K^2`, K = skew(phi), c = 1/t^2 - (1 + cos t) / (2 t sin t) (1/12 near 0)."""
    theta = math.sqrt(phi[0] * phi[0] + phi[1] * phi[1] + phi[2] * phi[2])
    if theta < 1e-6:
        c = 1.0 / 12.0
    else:
        c = 1.0 / theta**2 - (1.0 + math.cos(theta)) / (2.0 * theta * math.sin(theta))
    k = np.zeros((3, 3))
    k[0, 1], k[0, 2] = -phi[2], phi[1]
    k[1, 0], k[1, 2] = phi[2], -phi[0]
    k[2, 0], k[2, 1] = -phi[1], phi[0]
    for i in range(3):
        for j in range(3):
            kk = k[i, 0] * k[0, j] + k[i, 1] * k[1, j] + k[i, 2] * k[2, j]
            out[i, j] = (1.0 if i == j else 0.0) - 0.5 * k[i, j] + c * kk


@numba.njit(cache=True)
def planted_residuals(
    xpos: np.ndarray,
    xmat: np.ndarray,
    body_ids: np.ndarray,
    ref_pos: np.ndarray,
    ref_rot: np.ndarray,
    residual: np.ndarray,
    jinv: np.ndarray,
) -> None:
    """Planted-contact rows of each body b_i: `residual[6i:6i+3]` = xpos[b] - ref_pos[i],
    `residual[6i+3:6i+6]` = log(R_b ref_rot[i]'), and `jinv[i]` (3, 3) the inverse left
    Jacobian there (what maps the body's angular-velocity rows to the log's rows).

    xpos: (nbody, 3); xmat: (nbody, 9) MuJoCo's row-major rotations; ref_rot: (b, 3, 3)."""
    rel = np.empty((3, 3))
    phi = np.empty(3)
    for i in range(body_ids.shape[0]):
        b = body_ids[i]
        for r in range(3):
            for c in range(3):
                acc = 0.0
                for k in range(3):
                    acc += xmat[b, 3 * r + k] * ref_rot[i, c, k]
                rel[r, c] = acc
        _rotation_log(rel, phi)
        for r in range(3):
            residual[6 * i + r] = xpos[b, r] - ref_pos[i, r]
            residual[6 * i + 3 + r] = phi[r]
        _left_jacobian_inverse(phi, jinv[i])


@numba.njit(cache=True)
def near_pairs(
    geom_xpos: np.ndarray,
    geom_xmat: np.ndarray,
    geoms: np.ndarray,
    obstacles: np.ndarray,
    plane: np.ndarray,
    rbound: np.ndarray,
    activation: float,
    near: np.ndarray,
) -> None:
    """Which (geom, obstacle) pairs may be within `activation` [m] (into `near` (p,)):
    against a plane, the geom's height above it minus its bounding radius; else the
    centres' distance minus both bounding radii (`NonPenetration._near`)."""
    for p in range(geoms.shape[0]):
        g, o = geoms[p], obstacles[p]
        dx = geom_xpos[g, 0] - geom_xpos[o, 0]
        dy = geom_xpos[g, 1] - geom_xpos[o, 1]
        dz = geom_xpos[g, 2] - geom_xpos[o, 2]
        if plane[p]:
            height = dx * geom_xmat[o, 2] + dy * geom_xmat[o, 5] + dz * geom_xmat[o, 8]
            near[p] = height - rbound[g] < activation
        else:
            gap = math.sqrt(dx * dx + dy * dy + dz * dz) - rbound[g] - rbound[o]
            near[p] = gap < activation


def warm_up() -> None:
    """Call every kernel once on tiny arrays of the types the constraints pass (numba
    compiles on first use: seconds with a cold cache); `squidgets3d.solve.warm_up` runs it."""
    xpos, xmat = np.zeros((2, 3)), np.tile(np.eye(3).reshape(1, 9), (2, 1))
    ids = np.array([1], dtype=np.int64)
    residual, jinv = np.empty(6), np.empty((1, 3, 3))
    planted_residuals(xpos, xmat, ids, np.zeros((1, 3)), np.eye(3)[None], residual, jinv)
    near = np.zeros(1, dtype=np.bool_)
    for plane in (True, False):
        near_pairs(xpos, xmat, ids, ids - 1, np.array([plane]), np.ones(2), 0.05, near)
