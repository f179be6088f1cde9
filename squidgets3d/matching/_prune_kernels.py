"""Compiled kernel of ``_prune.energy_lower_bounds``: the bounding-sphere and vertex bounds of
every curve in one pass over the vertices (numpy's reductions over all curves' vertices, and
its per-call overhead, were most of the cost).

Kept to this file: numba's on-disk cache is rebuilt only when this file changes. No fast-math.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def _mapped(metric, x, y, z, out):
    """``out = metric @ (x, y, z)``."""
    for r in range(3):
        out[r] = metric[r, 0] * x + metric[r, 1] * y + metric[r, 2] * z


@numba.njit(cache=True)
def _sphere_bound(probes, low, high, origin, metric, half_longest, translation):
    """The bound from the sphere around the curve's bounding box ``low``, ``high`` ``(3,)``
    (``_prune``'s docstring): ``|W p - W v| >= |W p - W c| - r``, ``c`` its centre and ``r``
    its radius."""
    diameter2 = 0.0
    middle = np.empty(3)
    for c in range(3):  # min(x) - o is exactly min(x - o): rounding is monotonic
        a, b = low[c] - origin[c], high[c] - origin[c]
        diameter2 += (b - a) * (b - a)
        middle[c] = 0.5 * (a + b)
    centre = np.empty(3)
    _mapped(metric, middle[0], middle[1], middle[2], centre)
    total = 0.0
    for k in range(probes.shape[1]):
        gap2 = 0.0
        for c in range(3):
            gap2 += (probes[c, k] - centre[c]) * (probes[c, k] - centre[c])
        total += max(np.sqrt(gap2) - 0.5 * np.sqrt(diameter2) - half_longest, 0.0)
    return translation * total / probes.shape[1] * (1.0 - 1e-6) - 1e-9


@numba.njit(cache=True)
def _vertex_bound(probes, stacked, start, end, origin, metric, half_longest, translation):
    """The bound from each probe's nearest vertex: ``min_v |W p - W v| - (max_seg + h) / 2``."""
    count = probes.shape[1]
    nearest = np.empty(count)
    for k in range(count):
        nearest[k] = np.inf
    vertex = np.empty(3)
    for i in range(start, end):
        _mapped(metric, stacked[i, 0] - origin[0], stacked[i, 1] - origin[1],
                stacked[i, 2] - origin[2], vertex)  # fmt: skip
        for k in range(count):  # a pass over the probes: it vectorises
            dx, dy, dz = (
                probes[0, k] - vertex[0],
                probes[1, k] - vertex[1],
                probes[2, k] - vertex[2],
            )
            nearest[k] = min(nearest[k], dx * dx + dy * dy + dz * dz)
    total = 0.0
    for k in range(count):
        total += max(np.sqrt(nearest[k]) - half_longest, 0.0)
    # A little below the exact bound, for floating-point rounding of the energies.
    return translation * total / count * (1.0 - 1e-9) - 1e-12


@numba.njit(cache=True)
def curve_bounds(probes, stacked, starts, low, high, origin, metric, longest, translation, limit):
    """Lower bounds ``(C,)`` of the curves ``k``, the rows ``starts[k]:starts[k + 1]`` of
    ``stacked (N, 3)`` (taken relative to ``origin (3,)`` and mapped by ``metric (3, 3)``)
    with bounding boxes ``low``, ``high`` ``(C, 3)``, from the probes ``(3, K)`` (mapped):
    the vertex bound, or the sphere bound where that exceeds a finite ``limit`` (with more
    than one curve)."""
    count, total = starts.shape[0], stacked.shape[0]
    coarse = abs(limit) < np.inf and count > 1  # finite
    bounds = np.empty(count)
    for k in range(count):
        start = starts[k]
        end = starts[k + 1] if k + 1 < count else total
        half = 0.5 * longest[k]
        if coarse:
            bounds[k] = _sphere_bound(probes, low[k], high[k], origin, metric, half, translation)
            if bounds[k] > limit:
                continue
        bounds[k] = _vertex_bound(probes, stacked, start, end, origin, metric, half, translation)
    return bounds


@numba.njit(cache=True)
def _nearest_on_polyline(p, stacked, start, end, d2, half):
    """The squared distance from ``p (3,)`` to the polyline of the rows ``start:end`` of
    ``stacked``; ``d2``, ``half`` buffers (the squared distances to its vertices, half its
    segments' lengths). Segments farther than the nearest vertex by their whole half length
    (every point of a segment is within half its length of an end) are skipped."""
    best = np.inf
    for i in range(start, end):
        dx, dy, dz = p[0] - stacked[i, 0], p[1] - stacked[i, 1], p[2] - stacked[i, 2]
        d2[i - start] = dx * dx + dy * dy + dz * dz
        best = min(best, d2[i - start])
    reach = np.sqrt(best)
    for i in range(start, end - 1):
        near = reach + half[i - start]
        if min(d2[i - start], d2[i + 1 - start]) > near * near:
            continue
        s0, s1, s2 = (stacked[i + 1, 0] - stacked[i, 0], stacked[i + 1, 1] - stacked[i, 1],
                      stacked[i + 1, 2] - stacked[i, 2])  # fmt: skip
        r0, r1, r2 = p[0] - stacked[i, 0], p[1] - stacked[i, 1], p[2] - stacked[i, 2]
        step2 = s0 * s0 + s1 * s1 + s2 * s2
        t = 0.0
        if step2 > 0.0:
            t = min(max((r0 * s0 + r1 * s1 + r2 * s2) / step2, 0.0), 1.0)
        o0, o1, o2 = r0 - t * s0, r1 - t * s1, r2 - t * s2
        best = min(best, o0 * o0 + o1 * o1 + o2 * o2)
    return best


@numba.njit(cache=True)
def polyline_bounds(probes, spatial, stacked, starts, slacks, translation, corner):
    """``_prune.refined_lower_bounds`` of the polylines ``k``, the rows ``starts[k]:starts[k +
    1]`` of ``stacked (N, 3)``: from the exact distances of ``probes (n, 3)``, the first
    ``spatial`` the spatial energy's samples, the rest the stroke's corners."""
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
            nearest = _nearest_on_polyline(probes[j], stacked, start, end, d2, half)
            # Distances are exact to rounding; 1e-7 m off each covers it amply.
            slack = max(np.sqrt(nearest) - 1e-7 - slacks[k], 0.0)
            if j < spatial:
                mean += slack
            else:
                corners += min(corner, translation * slack)
        bounds[k] = (translation * mean / spatial + corners) * (1.0 - 1e-9) - 1e-12
    return bounds
