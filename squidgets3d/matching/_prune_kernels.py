"""Compiled kernels of ``_prune``: the bounding-sphere and vertex bounds of every curve in
one pass over the vertices, and the exact bounds from point-segment distances (numpy's
reductions over all curves' vertices, and its per-call overhead, were most of the cost).

Kept to this file, few functions (each compiled one costs time at the first call): numba's
on-disk cache is rebuilt only when this file changes. No fast-math.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def curve_bounds(
    probes: np.ndarray,
    stacked: np.ndarray,
    starts: np.ndarray,
    low: np.ndarray,
    high: np.ndarray,
    origin: np.ndarray,
    metric: np.ndarray,
    longest: np.ndarray,
    translation: float,
    limit: float,
) -> np.ndarray:
    """Lower bounds ``(C,)`` of the curves ``k``, the rows ``starts[k]:starts[k + 1]`` of
    ``stacked (N, 3)`` (taken relative to ``origin (3,)`` and mapped by ``metric (3, 3)``)
    with bounding boxes ``low``, ``high`` ``(C, 3)``, from the probes ``(3, K)`` (mapped):
    the vertex bound, or the sphere bound where that exceeds a finite ``limit`` (with more
    than one curve). See ``_prune``'s docstring."""
    count, total, n = starts.shape[0], stacked.shape[0], probes.shape[1]
    coarse = abs(limit) < np.inf and count > 1
    bounds, nearest, middle = np.empty(count), np.empty(n), np.empty(3)
    for k in range(count):
        start = starts[k]
        end = starts[k + 1] if k + 1 < count else total
        half = 0.5 * longest[k]
        if coarse:
            # The sphere around the bounding box: |W p - W v| >= |W p - W c| - r.
            diameter2 = 0.0
            for c in range(3):  # min(x) - o is exactly min(x - o): rounding is monotonic
                a, b = low[k, c] - origin[c], high[k, c] - origin[c]
                diameter2 += (b - a) * (b - a)
                middle[c] = 0.5 * (a + b)
            c0 = metric[0, 0] * middle[0] + metric[0, 1] * middle[1] + metric[0, 2] * middle[2]
            c1 = metric[1, 0] * middle[0] + metric[1, 1] * middle[1] + metric[1, 2] * middle[2]
            c2 = metric[2, 0] * middle[0] + metric[2, 1] * middle[1] + metric[2, 2] * middle[2]
            slack = 0.0
            for j in range(n):
                g0, g1, g2 = probes[0, j] - c0, probes[1, j] - c1, probes[2, j] - c2
                gap = np.sqrt(g0 * g0 + g1 * g1 + g2 * g2)
                slack += max(gap - 0.5 * np.sqrt(diameter2) - half, 0.0)
            bounds[k] = translation * slack / n * (1.0 - 1e-6) - 1e-9
            if bounds[k] > limit:
                continue
        # Each probe's nearest vertex: min_v |W p - W v| - (max_seg + h) / 2.
        for j in range(n):
            nearest[j] = np.inf
        for i in range(start, end):
            x, y, z = (
                stacked[i, 0] - origin[0],
                stacked[i, 1] - origin[1],
                stacked[i, 2] - origin[2],
            )
            v0 = metric[0, 0] * x + metric[0, 1] * y + metric[0, 2] * z
            v1 = metric[1, 0] * x + metric[1, 1] * y + metric[1, 2] * z
            v2 = metric[2, 0] * x + metric[2, 1] * y + metric[2, 2] * z
            for j in range(n):  # a pass over the probes: it vectorises
                dx, dy, dz = probes[0, j] - v0, probes[1, j] - v1, probes[2, j] - v2
                nearest[j] = min(nearest[j], dx * dx + dy * dy + dz * dz)
        slack = 0.0
        for j in range(n):
            slack += max(np.sqrt(nearest[j]) - half, 0.0)
        # A little below the exact bound, for floating-point rounding of the energies.
        bounds[k] = translation * slack / n * (1.0 - 1e-9) - 1e-12
    return bounds


@numba.njit(cache=True)
def polyline_bounds(
    probes: np.ndarray,
    spatial: int,
    stacked: np.ndarray,
    starts: np.ndarray,
    slacks: np.ndarray,
    translation: float,
    corner: float,
) -> np.ndarray:
    """``_prune.refined_lower_bounds`` of the polylines ``k``, the rows ``starts[k]:starts[k +
    1]`` of ``stacked (N, 3)``: from the exact distances of ``probes (n, 3)``, the first
    ``spatial`` the spatial energy's samples, the rest the stroke's corners.

    A probe's distance is the least over the segments; segments farther than the nearest
    vertex by their whole half length (every point of a segment is within half its length
    of an end) are skipped."""
    count, total = starts.shape[0], stacked.shape[0]
    bounds = np.zeros(count)
    for k in range(count):
        start = starts[k]
        end = starts[k + 1] if k + 1 < count else total
        d2, half = np.empty(end - start), np.zeros(end - start)
        for i in range(start, end - 1):
            dx = stacked[i + 1, 0] - stacked[i, 0]
            dy = stacked[i + 1, 1] - stacked[i, 1]
            dz = stacked[i + 1, 2] - stacked[i, 2]
            half[i - start] = 0.5 * np.sqrt(dx * dx + dy * dy + dz * dz)
        mean, corners = 0.0, 0.0
        for j in range(probes.shape[0]):
            p0, p1, p2 = probes[j, 0], probes[j, 1], probes[j, 2]
            best = np.inf
            for i in range(start, end):
                dx, dy, dz = p0 - stacked[i, 0], p1 - stacked[i, 1], p2 - stacked[i, 2]
                d2[i - start] = dx * dx + dy * dy + dz * dz
                best = min(best, d2[i - start])
            reach = np.sqrt(best)
            for i in range(start, end - 1):
                near = reach + half[i - start]
                if min(d2[i - start], d2[i + 1 - start]) > near * near:
                    continue
                s0, s1, s2 = (stacked[i + 1, 0] - stacked[i, 0], stacked[i + 1, 1] - stacked[i, 1],
                              stacked[i + 1, 2] - stacked[i, 2])  # fmt: skip
                r0, r1, r2 = p0 - stacked[i, 0], p1 - stacked[i, 1], p2 - stacked[i, 2]
                step2 = s0 * s0 + s1 * s1 + s2 * s2
                t = 0.0
                if step2 > 0.0:
                    t = min(max((r0 * s0 + r1 * s1 + r2 * s2) / step2, 0.0), 1.0)
                o0, o1, o2 = r0 - t * s0, r1 - t * s1, r2 - t * s2
                best = min(best, o0 * o0 + o1 * o1 + o2 * o2)
            # Distances are exact to rounding; 1e-7 m off each covers it amply.
            slack = max(np.sqrt(best) - 1e-7 - slacks[k], 0.0)
            if j < spatial:
                mean += slack
            else:
                corners += min(corner, translation * slack)
        bounds[k] = (translation * mean / spatial + corners) * (1.0 - 1e-9) - 1e-12
    return bounds
