"""Where a bookmark made without a stroke (the `bookmark_pose` action) goes on its canvas.

Its glyph is a short upright tick, `GLYPH_HEIGHT` tall, at the first free spot of a grid
laid over the canvas in reading order (top row first, left to right): free means at least
`GLYPH_CLEARANCE` in the plane from every bookmark and chain path already on the canvas, so
a stroke over one never lands on the other (`ON_CURVE`, 3 cm, is the stroke's reach). A
full canvas gets the spot farthest from everything (ties: the first in reading order).
Deterministic: the same canvas and marks give the same glyph, bit for bit.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from squidgets3d.bookmarks._canvas import Canvas

GLYPH_HEIGHT = 0.05  # [m] the tick's length, along the canvas's up
GLYPH_POINTS = 11  # points of the tick (5 mm apart)
GRID_SPACING = 0.10  # [m] between candidate spots: the hand-width ticks should keep apart
GLYPH_CLEARANCE = 0.04  # [m] in-plane distance to every mark for a spot to be free
EDGE = 0.03  # [m] candidate spots keep this far inside the rectangle


def glyph_at(canvas: Canvas, uv: npt.ArrayLike) -> np.ndarray:
    """(GLYPH_POINTS, 3) [m] world points of the tick centred at plane coordinates `uv`
    (2,) [m], bottom to top."""
    u, v = (float(x) for x in np.asarray(uv, dtype=float).reshape(2))
    heights = np.linspace(-GLYPH_HEIGHT / 2.0, GLYPH_HEIGHT / 2.0, GLYPH_POINTS)
    return canvas.from_plane(np.column_stack([np.full(GLYPH_POINTS, u), v + heights]))


def grid_spots(canvas: Canvas) -> np.ndarray:
    """(s, 2) [m] the candidate centres, in reading order (top row first, left to right)."""

    def axis(length: float) -> np.ndarray:
        room = max(length - 2.0 * EDGE, 0.0)
        n = int(np.floor(room / GRID_SPACING + 1e-9)) + 1
        return (np.arange(n) - (n - 1) / 2.0) * GRID_SPACING

    us = axis(canvas.size[0])
    vs = axis(canvas.size[1] - GLYPH_HEIGHT)[::-1]  # top first
    return np.array([[u, v] for v in vs for u in us])


def free_glyph(canvas: Canvas, marks: Sequence[npt.ArrayLike]) -> np.ndarray:
    """(GLYPH_POINTS, 3) [m] a new bookmark glyph on `canvas` clear of `marks` (each (k, 3)
    [m] world points: the canvas's bookmarks and chain paths), as the module says."""
    spots = grid_spots(canvas)
    shapes = [canvas.plane_coords(m)[0] for m in marks if np.asarray(m).size]
    if not shapes:
        return glyph_at(canvas, spots[0])
    clearance = np.min([_clearances(spots, shape) for shape in shapes], axis=0)
    free = np.nonzero(clearance >= GLYPH_CLEARANCE)[0]
    best = int(free[0]) if free.size else int(np.argmax(clearance))
    return glyph_at(canvas, spots[best])


def _clearances(spots: np.ndarray, polyline: np.ndarray) -> np.ndarray:
    """(s,) [m] the least in-plane distance between the glyph at each of `spots` (s, 2) (an
    upright segment GLYPH_HEIGHT long) and 2D `polyline` (m, 2): exact for segment pairs
    that do not cross, 0 for those that do."""
    half = GLYPH_HEIGHT / 2.0
    lo, hi = spots[:, None, :] - [0.0, half], spots[:, None, :] + [0.0, half]  # (s, 1, 2)
    if polyline.shape[0] == 1:
        a = b = polyline[None, :1]
    else:
        a, b = polyline[None, :-1], polyline[None, 1:]  # (1, m-1, 2)
    d = np.minimum.reduce(
        [
            _to_segments(lo, a, b),
            _to_segments(hi, a, b),
            _to_segments(a, lo, hi),
            _to_segments(b, lo, hi),
        ]
    )
    # an upright glyph crosses a segment when the segment spans its u and meets its v range
    du = b[..., 0] - a[..., 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (spots[:, None, 0] - a[..., 0]) / du
    v = a[..., 1] + t * (b[..., 1] - a[..., 1])
    crosses = (du != 0) & (t >= 0) & (t <= 1) & (v >= lo[..., 1]) & (v <= hi[..., 1])
    clearances: np.ndarray = np.min(np.where(crosses, 0.0, d), axis=1)
    return clearances


def _to_segments(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distances [m] of 2D points `p` to segments a-b, broadcast over the leading axes."""
    ab = b - a
    t = np.clip(np.sum((p - a) * ab, axis=-1) / np.maximum(np.sum(ab * ab, axis=-1), 1e-300), 0, 1)
    distances: np.ndarray = np.linalg.norm(p - (a + t[..., None] * ab), axis=-1)
    return distances
