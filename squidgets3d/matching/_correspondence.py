"""Dynamic-programming corner correspondence (the paper's ``E_C``), in 3D.

Stroke corners ``i`` (arc length ``a_i``) are matched in order to curve corners ``j`` (``b_j``
on a curve view). A matched pair costs the corner energy ``M(i, j)``: translation between the
corners and the rotation between their corner frames (the chords to the neighbouring corners
or ends, the curve's taken over the same arc lengths, so truncated at partial ends as in the
paper). Between consecutive matched pairs the arc-length disparity of the segments costs
``shape`` per metre; every stroke corner left out, and every curve corner inside the matched
part left out, costs ``corner``. At the ends the stroke may cover only part of the curve
(partial matching): only stroke arc length beyond the curve's end costs.
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np

from squidgets3d.matching._rigid import _REGULARISATION
from squidgets3d.matching._score_kernels import corner_costs as _corner_costs


class CornerMatch(NamedTuple):
    """Best corner correspondence: ``pairs (c, 2)`` of (stroke, curve) corner indices,
    ``anchors (c + 2, 2)`` of (stroke, view) arc lengths [m] including the two truncated ends,
    and the ``corner_energy`` and ``shape_energy`` of the DP."""

    pairs: np.ndarray
    anchors: np.ndarray
    corner_energy: float
    shape_energy: float


def corner_costs_many(
    stroke_points: np.ndarray,
    stroke_params: np.ndarray,
    a: np.ndarray,
    views: list[tuple[np.ndarray, np.ndarray, np.ndarray]],
    metric: np.ndarray,
    translation: float,
    rotation: float,
) -> list[np.ndarray]:
    """``M(i, j)`` for several views ``(points, params, b)`` of a curve: ``(m, k)`` energies
    of matching stroke corner ``i`` (arc length ``a[i]``) to view corner ``j`` (``b[j]``)."""
    c = np.ascontiguousarray  # one layout for every call: each new one compiles anew
    stroke = (c(stroke_points), c(stroke_params), c(a))
    costs = []
    for view_points, view_params, b in views:
        view = (c(view_points), c(view_params), c(b))
        costs.append(
            _corner_costs(*stroke, *view, c(metric), translation, rotation, _REGULARISATION)
        )
    return costs


def match_corners(
    a: np.ndarray,
    b: np.ndarray,
    costs: np.ndarray,
    length_p: float,
    length_q: float,
    *,
    corner: float,
    shape: float,
    margin: float,
) -> CornerMatch:
    """Best monotone correspondence of stroke corners ``a (m,)`` to view corners ``b (k,)``.

    ``costs (m, k)`` are the corner energies; ``margin`` [m]: curve corners this close to
    the matched part's ends do not count as left out.
    """
    pairs, energy, shape_energy = _corner_dp(
        np.ascontiguousarray(a), np.ascontiguousarray(b), np.ascontiguousarray(costs),
        length_p, length_q, corner, shape, margin,
    )  # fmt: skip
    first_i, first_j = pairs[0].tolist()
    last_i, last_j = pairs[-1].tolist()
    s0 = max(0.0, float(a[first_i] - b[first_j]))
    s1 = min(length_p, float(a[last_i] + (length_q - b[last_j])))
    anchors = [(s0, float(b[first_j] - (a[first_i] - s0)))]
    anchors += [(float(a[pi]), float(b[pj])) for pi, pj in pairs.tolist()]
    anchors.append((s1, float(b[last_j] + (s1 - a[last_i]))))
    return CornerMatch(
        pairs=pairs,
        anchors=np.array(anchors),
        corner_energy=energy - shape_energy,
        shape_energy=shape_energy,
    )


@numba.njit(cache=True)
def _corner_dp(
    a: np.ndarray,
    b: np.ndarray,
    costs: np.ndarray,
    length_p: float,
    length_q: float,
    corner: float,
    shape: float,
    margin: float,
) -> tuple[np.ndarray, float, float]:
    """The DP of :func:`match_corners` (compiled: numpy's per-call overhead was the cost):
    the best chain's ``pairs (c, 2)``, its energy and the shape part of it. Ties go to the
    first in row-major order of (stroke, view) corner, as ``argmin`` would."""
    m, k = a.shape[0], b.shape[0]
    total, shape_part = np.empty((m, k)), np.empty((m, k))
    parent_i, parent_j = np.empty((m, k), dtype=np.int64), np.empty((m, k), dtype=np.int64)
    final = np.empty((m, k))
    for i in range(m):
        after_reach = length_p - a[i]
        for j in range(k):
            # Curve corners within the stroke's reach before / after this pair, left out.
            before = 0
            for jp in range(j):
                if b[jp] > b[j] - a[i] + margin:
                    before += 1
            after = 0
            for jp in range(j + 1, k):
                if b[jp] < b[j] + after_reach - margin:
                    after += 1
            start = corner * (i + before) + shape * max(0.0, a[i] - b[j])
            end = corner * ((m - 1 - i) + after) + shape * max(0.0, after_reach - (length_q - b[j]))
            total[i, j] = costs[i, j] + start
            parent_i[i, j], parent_j[i, j] = -1, -1
            shape_part[i, j] = shape * max(0.0, a[i] - b[j])
            # The best transition from every earlier pair (i' < i, j' < j).
            best, best_i, best_j, best_disparity = np.inf, 0, 0, 0.0
            for ip in range(i):
                for jp in range(j):
                    skip = corner * ((i - ip - 1) + (j - jp - 1))
                    disparity = shape * abs((a[i] - a[ip]) - (b[j] - b[jp]))
                    cand = total[ip, jp] + skip + disparity
                    if cand < best:
                        best, best_i, best_j, best_disparity = cand, ip, jp, disparity
            best += costs[i, j]
            if best < total[i, j]:
                total[i, j] = best
                parent_i[i, j], parent_j[i, j] = best_i, best_j
                shape_part[i, j] = shape_part[best_i, best_j] + best_disparity
            final[i, j] = total[i, j] + end
    last = 0  # the first least, as ``argmin``
    for index in range(1, m * k):
        if final[index // k, index % k] < final[last // k, last % k]:
            last = index
    i, j = last // k, last % k
    energy = final[i, j]
    shape_energy = shape_part[i, j] + shape * max(0.0, (length_p - a[i]) - (length_q - b[j]))
    chain = 1
    while parent_i[i, j] >= 0:
        i, j = parent_i[i, j], parent_j[i, j]
        chain += 1
    pairs = np.empty((chain, 2), dtype=np.int64)
    i, j = last // k, last % k
    for c in range(chain - 1, -1, -1):
        pairs[c, 0], pairs[c, 1] = i, j
        i, j = parent_i[i, j], parent_j[i, j]
    return pairs, energy, shape_energy
