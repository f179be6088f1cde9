"""Small SO(3) helpers: the rotation log and the inverse of its left Jacobian."""

from __future__ import annotations

import math

import mujoco
import numpy as np


def rotation_log(rotation: np.ndarray) -> np.ndarray:
    """Rotation vector (3,) [rad] of a rotation matrix (3, 3), angle in [0, pi]."""
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(rotation, dtype=float).reshape(9))
    if quat[0] < 0.0:
        quat = -quat
    vec = quat[1:]
    s = float(np.linalg.norm(vec))
    if s < 1e-12:
        return 2.0 * vec
    return vec * (2.0 * math.atan2(s, float(quat[0])) / s)


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def left_jacobian_inverse(phi: np.ndarray) -> np.ndarray:
    """Inverse left Jacobian (3, 3) of SO(3) at rotation vector `phi` (3,) [rad].

    If `R = exp(phi) R0` and the world angular velocity of R is `w`, then `dphi/dt = J^-1 w`.
    """
    theta = float(np.linalg.norm(phi))
    k = _skew(phi)
    if theta < 1e-6:
        coef = 1.0 / 12.0
    else:
        coef = 1.0 / theta**2 - (1.0 + math.cos(theta)) / (2.0 * theta * math.sin(theta))
    inverse: np.ndarray = np.eye(3) - 0.5 * k + coef * (k @ k)
    return inverse


def orthonormal_complement(axis: np.ndarray) -> np.ndarray:
    """(2, 3) rows: two unit vectors perpendicular to `axis` and to each other."""
    a = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    helper = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    b1 = np.cross(a, helper)
    b1 /= np.linalg.norm(b1)
    return np.stack([b1, np.cross(a, b1)])
