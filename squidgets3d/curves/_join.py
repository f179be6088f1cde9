"""Joining visible pieces into the curves a person would draw in one go.

Two open pieces of the same feature kind are joined end to end when a person would see one
line: their ends lie within `tolerance` [m], the line continues (the turn between their end
tangents is under `max_turn`), and they lie on one body or on a parent and its child (the
outline of an upper arm runs on into the forearm's, and into the hand's). On one geom the
side of a capsule and a short visible bit of its end cap join (the bulge of an elbow), but
a long cap arc stays its own curve: a capsule seen whole is two sides and two ends.
Each end joins at most once, nearest pairs first.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from squidgets3d.curves._chain import chain_segments
from squidgets3d.curves._pieces import Piece
from squidgets3d.curves._surfaces import Surfaces

CAP_JOIN_FRACTION = 0.5  # a cap arc shorter than this fraction of a half circle is a bulge


@dataclass(frozen=True, eq=False)
class Joined:
    """A curve made of pieces: `pieces[i]` taken reversed when `reversed[i]`."""

    pieces: tuple[Piece, ...]
    reversed: tuple[bool, ...]
    closed: bool

    def stacked(self, attr: str) -> np.ndarray:
        parts = [
            getattr(p, attr)[::-1] if r else getattr(p, attr)
            for p, r in zip(self.pieces, self.reversed, strict=True)
        ]
        return np.concatenate(parts)

    def bodies(self) -> np.ndarray:
        parts = [np.full(p.local.shape[0], p.body, dtype=np.intp) for p in self.pieces]
        return np.concatenate(parts)


def _end(piece: Piece, side: int) -> tuple[np.ndarray, np.ndarray]:
    """Position and outward unit tangent of a piece's start (side 0) or end (side 1)."""
    w = piece.world
    k = min(2, w.shape[0] - 1)
    p, q = (w[0], w[k]) if side == 0 else (w[-1], w[-1 - k])
    d = p - q
    return p, d / max(float(np.linalg.norm(d)), 1e-12)


def _cap_is_bulge(piece: Piece, surfaces: Surfaces) -> bool:
    radius = float(surfaces.geom_radius[piece.geom])
    return piece.part in (2, 3) and piece.length < CAP_JOIN_FRACTION * math.pi * radius


def join_pieces(
    pieces: list[Piece],
    surfaces: Surfaces,
    parent: np.ndarray,
    tolerance: float,
    max_turn: float = math.radians(60.0),
) -> list[Joined]:
    """Join open pieces into curves (see the module doc); closed pieces stay as they are."""
    out = [Joined((p,), (False,), True) for p in pieces if p.closed]
    open_pieces = [p for p in pieces if not p.closed]
    n = len(open_pieces)
    if n == 0:
        return out
    ends = [_end(p, s) for p in open_pieces for s in (0, 1)]  # end 2i + s
    pos = np.array([e[0] for e in ends])
    tangent = np.array([e[1] for e in ends])
    dist = np.linalg.norm(pos[:, None, :] - pos[None, :, :], axis=-1)
    turn_ok = -(tangent @ tangent.T) >= math.cos(max_turn)
    candidates = np.argwhere(np.triu((dist <= tolerance) & turn_ok, k=1))
    key = np.arange(2 * n)
    used = np.zeros(2 * n, dtype=bool)
    order = (
        np.argsort(dist[candidates[:, 0], candidates[:, 1]], kind="stable")
        if candidates.size
        else []
    )
    for c in order:
        a, b = (int(v) for v in candidates[c])
        pa, pb = open_pieces[a // 2], open_pieces[b // 2]
        if a // 2 == b // 2 or used[a] or used[b] or not _may_join(pa, pb, surfaces, parent):
            continue
        used[a] = used[b] = True
        key[b] = key[a]
    keys = key.reshape(n, 2)
    for chain in chain_segments(keys):
        segs = chain.segments.tolist()
        if chain.closed:
            entries = chain.point_ends.tolist()
        else:
            entries = [1 - int(e) for e in chain.point_ends[1:].tolist()]
        out.append(
            Joined(
                tuple(open_pieces[s] for s in segs),
                tuple(bool(e == 1) for e in entries),
                chain.closed and len(segs) > 1,
            )
        )
    return out


def _may_join(a: Piece, b: Piece, surfaces: Surfaces, parent: np.ndarray) -> bool:
    if a.geom == b.geom:
        if a.part == b.part or 0 in (a.part, b.part):
            return True
        return _cap_is_bulge(a, surfaces) or _cap_is_bulge(b, surfaces)
    return a.body == b.body or parent[a.body] == b.body or parent[b.body] == a.body
