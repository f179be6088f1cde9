"""Mouse samples lifted into 3D: pure functions over the camera's rays (no window, no GL).

A 2D cursor position becomes a ray from the eye through that pixel (`ViewFrame.ray`, the
same frustum MuJoCo renders and `mujoco.mjv_select` casts with). The 3D sample is the surface
point the ray hits on the character when there is one; off the character it is where the
ray crosses the view-facing plane (normal: the camera's forward axis) through an anchor:
the last surface hit of the stroke, else the nearest point of the curve nearest to the
stroke, so a stroke drawn beside an outline follows that outline's depth.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from squidgets3d.errors import InputError

_MIN_DEPTH = 1e-3  # [m] an anchor closer than this to the eye plane is no plane to lift onto


def _unit(v: npt.ArrayLike, what: str) -> np.ndarray:
    a = np.asarray(v, dtype=float)
    n = float(np.linalg.norm(a))
    if a.shape != (3,) or not np.isfinite(n) or n < 1e-12:
        raise InputError(f"{what}: expected a non-zero finite 3-vector, got {v!r}")
    unit: np.ndarray = a / n
    return unit


@dataclass(frozen=True, eq=False)
class ViewFrame:
    """A perspective camera as MuJoCo renders it (`mjvGLCamera` after averaging the eyes).

    eye (3,) [m]; forward, up (3,) unit, orthogonal; the frustum at distance `near` [m]
    spans `bottom`..`top` vertically and `aspect` * (top - bottom) horizontally around
    `center` (all [m] on the near plane); aspect = viewport width / height.
    """

    eye: np.ndarray
    forward: np.ndarray
    up: np.ndarray
    near: float
    bottom: float
    top: float
    aspect: float
    center: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "eye", np.asarray(self.eye, dtype=float).reshape(3))
        forward = _unit(self.forward, "forward")
        up = _unit(self.up, "up")
        up = _unit(up - forward * float(forward @ up), "up (orthogonal to forward)")
        object.__setattr__(self, "forward", forward)
        object.__setattr__(self, "up", up)
        if not (self.near > 0 and self.top > self.bottom and self.aspect > 0):
            raise InputError(
                f"view frame: need near > 0, top > bottom, aspect > 0; got near={self.near}, "
                f"bottom={self.bottom}, top={self.top}, aspect={self.aspect}"
            )

    @property
    def right(self) -> np.ndarray:
        """(3,) unit: the screen's +x direction in the world."""
        return np.cross(self.forward, self.up)

    def ray(self, relx: float, rely: float) -> tuple[np.ndarray, np.ndarray]:
        """(origin, unit direction) of the ray through the viewport point (relx, rely):
        fractions of the width from the left and of the height from the bottom."""
        height = self.top - self.bottom
        x = self.center + (relx - 0.5) * self.aspect * height
        y = self.bottom + rely * height
        direction = self.forward * self.near + self.right * x + self.up * y
        return self.eye.copy(), direction / np.linalg.norm(direction)

    def project(self, points: npt.ArrayLike) -> np.ndarray:
        """(n, 2) viewport fractions (relx, rely) of world points (n, 3) in front of the eye:
        the inverse of `ray` (nan for points behind the eye)."""
        p = np.asarray(points, dtype=float).reshape(-1, 3) - self.eye
        depth = p @ self.forward
        with np.errstate(divide="ignore", invalid="ignore"):
            scale = np.where(depth > 0, self.near / depth, np.nan)
        x, y = (p @ self.right) * scale, (p @ self.up) * scale
        height = self.top - self.bottom
        return np.column_stack(
            [(x - self.center) / (self.aspect * height) + 0.5, (y - self.bottom) / height]
        )


def on_view_plane(
    origin: npt.ArrayLike, direction: npt.ArrayLike, forward: npt.ArrayLike, anchor: npt.ArrayLike
) -> np.ndarray:
    """(3,) [m] where the ray (origin, direction) crosses the plane through `anchor` facing
    the camera (normal `forward`). An anchor behind or at the eye raises InputError."""
    o, d = np.asarray(origin, dtype=float), _unit(direction, "direction")
    f, a = _unit(forward, "forward"), np.asarray(anchor, dtype=float)
    depth = float((a - o) @ f)
    along = float(d @ f)
    if depth < _MIN_DEPTH or along <= 1e-9:
        raise InputError(
            f"view plane: the anchor must be in front of the eye and the ray point forward "
            f"(anchor depth {depth:.3g} m, ray . forward {along:.3g})"
        )
    point: np.ndarray = o + d * (depth / along)
    return point


