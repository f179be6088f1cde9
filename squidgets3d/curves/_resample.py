"""Resampling many polylines at once to about a given spacing (one vectorised pass).

`squidgets3d.polyline.resample_to_spacing` does this for one polyline; abstraction curves
resample a hundred small chains for every new eye, so here they go through a single
`np.interp` call per coordinate instead of a hundred validated calls.
"""

from __future__ import annotations

import numpy as np


def resample_batch(
    points: list[np.ndarray], values: list[np.ndarray], closed: list[bool], spacing: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Resample polylines `points[i] (m_i, 3)` [m] evenly by arc length, about `spacing` apart.

    `values[i] (m_i, c)` are interpolated along with the points (offset directions). Open
    polylines keep both ends (at least 2 points); closed ones get at least 3 points and no
    repeated end. Returns `(points (N, 3), values (N, c), piece (N,))`, `piece` the input index
    of each output point, pieces in input order.
    """
    if not points:
        return (
            np.zeros((0, 3)),
            np.zeros((0, values[0].shape[1] if values else 3)),
            np.zeros(0, int),
        )
    pts, vals, ids = [], [], []
    for i, (p, v, c) in enumerate(zip(points, values, closed, strict=True)):
        if c:
            p, v = np.vstack([p, p[:1]]), np.vstack([v, v[:1]])
        pts.append(p)
        vals.append(v)
        ids.append(np.full(p.shape[0], i, dtype=np.intp))
    P, V, piece = np.vstack(pts), np.vstack(vals), np.concatenate(ids)
    step = np.linalg.norm(np.diff(P, axis=0), axis=1)
    step[piece[1:] != piece[:-1]] = 0.0
    cum = np.concatenate([[0.0], np.cumsum(step)])
    count = len(points)
    starts = np.searchsorted(piece, np.arange(count))
    stops = np.append(starts[1:], piece.size) - 1
    base = cum[starts]
    length = cum[stops] - base
    is_closed = np.asarray(closed, dtype=bool)
    n_open = np.maximum(2, np.ceil(length / spacing - 1e-9).astype(int) + 1)
    n_closed = np.maximum(3, np.ceil(length / spacing - 1e-9).astype(int))
    n = np.where(is_closed, n_closed, n_open)
    n[length <= 0.0] = 0
    out_piece = np.repeat(np.arange(count), n)
    first = np.concatenate([[0], np.cumsum(n)[:-1]])
    k = np.arange(out_piece.size) - first[out_piece]
    denom = np.where(is_closed, n, n - 1)[out_piece].astype(float)
    s = length[out_piece] * k / np.maximum(denom, 1.0)
    big = float(cum[-1]) + 1.0
    xp = cum - base[piece] + piece * big
    q = s + out_piece * big
    out_points = np.column_stack([np.interp(q, xp, P[:, c]) for c in range(3)])
    out_values = np.column_stack([np.interp(q, xp, V[:, c]) for c in range(V.shape[1])])
    return out_points, out_values, out_piece
