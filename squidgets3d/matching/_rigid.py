"""Rigid best fits (Kabsch in 3D) and rigid-transform helpers."""

from __future__ import annotations

import numpy as np

from squidgets3d.matching._score_kernels import fit_rotation

# Tie-breaker towards the identity when the fit is degenerate (straight or tiny point sets):
# a share of the covariance's size (Frobenius norm) added to its diagonal. It picks the
# smallest rotation among equally good ones; being isotropic it keeps the fit equivariant
# under rigid motions.
_REGULARISATION = 1e-6


def kabsch(
    source: np.ndarray, target: np.ndarray, weights: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Rotation ``R (3, 3)`` and translation ``t (3,)`` [m] minimising ``sum |R s + t - q|^2``.

    ``source`` and ``target`` are ``(n, 3)`` [m] corresponding points, ``weights`` ``(n,)``
    optional non-negative. Degenerate sets (one point, a straight line) get the smallest
    rotation that fits.
    """
    if weights is None:
        cs = source.mean(axis=0)
        ct = target.mean(axis=0)
        h = (source - cs).T @ (target - ct)
    else:
        w = weights / weights.sum()
        cs = w @ source
        ct = w @ target
        h = ((source - cs) * w[:, None]).T @ (target - ct)
    rotation = np.empty((3, 3))
    fit_rotation(np.array(h, dtype=np.float64), _REGULARISATION, rotation)  # h: a copy
    return rotation, ct - rotation @ cs


def rotation_angle(rotation: np.ndarray) -> np.ndarray | float:
    """Angle [rad] of rotation matrices ``(..., 3, 3)``, in ``[0, pi]``."""
    trace = rotation.trace(axis1=-2, axis2=-1)
    angle: np.ndarray | float = np.arccos(np.minimum(np.maximum((trace - 1.0) * 0.5, -1.0), 1.0))
    return angle


def homogeneous(rotation: np.ndarray, translation: np.ndarray) -> np.ndarray:
    """The ``(4, 4)`` transform ``[[R, t], [0, 1]]``."""
    transform = np.eye(4)
    transform[:3, :3] = rotation
    transform[:3, 3] = translation
    return transform


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross products of ``(..., 3)`` vectors (faster than ``np.cross`` on small arrays)."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    out[..., 1] = a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2]
    out[..., 2] = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return out
