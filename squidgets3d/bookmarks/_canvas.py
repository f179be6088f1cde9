"""`Canvas`: a rectangle placed in the scene that bookmark strokes are drawn on.

A canvas groups bookmark curves and names the scene attributes they store (paper, section
"Bookmark canvases"). A stroke counts as drawn on a canvas when it lies close to its plane
and inside its rectangle (`Canvas.takes`); it is then projected onto the plane.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from squidgets3d.bookmarks._motion import Similarity
from squidgets3d.errors import InputError

if TYPE_CHECKING:
    from scenes import CanvasSpec

# A stroke is drawn on a canvas when its mean distance to the plane is at most this [m]
# (mid-air strokes err ~9 mm in depth, median; a hand drawing "on" a panel stays within a
# few cm of it) and at least ON_SHARE of its points fall inside the rectangle grown by
# MARGIN [m] on every side.
NEAR_DISTANCE = 0.08
MARGIN = 0.05
ON_SHARE = 0.8


# Rounding-level deviation of a normalised or orthogonalised vector (a few ulp of 1).
_ROUNDING = 1e-15


def _unit(value: npt.ArrayLike, what: str) -> np.ndarray:
    v = np.array(value, dtype=float).reshape(-1)
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise InputError(f"{what}: expected 3 finite numbers, got {value!r}")
    n = float(np.linalg.norm(v))
    if n < 1e-9:
        raise InputError(f"{what}: must not be the zero vector")
    # a unit vector already (to rounding: a normalised vector's norm is within a few ulp of 1)
    # is kept bit for bit, so a canvas rebuilt from its own fields, as with_visible and saved
    # sessions do, stays equal; anything further off is normalised
    return v if abs(n - 1.0) <= _ROUNDING else v / n


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class Canvas:
    """A rectangle `size` (width, height) [m] centred at `centre` [m], facing `normal`.

    `up` is orthogonalised against `normal`; `right = up x normal`, so a canvas whose
    normal faces the viewer has `right` to the viewer's right. `attributes` are attribute
    group or joint names of the scene: what its bookmarks store and restore. Hidden
    canvases take no strokes and their bookmarks are neither drawn nor selectable.
    """

    name: str
    centre: np.ndarray
    normal: np.ndarray
    up: np.ndarray
    size: tuple[float, float]
    attributes: tuple[str, ...]
    visible: bool = True

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise InputError(f"canvas name: expected a non-empty string, got {self.name!r}")
        where = f"canvas {self.name!r}"
        centre = np.array(self.centre, dtype=float).reshape(-1)
        if centre.shape != (3,) or not np.all(np.isfinite(centre)):
            raise InputError(f"{where}: centre must be 3 finite numbers, got {self.centre!r}")
        normal = _unit(self.normal, f"{where}: normal")
        up = np.array(self.up, dtype=float).reshape(-1)
        if up.shape != (3,) or not np.all(np.isfinite(up)):
            raise InputError(f"{where}: up must be 3 finite numbers, got {self.up!r}")
        if abs(float(up @ normal)) > _ROUNDING:  # orthogonal to rounding already: kept
            up = up - float(up @ normal) * normal
        if float(np.linalg.norm(up)) < 1e-6:
            raise InputError(f"{where}: up must not be parallel to the normal")
        up = _unit(up, f"{where}: up")
        size = tuple(float(s) for s in np.asarray(self.size, dtype=float).reshape(-1))
        if len(size) != 2 or not all(np.isfinite(s) and s > 0 for s in size):
            raise InputError(f"{where}: size must be (width, height) > 0 [m], got {self.size!r}")
        if (
            isinstance(self.attributes, str)
            or not self.attributes
            or not all(isinstance(a, str) and a for a in self.attributes)
        ):
            raise InputError(
                f"{where}: attributes must be non-empty names, got {self.attributes!r}"
            )
        object.__setattr__(self, "centre", _frozen(centre))
        object.__setattr__(self, "normal", _frozen(normal))
        object.__setattr__(self, "up", _frozen(up))
        object.__setattr__(self, "size", size)
        object.__setattr__(self, "attributes", tuple(self.attributes))
        object.__setattr__(self, "visible", bool(self.visible))

    @classmethod
    def from_spec(cls, spec: CanvasSpec) -> Canvas:
        """From a scene definition's `CanvasSpec`."""
        return cls(
            spec.name,
            np.asarray(spec.centre, dtype=float),
            np.asarray(spec.normal, dtype=float),
            np.asarray(spec.up, dtype=float),
            spec.size,
            tuple(spec.attributes),
        )

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Canvas):
            return NotImplemented
        return (
            (self.name, self.size, self.attributes, self.visible)
            == (other.name, other.size, other.attributes, other.visible)
            and np.array_equal(self.centre, other.centre)
            and np.array_equal(self.normal, other.normal)
            and np.array_equal(self.up, other.up)
        )

    # unhashable (array fields; == compares them): object's __hash__ is a method to mypy
    __hash__ = None  # type: ignore[assignment]

    @property
    def right(self) -> np.ndarray:
        """(3,) unit vector along the canvas width."""
        return np.cross(self.up, self.normal)

    def plane_coords(self, points: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """(n, 2) [m] (right, up) coordinates from the centre and (n,) signed distances [m]
        of `points` (n, 3) to the plane (positive on the side the normal points to)."""
        p = np.asarray(points, dtype=float).reshape(-1, 3) - self.centre
        return np.column_stack([p @ self.right, p @ self.up]), p @ self.normal

    def from_plane(self, uv: npt.ArrayLike) -> np.ndarray:
        """(n, 3) [m] world points of plane coordinates `uv` (n, 2)."""
        uv = np.asarray(uv, dtype=float).reshape(-1, 2)
        points: np.ndarray = self.centre + uv[:, :1] * self.right + uv[:, 1:] * self.up
        return points

    def project(self, points: npt.ArrayLike) -> np.ndarray:
        """(n, 3) [m] `points` projected orthogonally onto the plane."""
        return self.from_plane(self.plane_coords(points)[0])

    def takes(self, points: npt.ArrayLike) -> bool:
        """Whether a stroke (n, 3) [m] is drawn on this canvas (see the module constants)."""
        if not self.visible:
            return False
        uv, d = self.plane_coords(points)
        if uv.shape[0] == 0 or float(np.mean(np.abs(d))) > NEAR_DISTANCE:
            return False
        half = np.asarray(self.size) / 2.0 + MARGIN
        inside = np.all(np.abs(uv) <= half, axis=1)
        return float(np.mean(inside)) >= ON_SHARE

    def corners(self) -> np.ndarray:
        """(4, 3) [m] the rectangle's corners, counter-clockwise seen from the front."""
        w, h = self.size[0] / 2.0, self.size[1] / 2.0
        return self.from_plane([[-w, -h], [w, -h], [w, h], [-w, h]])

    def reaches(self, point: npt.ArrayLike) -> bool:
        """Whether a hand at `point` (3,) [m] is on this (visible) canvas, so squeezing
        grabs it: within NEAR_DISTANCE of the plane and inside the rectangle grown by
        MARGIN (the distances a stroke drawn on it keeps)."""
        if not self.visible:
            return False
        uv, d = self.plane_coords(point)
        half = np.asarray(self.size) / 2.0 + MARGIN
        return bool(abs(float(d[0])) <= NEAR_DISTANCE and np.all(np.abs(uv[0]) <= half))

    def transformed(self, motion: Similarity) -> Canvas:
        """This canvas moved, turned and scaled by `motion` (x -> s R x + t): the centre
        follows, normal and up turn, the size scales; a point keeps its canvas coordinates
        times s."""
        normal, up = motion.turn([self.normal, self.up])
        return Canvas(
            self.name,
            motion.apply(self.centre)[0],
            normal,
            up,
            (self.size[0] * motion.scale, self.size[1] * motion.scale),
            self.attributes,
            self.visible,
        )

    def moved(self, rotation: npt.ArrayLike, translation: npt.ArrayLike) -> Canvas:
        """This canvas under the rigid motion x -> rotation @ x + translation [m]."""
        return self.transformed(Similarity(np.asarray(rotation), np.asarray(translation)))

    def scaled(self, factor: float, about: npt.ArrayLike | None = None) -> Canvas:
        """This canvas scaled by `factor` > 0 about `about` (3,) [m] (default: its centre)."""
        o = self.centre if about is None else np.asarray(about, dtype=float).reshape(3)
        return self.transformed(Similarity(np.eye(3), o - float(factor) * o, float(factor)))

    def with_visible(self, visible: bool) -> Canvas:
        """This canvas, shown or hidden."""
        return Canvas(
            self.name, self.centre, self.normal, self.up, self.size, self.attributes, visible
        )


def canvas_at(
    name: str,
    eye: npt.ArrayLike,
    centre: npt.ArrayLike,
    attributes: tuple[str, ...],
    *,
    size: tuple[float, float] = (0.4, 0.3),
) -> Canvas:
    """A new canvas centred at `centre` [m] (where a hand is), facing the viewer at `eye`
    [m], upright (world z up; when the view is vertical, world y up instead)."""
    c = np.asarray(centre, dtype=float).reshape(3)
    view, up = _view_upright(
        eye, c, "new canvas: the hand is at the eye; cannot face a canvas to it"
    )
    return Canvas(name, c, -view, up, size, tuple(attributes))


def _view_upright(
    eye: npt.ArrayLike, towards: np.ndarray, coincident: str
) -> tuple[np.ndarray, np.ndarray]:
    """The unit view direction from `eye` to `towards` and the up of a canvas facing it
    (world z; world y when the view is vertical); InputError `coincident` if they meet."""
    view = towards - np.asarray(eye, dtype=float).reshape(3)
    if float(np.linalg.norm(view)) < 1e-6:
        raise InputError(coincident)
    view = view / np.linalg.norm(view)
    up = np.array([0.0, 0.0, 1.0]) if abs(view[2]) < 0.95 else np.array([0.0, 1.0, 0.0])
    return view, up


def canvas_facing(
    name: str,
    eye: npt.ArrayLike,
    target: npt.ArrayLike,
    attributes: tuple[str, ...],
    *,
    distance: float = 0.5,
    side: float = 0.35,
    size: tuple[float, float] = (0.4, 0.3),
) -> Canvas:
    """A new canvas for the viewer at `eye` [m] beside what they look at (`target` [m]).

    It stands `distance` [m] from the eye towards the target, moved `side` [m] to the
    viewer's right so it does not cover the target, facing the eye, upright (world z up;
    when the view is vertical, world y up instead).
    """
    e = np.asarray(eye, dtype=float).reshape(3)
    t = np.asarray(target, dtype=float).reshape(3)
    view, up = _view_upright(
        e, t, "new canvas: the eye is at the selected curve; cannot place a canvas"
    )
    right = np.cross(view, up)
    right /= np.linalg.norm(right)
    centre = e + distance * view + side * right
    return Canvas(name, centre, -view, up, size, tuple(attributes))
