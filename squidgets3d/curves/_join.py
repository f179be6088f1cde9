"""Joining visible pieces into the curves a person would draw in one go.

Two open pieces of the same feature kind are joined end to end when a person would see one
line: their ends lie within `tolerance` [m], the line continues (the turn between their end
tangents is under `max_turn`), and they lie on one body or on a parent and its child (the
outline of an upper arm runs on into the forearm's, and into the hand's). On one geom the
side of a capsule and a short visible bit of its end cap join (the bulge of an elbow), but
a long cap arc stays its own curve: a capsule seen whole is two sides and two ends.
Each end joins at most once, nearest pairs first; runs of different kinds never join.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from squidgets3d.curves._chain import chain_segments
from squidgets3d.curves._pieces import Pieces
from squidgets3d.curves._surfaces import Surfaces

CAP_JOIN_FRACTION = 0.5  # a cap arc shorter than this fraction of a half circle is a bulge


@dataclass(frozen=True, eq=False)
class Joined:
    """A curve made of runs of `Pieces`: its samples are `indices (m,)`, in order."""

    indices: np.ndarray
    runs: tuple[int, ...]
    kind: int
    closed: bool


def _ends(pieces: Pieces, runs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Positions `(2r, 3)` and outward unit tangents of the runs' starts (2i) and ends (2i+1)."""
    a, b = pieces.start[runs], pieces.start[runs + 1] - 1
    k = np.minimum(2, b - a)
    order, w = pieces.order, pieces.world
    first, second = w[order[a]], w[order[a + k]]
    last, before = w[order[b]], w[order[b - k]]
    pos = np.stack([first, last], axis=1).reshape(-1, 3)
    d = np.stack([first - second, last - before], axis=1).reshape(-1, 3)
    d /= np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-12)
    return pos, d


def join_pieces(
    pieces: Pieces,
    surfaces: Surfaces,
    parent: np.ndarray,
    tolerance: float,
    max_turn: float = math.radians(60.0),
) -> list[Joined]:
    """Join open runs of one kind into curves (see the module doc); closed runs stay."""
    out = [
        Joined(pieces.indices(r), (r,), int(pieces.kind[r]), True)
        for r in np.flatnonzero(pieces.closed).tolist()
    ]
    open_runs = np.flatnonzero(~pieces.closed)
    n = open_runs.size
    if n == 0:
        return out
    pos, tangent = _ends(pieces, open_runs)
    run_kind = pieces.kind[open_runs]
    pairs = cKDTree(pos).query_pairs(tolerance, output_type="ndarray")
    if pairs.size:
        a, b = pairs[:, 0], pairs[:, 1]
        ok = np.einsum("ij,ij->i", tangent[a], tangent[b]) <= -math.cos(max_turn)
        ok &= run_kind[a // 2] == run_kind[b // 2]
        pairs = pairs[ok]
    candidates = pairs
    key = np.arange(2 * n)
    used = np.zeros(2 * n, dtype=bool)
    if candidates.size:
        candidates = candidates[np.lexsort((candidates[:, 1], candidates[:, 0]))]
        gap = np.linalg.norm(pos[candidates[:, 0]] - pos[candidates[:, 1]], axis=1)
        order = np.argsort(gap, kind="stable")
        geom, part = pieces.geom[open_runs], pieces.part[open_runs]
        body = surfaces.geom_body[geom]
        bulge = _cap_is_bulge(pieces.length[open_runs], part, surfaces.geom_radius[geom])
        geom_l, part_l, body_l = geom.tolist(), part.tolist(), body.tolist()
        bulge_l, parent_l = bulge.tolist(), parent.tolist()
        used_l = [False] * (2 * n)
        key_l = list(range(2 * n))
        for a, b in candidates[order].tolist():
            i, j = a // 2, b // 2
            if i == j or used_l[a] or used_l[b]:
                continue
            if geom_l[i] == geom_l[j]:
                pi, pj = part_l[i], part_l[j]
                allowed = pi == pj or 0 in (pi, pj) or bulge_l[i] or bulge_l[j]
            else:
                bi, bj = body_l[i], body_l[j]
                allowed = bi == bj or parent_l[bi] == bj or parent_l[bj] == bi
            if allowed:
                used_l[a] = used_l[b] = True
                key_l[b] = key_l[a]
        used = np.array(used_l)
        key = np.array(key_l)
    joined_runs = np.flatnonzero(used.reshape(n, 2).any(axis=1))
    for r in np.flatnonzero(~used.reshape(n, 2).any(axis=1)).tolist():
        run = int(open_runs[r])
        out.append(Joined(pieces.indices(run), (run,), int(run_kind[r]), False))
    if joined_runs.size == 0:
        return out
    for chain in chain_segments(key.reshape(n, 2)[joined_runs]):
        segs = [int(joined_runs[i]) for i in chain.segments.tolist()]
        if chain.closed:
            entries = chain.point_ends.tolist()
        else:
            entries = [1 - int(e) for e in chain.point_ends[1:].tolist()]
        parts = []
        for s_, e in zip(segs, entries, strict=True):
            idx = pieces.indices(int(open_runs[s_]))
            parts.append(idx[::-1] if e == 1 else idx)
        runs = tuple(int(open_runs[s_]) for s_ in segs)
        closed = chain.closed and len(segs) > 1
        out.append(Joined(np.concatenate(parts), runs, int(run_kind[segs[0]]), closed))
    return out


def _cap_is_bulge(length: np.ndarray, part: np.ndarray, radius: np.ndarray) -> np.ndarray:
    """(r,) bool: an end-cap run shorter than a fraction of its half circle (an elbow bulge)."""
    bulge: np.ndarray = np.isin(part, (2, 3)) & (length < CAP_JOIN_FRACTION * math.pi * radius)
    return bulge