def nearest_to_ray(
    origin: npt.ArrayLike, direction: npt.ArrayLike, points: npt.ArrayLike
) -> np.ndarray | None:
    """(3,) the row of points (n, 3) seen closest to the ray: smallest angle between the ray
    and the direction from `origin` to the point; None when no point is in front."""
    p = np.asarray(points, dtype=float).reshape(-1, 3)
    if p.shape[0] == 0:
        return None
    o, d = np.asarray(origin, dtype=float), _unit(direction, "direction")
    rel = p - o
    depth = rel @ d
    front = depth > _MIN_DEPTH
    if not np.any(front):
        return None
    off = np.linalg.norm(rel[front] - np.outer(depth[front], d), axis=1) / depth[front]
    nearest: np.ndarray = p[front][int(np.argmin(off))].copy()
    return nearest


def lift_sample(
    origin: npt.ArrayLike,
    direction: npt.ArrayLike,
    forward: npt.ArrayLike,
    *,
    hit: npt.ArrayLike | None,
    anchor: npt.ArrayLike,
) -> np.ndarray:
    """(3,) [m] the 3D sample for one cursor ray: the surface `hit` when there is one (the
    ray's first point on the character), else the ray on the view plane through `anchor`."""
    if hit is not None:
        return np.asarray(hit, dtype=float).reshape(3).copy()
    return on_view_plane(origin, direction, forward, anchor)


def nearest_curve(
    origin: npt.ArrayLike, direction: npt.ArrayLike, curves: Sequence[np.ndarray]
) -> int | None:
    """Index of the curve (each (n_i, 3)) with a point seen closest to the ray; None when no
    curve has a point in front of the eye."""
    best, best_off = None, np.inf
    o, d = np.asarray(origin, dtype=float), _unit(direction, "direction")
    for i, points in enumerate(curves):
        p = nearest_to_ray(o, d, points)
        if p is None:
            continue
        rel = p - o
        depth = float(rel @ d)
        off = float(np.linalg.norm(rel - depth * d)) / depth
        if off < best_off:
            best, best_off = i, off
    return best


class StrokeLifter:
    """Lifts the samples of one stroke at a time. A sample on the character is the surface
    point; off it, the sample lies on the view plane through the stroke's last surface hit,
    or, before any hit, through the point of one curve (the curve nearest to the stroke's
    first ray off the character, kept for the whole stroke) nearest to this sample's ray, so
    a stroke drawn beside an outline follows that outline's depth; with no curve in front,
    through `fallback` (the camera's look-at point)."""

    def __init__(self) -> None:
        self.last_hit: np.ndarray | None = None
        self.curve: np.ndarray | None = None

    def begin(self) -> None:
        """A new stroke: forget the previous one's depth."""
        self.last_hit, self.curve = None, None

    def lift(
        self,
        view: ViewFrame,
        relx: float,
        rely: float,
        *,
        hit: np.ndarray | None,
        curves: Sequence[np.ndarray],
        fallback: np.ndarray,
    ) -> np.ndarray:
        """(3,) the sample at viewport point (relx, rely); see the class docstring."""
        origin, direction = view.ray(relx, rely)
        if hit is not None:
            self.last_hit = np.asarray(hit, dtype=float).copy()
            return self.last_hit.copy()
        anchor = self.last_hit
        if anchor is None:
            if self.curve is None:
                index = nearest_curve(origin, direction, curves)
                self.curve = None if index is None else np.asarray(curves[index], dtype=float)
            if self.curve is not None:
                anchor = nearest_to_ray(origin, direction, self.curve)
        if anchor is None or float((anchor - view.eye) @ view.forward) < _MIN_DEPTH:
            anchor = np.asarray(fallback, dtype=float)
        return lift_sample(origin, direction, view.forward, hit=None, anchor=anchor)
