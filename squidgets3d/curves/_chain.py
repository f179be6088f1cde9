"""Chaining line segments into polylines through the nodes they share.

Segments meet at nodes (integer keys). A node shared by exactly two segments continues a
chain; a node with one segment ends it; a node with three or more (a box corner where three
creases meet) ends every chain through it. Chains whose every node continues are closed.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, eq=False)
class Chain:
    """One chain: its points are `(segments[i], ends[i])` references, in order.

    `point_segments`, `point_ends`: `(m,)` which segment and which of its two ends each point
    is; `segments`: `(s,)` the segments in order (`m = s + 1` open, `m = s` closed).
    """

    point_segments: np.ndarray
    point_ends: np.ndarray
    segments: np.ndarray
    closed: bool


def chain_segments(keys: np.ndarray) -> list[Chain]:
    """Chains through segments `keys (n, 2)` (node keys of their two ends), deterministic."""
    n = int(keys.shape[0])
    if n == 0:
        return []
    flat = np.ascontiguousarray(keys.T).reshape(-1)  # incidence j: segment j % n, end j // n
    _, inverse = np.unique(flat, return_inverse=True)
    degree = np.bincount(inverse)
    order = np.argsort(inverse, kind="stable")
    ranked = inverse[order]
    pair = np.flatnonzero((ranked[:-1] == ranked[1:]) & (degree[ranked[:-1]] == 2))
    partner_arr = np.full(2 * n, -1, dtype=np.intp)
    partner_arr[order[pair]] = order[pair + 1]
    partner_arr[order[pair + 1]] = order[pair]
    self_loop = keys[:, 0] == keys[:, 1]
    partner = partner_arr.tolist()
    visited = bytearray(n)
    for s in np.flatnonzero(self_loop).tolist():
        visited[s] = 1
    chains: list[Chain] = []

    def walk(seg: int, entry: int) -> tuple[list[int], list[int], bool]:
        segs, entries = [seg], [entry]
        visited[seg] = 1
        while True:
            nxt = partner[(1 - entry) * n + seg]
            if nxt < 0:
                return segs, entries, False
            seg, entry = nxt % n, nxt // n
            if visited[seg]:
                return segs, entries, True  # back at the start: a cycle
            visited[seg] = 1
            segs.append(seg)
            entries.append(entry)

    ends = np.flatnonzero(partner_arr < 0).tolist()
    for j in ends:
        seg, entry = j % n, j // n
        if not visited[seg]:
            chains.append(_make(*walk(seg, entry)))
    for seg in range(n):
        if not visited[seg]:
            chains.append(_make(*walk(seg, 0)))
    return chains


def _make(segs: list[int], entries: list[int], closed: bool) -> Chain:
    s = np.array(segs, dtype=np.intp)
    e = np.array(entries, dtype=np.intp)
    if closed:
        return Chain(s, e, s, True)
    return Chain(np.append(s[:1], s), np.append(e[:1], 1 - e), s, False)


def split_chain(chain: Chain, labels: np.ndarray) -> list[Chain]:
    """Split a chain where consecutive segments carry different non-zero `labels (s,)`.

    `labels` is indexed by segment id. A closed chain with cuts becomes open pieces.
    """
    lab = labels[chain.segments]
    s = lab.size
    change = (lab[:-1] != lab[1:]) & (lab[:-1] > 0) & (lab[1:] > 0)
    cut = (np.flatnonzero(change) + 1).tolist()
    wrap = chain.closed and s > 1 and lab[-1] != lab[0] and lab[-1] > 0 and lab[0] > 0
    if not chain.closed:
        return _cut_open(chain, cut) if cut else [chain]
    if wrap:
        cut = [0, *cut]
    if not cut:
        return [chain]
    # closed: start at the first cut, repeat the start point at the end, cut as open
    start = cut[0]
    roll = np.roll(np.arange(s), -start)
    opened = Chain(
        np.append(chain.point_segments[roll], chain.point_segments[roll[0]]),
        np.append(chain.point_ends[roll], chain.point_ends[roll[0]]),
        chain.segments[roll],
        False,
    )
    return _cut_open(opened, [c - start for c in cut[1:]])


def _cut_open(chain: Chain, cut: list[int]) -> list[Chain]:
    """Cut an open chain before the segments at positions `cut` (sorted, in 1..s-1)."""
    bounds = [0, *cut, int(chain.segments.size)]
    return [
        Chain(
            chain.point_segments[a : b + 1],
            chain.point_ends[a : b + 1],
            chain.segments[a:b],
            False,
        )
        for a, b in itertools.pairwise(bounds)
    ]
