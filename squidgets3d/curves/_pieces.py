"""From feature segments to visible, resampled pieces: each on one geom, in its body's frame.

Pipeline: chain each feature kind's segments through their shared nodes, split the
silhouette of a capsule or cylinder where it passes between its side and its ends,
resample every chain to about `spacing` (all in one vectorised pass), test every sample for
visibility from the eye (one batch of rays) and keep the visible runs. A run of a closed
chain that is visible all round stays closed; a partly hidden loop's run may wrap around.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from squidgets3d.curves._chain import chain_segments, split_chain
from squidgets3d.curves._features import Segments
from squidgets3d.curves._resample import resample_batch
from squidgets3d.curves._surfaces import Surfaces

VisibilityTest = Callable[[np.ndarray], np.ndarray]  # (n, 3) world test points -> (n,) bool


@dataclass(frozen=True, eq=False)
class Pieces:
    """Visible runs of feature points. Samples `(n,)`: `local (n, 3)` [m] in the frame of
    `body (n,)`, `world (n, 3)` [m]. Run r is samples `order[start[r]:start[r + 1]]`, on geom
    `geom[r]` (index into `Surfaces.geoms`), surface part `part[r]`, feature `kind[r]`
    (index into the kinds given), `closed[r]`, `length[r]` [m]."""

    local: np.ndarray
    world: np.ndarray
    body: np.ndarray
    order: np.ndarray
    start: np.ndarray
    geom: np.ndarray
    part: np.ndarray
    kind: np.ndarray
    closed: np.ndarray
    length: np.ndarray

    @property
    def count(self) -> int:
        return int(self.geom.size)

    def indices(self, run: int) -> np.ndarray:
        return self.order[self.start[run] : self.start[run + 1]]


def visible_pieces(
    segments: list[Segments],
    split_parts: list[bool],
    surfaces: Surfaces,
    xpos: np.ndarray,
    xmat: np.ndarray,
    visible: VisibilityTest,
    spacing: float,
    shadowed: tuple[int, int] | None = None,
) -> Pieces:
    """The visible runs of every feature kind (`segments[k]` for kind k), deterministic.

    `shadowed = (k, j)`: samples of kind k running along a visible sample of kind j on the same
    geom (closer than spacing / 2, tangents within 25 degrees) are dropped: a crease right
    next to a silhouette (the two edges of the axe's 3 mm blade) is one drawn line.
    """
    points, offsets, closed, geoms, parts, kinds = [], [], [], [], [], []
    for kind, (segs, split) in enumerate(zip(segments, split_parts, strict=True)):
        if segs.count == 0:
            continue
        face_geom = surfaces.face_geom[segs.face]
        labels = surfaces.face_part[segs.face].astype(np.intp)
        for chain in chain_segments(segs.keys):
            for piece in split_chain(chain, labels) if split else [chain]:
                points.append(segs.points[piece.point_segments, piece.point_ends])
                offsets.append(segs.offsets[piece.point_segments, piece.point_ends])
                closed.append(piece.closed)
                geoms.append(int(face_geom[piece.segments[0]]))
                parts.append(int(labels[piece.segments[0]]) if split else 0)
                kinds.append(kind)
    if not points:
        return _empty()
    local, offset, which = resample_batch(points, offsets, closed, spacing)
    geom_of = np.asarray(geoms, dtype=np.intp)[which]
    body = surfaces.geom_body[geom_of]
    rot = xmat[body].reshape(-1, 3, 3)
    world = xpos[body] + np.einsum("nij,nj->ni", rot, local)
    world_offset = np.einsum("nij,nj->ni", rot, offset)
    world_offset /= np.maximum(np.linalg.norm(world_offset, axis=1, keepdims=True), 1e-300)
    seen = visible(world + surfaces.geom_margin[geom_of][:, None] * world_offset)
    if shadowed is not None:
        kind_of = np.asarray(kinds, dtype=np.intp)[which]
        seen &= ~_along(world, which, geom_of, kind_of, seen, shadowed, 0.5 * spacing)
    return _runs(local, world, body, which, seen, closed, geoms, parts, kinds)


def _along(
    world: np.ndarray,
    which: np.ndarray,
    geom_of: np.ndarray,
    kind_of: np.ndarray,
    seen: np.ndarray,
    kinds: tuple[int, int],
    distance: float,
) -> np.ndarray:
    """(n,) bool: samples of kind `kinds[0]` running along a seen sample of kind `kinds[1]`."""
    out = np.zeros(which.size, dtype=bool)
    mine = np.flatnonzero((kind_of == kinds[0]) & seen)
    if mine.size == 0:
        return out
    others = np.flatnonzero((kind_of == kinds[1]) & seen & np.isin(geom_of, geom_of[mine]))
    if others.size == 0:
        return out
    nxt = np.minimum(np.arange(which.size) + 1, which.size - 1)
    prv = np.maximum(np.arange(which.size) - 1, 0)
    nxt = np.where(which[nxt] == which, nxt, np.arange(which.size))
    prv = np.where(which[prv] == which, prv, np.arange(which.size))
    tangent = world[nxt] - world[prv]
    tangent /= np.maximum(np.linalg.norm(tangent, axis=1, keepdims=True), 1e-12)
    separate = np.zeros((1, 3))
    separate[0, 0] = 1e3  # keeps geoms apart in one tree
    tree = cKDTree(world[others] + geom_of[others][:, None] * separate)
    dist, hit = tree.query(
        world[mine] + geom_of[mine][:, None] * separate, distance_upper_bound=distance
    )
    found = np.isfinite(dist)
    near = mine[found]
    parallel = np.abs(np.einsum("ij,ij->i", tangent[near], tangent[others[hit[found]]]))
    out[near[parallel >= np.cos(np.radians(25.0))]] = True
    return out


def _runs(
    local: np.ndarray,
    world: np.ndarray,
    body: np.ndarray,
    which: np.ndarray,
    seen: np.ndarray,
    closed: Sequence[bool],
    geoms: Sequence[int],
    parts: Sequence[int],
    kinds: Sequence[int],
) -> Pieces:
    n = seen.size
    new_piece = np.ones(n, dtype=bool)
    new_piece[1:] = which[1:] != which[:-1]
    starts = seen & (new_piece | ~np.roll(seen, 1))
    run_of = np.cumsum(starts) - 1
    kept = np.flatnonzero(seen)
    run_ids = run_of[kept]
    order = kept
    n_runs = int(starts.sum())
    run_piece = which[np.flatnonzero(starts)]
    closed_arr = np.asarray(closed, dtype=bool)
    # whole pieces that are seen all round keep their closedness; others are open runs
    piece_len = np.bincount(which, minlength=len(closed))
    piece_seen = np.bincount(which, weights=seen, minlength=len(closed))
    whole = piece_seen[run_piece] == piece_len[run_piece]
    run_closed = closed_arr[run_piece] & whole
    bounds = np.searchsorted(run_ids, np.arange(n_runs + 1))
    # a closed loop seen at both its ends: its last run continues into its first
    merged: dict[int, int] = {}
    piece_start = np.searchsorted(which, np.arange(len(closed)))
    piece_stop = np.append(piece_start[1:], n) - 1
    for p in np.flatnonzero(closed_arr & (piece_seen < piece_len) & (piece_seen > 0)).tolist():
        a, b = int(piece_start[p]), int(piece_stop[p])
        if seen[a] and seen[b] and run_of[a] != run_of[b]:
            merged[int(run_of[b])] = int(run_of[a])
    if merged:
        pieces, keep = [], []
        for r in range(n_runs):
            if r in merged.values() and r not in merged:
                continue  # appended after its wrapping run
            segment = order[bounds[r] : bounds[r + 1]]
            if r in merged:
                first = merged[r]
                segment = np.concatenate([segment, order[bounds[first] : bounds[first + 1]]])
            pieces.append(segment)
            keep.append(r)
        keep_arr = np.array(keep, dtype=np.intp)
        order = np.concatenate(pieces)
        counts = np.array([p.size for p in pieces])
        bounds = np.concatenate([[0], np.cumsum(counts)])
        run_piece, run_closed = run_piece[keep_arr], run_closed[keep_arr]
    step = np.linalg.norm(np.diff(world[order], axis=0), axis=1)
    cum = np.concatenate([[0.0], np.cumsum(step)])
    length = cum[bounds[1:] - 1] - cum[bounds[:-1]]
    loops = np.flatnonzero(run_closed)
    length[loops] += np.linalg.norm(
        world[order[bounds[loops]]] - world[order[bounds[loops + 1] - 1]], axis=1
    )
    valid = (bounds[1:] - bounds[:-1]) >= 2
    if not valid.all():
        segs = [order[bounds[r] : bounds[r + 1]] for r in np.flatnonzero(valid).tolist()]
        order = np.concatenate(segs) if segs else np.zeros(0, dtype=np.intp)
        bounds = np.concatenate([[0], np.cumsum([s.size for s in segs])]).astype(np.intp)
        run_piece, run_closed, length = run_piece[valid], run_closed[valid], length[valid]
    g = np.asarray(geoms, dtype=np.intp)
    return Pieces(
        local=local,
        world=world,
        body=body,
        order=order,
        start=bounds.astype(np.intp),
        geom=g[run_piece],
        part=np.asarray(parts, dtype=np.intp)[run_piece],
        kind=np.asarray(kinds, dtype=np.intp)[run_piece],
        closed=run_closed,
        length=length,
    )


def _empty() -> Pieces:
    z3, zi = np.zeros((0, 3)), np.zeros(0, dtype=np.intp)
    return Pieces(
        z3, z3, zi, zi, np.zeros(1, dtype=np.intp), zi, zi, zi, np.zeros(0, dtype=bool), np.zeros(0)
    )
