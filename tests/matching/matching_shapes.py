"""Test curves without continuous symmetries (so a round trip has one right answer)."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from squidgets3d.polyline import arc_length_params, points_at_arc_length


def bent_curve(n: int = 200) -> np.ndarray:
    """A smooth 3D curve of varying curvature, about 0.6 m long."""
    t = np.linspace(0.0, 1.0, n)
    return np.c_[0.4 * t, 0.15 * np.sin(3.0 * t) + 0.1 * t**2, 0.08 * t**3 - 0.05 * t]


def conical_spiral(n: int = 200) -> np.ndarray:
    t = np.linspace(0.0, 3.0 * np.pi, n)
    r = 0.05 + 0.02 * t
    return np.c_[r * np.cos(t), r * np.sin(t), 0.02 * t] + np.array([0.6, 0.0, 0.0])


def zigzag() -> np.ndarray:
    """A 3D polyline with four sharp corners."""
    return np.array(
        [
            [0, 0, 0],
            [0.12, 0.1, 0.0],
            [0.22, -0.02, 0.05],
            [0.36, 0.1, 0.08],
            [0.5, 0.0, 0.02],
            [0.58, 0.12, 0.0],
        ]
    ) + np.array([0.0, 0.6, 0.0])


def blob(n: int = 240) -> np.ndarray:
    """A closed, non-circular loop (first point not repeated)."""
    t = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    r = 0.15 * (1.0 + 0.25 * np.cos(3.0 * t) + 0.1 * np.sin(2.0 * t))
    return np.c_[r * np.cos(t), r * np.sin(t), 0.03 * np.sin(t)] + np.array([-0.6, 0.0, 0.0])


def scene() -> tuple[list[np.ndarray], list[bool]]:
    return [bent_curve(), conical_spiral(), zigzag(), blob()], [False, False, False, True]


def part(curve: np.ndarray, closed: bool, start: float, end: float, count: int) -> np.ndarray:
    """Points evenly spread over the share ``[start, end]`` of the curve's length (wrapping
    for closed curves, where ``end`` may exceed 1)."""
    poly = np.vstack([curve, curve[:1]]) if closed else curve
    params = arc_length_params(poly)
    s = np.linspace(start, end, count) * params[-1]
    if closed:
        s = np.mod(s, params[-1])
    return points_at_arc_length(poly, s, params=params)


def small_motion(seed: int, angle_deg: float = 8.0, shift: float = 0.03) -> np.ndarray:
    """A 4x4 rigid motion turning by ``angle_deg`` about a random axis and moving ``shift`` m,
    about the scene's centre."""
    rng = np.random.default_rng(seed)
    axis = rng.normal(size=3)
    rotation = Rotation.from_rotvec(np.radians(angle_deg) * axis / np.linalg.norm(axis))
    direction = rng.normal(size=3)
    transform = np.eye(4)
    transform[:3, :3] = rotation.as_matrix()
    transform[:3, 3] = shift * direction / np.linalg.norm(direction)
    return transform


def apply(transform: np.ndarray, points: np.ndarray) -> np.ndarray:
    return points @ transform[:3, :3].T + transform[:3, 3]
