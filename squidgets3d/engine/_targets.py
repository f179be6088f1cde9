"""From a match to solve targets: which curve vertices move, and where to.

The solve (`squidgets3d.solve`) moves curve *vertices* (point indices) onto targets, while a
match pairs arc-length positions along the curve with stroke points. Each vertex inside the
matched stretch of the curve is moved by the stroke-minus-curve displacement interpolated
at its arc length, so a corner of the curve stays a corner; when no vertex lies inside the
stretch (a short stroke or a click on a long segment), the vertex nearest to it is moved by
the displacement at the nearer end.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from squidgets3d.errors import InputError


def arc_lengths(world: np.ndarray, closed: bool) -> tuple[np.ndarray, float]:
    """(k,) [m] arc length of each vertex of polyline `world` (k, 3), and the total length."""
    pts = np.vstack([world, world[:1]]) if closed else world
    cum = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
    return cum[: world.shape[0]], float(cum[-1])


def vertex_targets(
    world: npt.ArrayLike,
    closed: bool,
    curve_params: npt.ArrayLike,
    curve_points: npt.ArrayLike,
    stroke_points: npt.ArrayLike,
) -> tuple[np.ndarray, np.ndarray]:
    """Vertex indices (v,) and their targets (v, 3) [m] for one match.

    world: (k, 3) [m] the curve's vertices now; curve_params: (c,) [m] matched arc lengths
    (monotone, possibly decreasing, wrapping once on closed curves); curve_points and
    stroke_points: (c, 3) [m] the matched pairs. Deterministic; v >= 1.
    """
    w = np.asarray(world, dtype=float)
    c = np.asarray(curve_params, dtype=float).reshape(-1)
    cp = np.asarray(curve_points, dtype=float)
    sp = np.asarray(stroke_points, dtype=float)
    if w.ndim != 2 or w.shape[1] != 3 or w.shape[0] < 1:
        raise InputError(f"curve vertices: expected (k, 3) with k >= 1, got {w.shape}")
    if c.size < 1 or cp.shape != (c.size, 3) or sp.shape != (c.size, 3):
        raise InputError(
            f"match: expected (c,) params and (c, 3) points, got {c.shape}, {cp.shape}, {sp.shape}"
        )
    s, length = arc_lengths(w, closed)
    if closed and length > 0:
        c = np.unwrap(c, period=length)  # one monotone run even across the seam
    if c[-1] < c[0]:
        c, cp, sp = c[::-1], cp[::-1], sp[::-1]
    disp = sp - cp
    lo, hi = float(c[0]), float(c[-1])
    cand = np.concatenate([s, s + length, s - length]) if closed and length > 0 else s
    inside = np.flatnonzero((cand >= lo - 1e-9) & (cand <= hi + 1e-9))
    if inside.size == 0:
        mid = 0.5 * (lo + hi)
        inside = np.array([int(np.argmin(np.abs(cand - mid)))])
    at = cand[inside]
    index = inside % w.shape[0]
    index, first = np.unique(index, return_index=True)
    at = at[first]
    d = np.column_stack([np.interp(at, c, disp[:, i]) for i in range(3)])
    return index.astype(np.intp), w[index] + d
