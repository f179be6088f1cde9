"""How a grabbed canvas moves with the hands holding it: similarity transforms.

A `Similarity` maps a world point x to `scale * rotation @ x + translation`. One hand
holding a canvas moves it rigidly: the hand's motion since the grab (`one_hand`). Two hands
scale it by the ratio of their distances (bounded so the canvas's sides stay within
`CANVAS_MIN_SIDE` and `CANVAS_MAX_SIDE`), turn it by the rotation that takes the old
inter-hand direction to the new one (the shortest turn: a roll about the inter-hand line
itself is not seen), and carry the point midway between the hands with them (`two_hands`).
A canvas and the bookmarks drawn on it move by the same transform (`Canvas.transformed`,
`Board.with_canvas_transformed`), so every point keeps its canvas coordinates (scaled by
`scale`: the share of the canvas's width and height stays the same).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from squidgets3d.errors import InputError

CANVAS_MIN_SIDE = 0.10  # [m] two hands never shrink a canvas's side below this
CANVAS_MAX_SIDE = 3.00  # [m] nor grow one beyond this
_ORTHONORMAL_TOL = 1e-9
_HANDS_APART = 1e-3  # [m] hands closer than this at the start give no direction to follow


@dataclass(frozen=True, eq=False)
class Similarity:
    """x -> scale * rotation @ x + translation: rotation (3, 3) proper orthonormal,
    translation (3,) [m], scale > 0."""

    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    translation: np.ndarray = field(default_factory=lambda: np.zeros(3))
    scale: float = 1.0

    def __post_init__(self) -> None:
        r = np.array(self.rotation, dtype=float)
        if r.shape != (3, 3) or not np.all(np.isfinite(r)):
            raise InputError(f"similarity: rotation must be a finite 3x3 matrix, got {r.shape}")
        if float(np.max(np.abs(r @ r.T - np.eye(3)))) > _ORTHONORMAL_TOL or np.linalg.det(r) <= 0.0:
            raise InputError("similarity: rotation must be orthonormal with determinant +1")
        t = np.array(self.translation, dtype=float).reshape(-1)
        if t.shape != (3,) or not np.all(np.isfinite(t)):
            raise InputError(f"similarity: translation must be 3 finite numbers, got {t!r}")
        s = float(self.scale)
        if not (np.isfinite(s) and s > 0.0):
            raise InputError(f"similarity: scale must be a finite number > 0, got {self.scale!r}")
        for name, value in (("rotation", r), ("translation", t)):
            value.setflags(write=False)
            object.__setattr__(self, name, value)
        object.__setattr__(self, "scale", s)

    def apply(self, points: npt.ArrayLike) -> np.ndarray:
        """(n, 3) [m] world points `points` (n, 3) transformed."""
        p = np.asarray(points, dtype=float).reshape(-1, 3)
        moved: np.ndarray = self.scale * p @ self.rotation.T + self.translation
        return moved

    def turn(self, vectors: npt.ArrayLike) -> np.ndarray:
        """(n, 3) directions `vectors` (n, 3) rotated (neither scaled nor moved)."""
        turned: np.ndarray = np.asarray(vectors, dtype=float).reshape(-1, 3) @ self.rotation.T
        return turned


def bounded_scale(size: tuple[float, float], factor: float) -> float:
    """`factor` limited so that both sides of a canvas of `size` (w, h) [m] stay within
    [CANVAS_MIN_SIDE, CANVAS_MAX_SIDE] (a side already outside may stay as it is: the
    limits never force a change)."""
    lo = min(1.0, CANVAS_MIN_SIDE / min(size))
    hi = max(1.0, CANVAS_MAX_SIDE / max(size))
    return float(np.clip(factor, lo, hi))


def one_hand(
    start_position: npt.ArrayLike,
    start_rotation: npt.ArrayLike,
    position: npt.ArrayLike,
    rotation: npt.ArrayLike,
) -> Similarity:
    """The rigid motion of a hand from pose (start_position (3,) [m], start_rotation
    (3, 3)) to (position, rotation): what a canvas held in that hand does."""
    r0, r = np.asarray(start_rotation, dtype=float), np.asarray(rotation, dtype=float)
    turn = r @ r0.T
    return Similarity(turn, np.asarray(position, dtype=float) - turn @ np.asarray(start_position))


def two_hands(
    start_a: npt.ArrayLike,
    start_b: npt.ArrayLike,
    a: npt.ArrayLike,
    b: npt.ArrayLike,
    size: tuple[float, float],
    normal: npt.ArrayLike,
) -> Similarity:
    """What two hands holding a canvas of `size` (w, h) [m] and `normal` (3,) do to it as
    they go from positions (start_a, start_b) to (a, b) [m]: scale by the ratio of their
    distances (`bounded_scale`), turn by the shortest rotation of the inter-hand direction,
    carry their midpoint. Unbounded, it takes start_a to a and start_b to b."""
    a0, b0 = np.asarray(start_a, dtype=float), np.asarray(start_b, dtype=float)
    a1, b1 = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    v0, v1 = b0 - a0, b1 - a1
    m0, m1 = (a0 + b0) / 2.0, (a1 + b1) / 2.0
    n0, n1 = float(np.linalg.norm(v0)), float(np.linalg.norm(v1))
    if n0 < _HANDS_APART or n1 < _HANDS_APART:  # no direction to follow: carry the midpoint
        return Similarity(np.eye(3), m1 - m0)
    turn = rotation_between(v0 / n0, v1 / n1, np.asarray(normal, dtype=float))
    scale = bounded_scale(size, n1 / n0)
    return Similarity(turn, m1 - scale * turn @ m0, scale)


def rotation_between(u: np.ndarray, v: np.ndarray, prefer: np.ndarray) -> np.ndarray:
    """(3, 3) the shortest rotation taking unit vector `u` to unit vector `v`; for opposite
    vectors, the half turn about `prefer` made perpendicular to `u` (a canvas's normal: the
    canvas turns in its plane), or about any perpendicular when `prefer` is along `u`."""
    axis = np.cross(u, v)
    c = float(np.clip(u @ v, -1.0, 1.0))
    if c > -1.0 + 1e-12:
        k = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
        rotation: np.ndarray = np.eye(3) + k + (k @ k) / (1.0 + c)
        return rotation
    p = prefer - float(prefer @ u) * u
    if float(np.linalg.norm(p)) < 1e-6:
        p = np.cross(u, [1.0, 0.0, 0.0] if abs(u[0]) < 0.9 else [0.0, 1.0, 0.0])
    p = p / np.linalg.norm(p)
    reflection: np.ndarray = 2.0 * np.outer(p, p) - np.eye(3)
    return reflection
