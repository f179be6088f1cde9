"""From feature segments to visible, resampled pieces: each on one geom, in its body's frame.

Pipeline for one feature kind: chain the segments through their shared nodes, split the
silhouette of a capsule or cylinder where it passes between its side and its ends,
resample every chain to about `spacing`, test every sample for visibility from the eye and
keep the visible runs.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from squidgets3d.curves._chain import chain_segments, split_chain
from squidgets3d.curves._features import Segments
from squidgets3d.curves._resample import resample_batch
from squidgets3d.curves._surfaces import Surfaces


@dataclass(frozen=True, eq=False)
class Piece:
    """A visible run of feature points on one geom: `local (m, 3)` [m] in the body frame,
    `world (m, 3)` [m] now; `part` the surface part it lies on (see `_tessellate`)."""

    kind: str
    geom: int  # index into Surfaces.geoms
    body: int
    part: int
    local: np.ndarray
    world: np.ndarray
    closed: bool

    @property
    def length(self) -> float:
        d = np.diff(self.world, axis=0)
        total = float(np.linalg.norm(d, axis=1).sum())
        if self.closed:
            total += float(np.linalg.norm(self.world[0] - self.world[-1]))
        return total


VisibilityTest = Callable[[np.ndarray], np.ndarray]  # (n, 3) world test points -> (n,) bool


def visible_pieces(
    kind: str,
    segments: Segments,
    surfaces: Surfaces,
    xpos: np.ndarray,
    xmat: np.ndarray,
    visible: VisibilityTest,
    spacing: float,
) -> list[Piece]:
    """The visible pieces of one feature kind, in a deterministic order."""
    if segments.count == 0:
        return []
    face_geom = surfaces.face_geom[segments.face]
    labels = surfaces.face_part[segments.face].astype(np.intp) if kind == "silhouette" else None
    points, offsets, closed, geoms, parts = [], [], [], [], []
    for chain in chain_segments(segments.keys):
        for piece in split_chain(chain, labels) if labels is not None else [chain]:
            points.append(segments.points[piece.point_segments, piece.point_ends])
            offsets.append(segments.offsets[piece.point_segments, piece.point_ends])
            closed.append(piece.closed)
            geoms.append(int(face_geom[piece.segments[0]]))
            parts.append(int(labels[piece.segments[0]]) if labels is not None else 0)
    local, offset, which = resample_batch(points, offsets, closed, spacing)
    if local.shape[0] == 0:
        return []
    geom_of = np.asarray(geoms, dtype=np.intp)[which]
    body = surfaces.geom_body[geom_of]
    rot = xmat[body].reshape(-1, 3, 3)
    world = xpos[body] + np.einsum("nij,nj->ni", rot, local)
    world_offset = np.einsum("nij,nj->ni", rot, offset)
    world_offset /= np.maximum(np.linalg.norm(world_offset, axis=1, keepdims=True), 1e-300)
    seen = visible(world + surfaces.geom_margin[geom_of][:, None] * world_offset)
    out: list[Piece] = []
    bounds = np.flatnonzero(np.diff(which)) + 1
    starts = np.concatenate([[0], bounds])
    stops = np.concatenate([bounds, [which.size]])
    for a, b in zip(starts.tolist(), stops.tolist(), strict=True):
        index = int(which[a])
        for run, is_closed in _visible_runs(seen[a:b], closed[index]):
            piece = Piece(
                kind=kind,
                geom=geoms[index],
                body=int(surfaces.geom_body[geoms[index]]),
                part=parts[index],
                local=local[a:b][run],
                world=world[a:b][run],
                closed=is_closed,
            )
            if piece.local.shape[0] >= 2:
                out.append(piece)
    return out


def _visible_runs(seen: np.ndarray, closed: bool) -> list[tuple[np.ndarray, bool]]:
    """Index arrays of the maximal runs of True in `seen`; a closed loop's runs wrap around."""
    n = seen.size
    if n == 0 or not seen.any():
        return []
    if seen.all():
        return [(np.arange(n), closed)]
    edges = np.diff(np.concatenate([[0], seen.astype(np.int8), [0]]))
    starts, stops = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    runs = [np.arange(a, b) for a, b in zip(starts.tolist(), stops.tolist(), strict=True)]
    if closed and seen[0] and seen[-1] and len(runs) > 1:
        runs = [np.concatenate([runs[-1], runs[0]]), *runs[1:-1]]
    return [(r, False) for r in runs]
