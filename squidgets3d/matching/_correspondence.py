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

import numpy as np

from squidgets3d.matching._fast import at_arc_length
from squidgets3d.matching._rigid import rotation_angle, rotations_from_covariances


class CornerMatch(NamedTuple):
    """Best corner correspondence: ``pairs (c, 2)`` of (stroke, curve) corner indices,
    ``anchors (c + 2, 2)`` of (stroke, view) arc lengths [m] including the two truncated ends,
    and the ``corner_energy`` and ``shape_energy`` of the DP."""

    pairs: np.ndarray
    anchors: np.ndarray
    corner_energy: float
    shape_energy: float


def _unit(v: np.ndarray) -> np.ndarray:
    norm = np.sqrt(np.add.reduce(v * v, axis=-1, keepdims=True))  # ``np.linalg.norm``
    if norm.all():
        return v / norm
    return np.divide(v, norm, out=np.zeros_like(v), where=norm > 0)


def corner_costs(
    stroke_points: np.ndarray,
    stroke_params: np.ndarray,
    a: np.ndarray,
    view_points: np.ndarray,
    view_params: np.ndarray,
    b: np.ndarray,
    metric: np.ndarray,
    translation: float,
    rotation: float,
) -> np.ndarray:
    """``M(i, j)``: ``(m, k)`` energies of matching stroke corner ``i`` to curve corner ``j``."""
    return corner_costs_many(
        stroke_points,
        stroke_params,
        a,
        [(view_points, view_params, b)],
        metric,
        translation,
        rotation,
    )[0]


def corner_costs_many(
    stroke_points: np.ndarray,
    stroke_params: np.ndarray,
    a: np.ndarray,
    views: list[tuple[np.ndarray, np.ndarray, np.ndarray]],
    metric: np.ndarray,
    translation: float,
    rotation: float,
) -> list[np.ndarray]:
    """:func:`corner_costs` for several views ``(points, params, b)`` of a curve at once (the
    stroke's corner frames computed once, the frames' rotations in one batch; each entry as
    computed on its own)."""
    length_p = float(stroke_params[-1])
    ends = np.concatenate([[0.0], a, [length_p]])
    back = a - ends[:-2]
    ahead = ends[2:] - a
    p_at = at_arc_length(stroke_points, stroke_params, np.concatenate([a, a - back, a + ahead]))
    m = a.shape[0]
    po, pb, pf = p_at[:m], p_at[m : 2 * m], p_at[2 * m :]
    u_b, u_f = _unit(pb - po)[:, None, :], _unit(pf - po)[:, None, :]
    covs = []
    origins = []
    for view_points, view_params, b in views:
        k = b.shape[0]
        # Curve frame points at the same arc-length offsets from each curve corner.
        qb_at = b[None, :] - back[:, None]
        qf_at = b[None, :] + ahead[:, None]
        q_at = at_arc_length(
            view_points, view_params, np.concatenate([b, qb_at.ravel(), qf_at.ravel()])
        )
        qo = q_at[:k]
        qb = q_at[k : k + m * k].reshape(m, k, 3)
        qf = q_at[k + m * k :].reshape(m, k, 3)
        v_b, v_f = _unit(qb - qo[None]), _unit(qf - qo[None])
        covs.append(u_b[..., :, None] * v_b[..., None, :] + u_f[..., :, None] * v_f[..., None, :])
        origins.append(qo)
    angles = rotation_angle(rotations_from_covariances(np.concatenate(covs, axis=1)))
    costs = []
    start = 0
    for qo in origins:
        stop = start + qo.shape[0]
        offsets = (po[:, None, :] - qo[None, :, :]) @ metric.T
        costs.append(
            translation * np.linalg.norm(offsets, axis=-1) + rotation * angles[:, start:stop]
        )
        start = stop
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
    m, k = a.shape[0], b.shape[0]
    # Curve corners within the stroke's reach before / after each curve corner: before[i, j]
    # counts j' < j with b[j'] > b[j] - a[i] + margin, after[i, j] counts j' > j with
    # b[j'] < b[j] + (length_p - a[i]) - margin.
    after_reach = length_p - a
    earlier = np.tri(k, k, -1, dtype=bool).T  # [j', j]: j' < j
    before = np.count_nonzero(
        earlier[None] & (b[None, :, None] > (b[None, None, :] - a[:, None, None] + margin)), axis=1
    )
    after = np.count_nonzero(
        earlier.T[None]
        & (b[None, :, None] < (b[None, None, :] + after_reach[:, None, None] - margin)),
        axis=1,
    )
    start = corner * (np.arange(m)[:, None] + before) + shape * np.maximum(
        0.0, a[:, None] - b[None, :]
    )
    end = corner * ((m - 1 - np.arange(m))[:, None] + after) + shape * np.maximum(
        0.0, after_reach[:, None] - (length_q - b)[None, :]
    )
    total = np.full((m, k), np.inf)
    shape_part = np.zeros((m, k))
    parent = np.full((m, k, 2), -1, dtype=int)
    jj = np.arange(k)
    for i in range(m):
        total[i] = costs[i] + start[i]
        shape_part[i] = shape * np.maximum(0.0, a[i] - b)
        if i == 0:
            continue
        # Transitions from every (i' < i, j' < j).
        ip = np.arange(i)
        skip = corner * ((i - ip - 1)[:, None, None] + (jj[None, :] - jj[:, None] - 1)[None])
        disparity = shape * np.abs((a[i] - a[ip])[:, None, None] - (b[None, :] - b[:, None])[None])
        cand = total[:i, :, None] + skip + disparity
        valid = (jj[None, :] > jj[:, None])[None]
        cand = np.where(valid, cand, np.inf)
        flat = cand.reshape(i * k, k)
        best = np.argmin(flat, axis=0)
        best_cost = flat[best, jj] + costs[i]
        better = best_cost < total[i]
        bi, bj = np.divmod(best, k)
        total[i] = np.where(better, best_cost, total[i])
        parent[i, better, 0] = bi[better]
        parent[i, better, 1] = bj[better]
        shape_part[i] = np.where(
            better,
            shape_part[bi, bj] + disparity.reshape(i * k, k)[best, jj],
            shape_part[i],
        )
    final = total + end
    i, j = np.unravel_index(int(np.argmin(final)), final.shape)
    energy = float(final[i, j])
    shape_energy = float(shape_part[i, j]) + shape * max(
        0.0, float(after_reach[i] - (length_q - b[j]))
    )
    pairs = [(int(i), int(j))]
    while parent[pairs[-1][0], pairs[-1][1], 0] >= 0:
        pi, pj = parent[pairs[-1][0], pairs[-1][1]]
        pairs.append((int(pi), int(pj)))
    pairs.reverse()
    first_i, first_j = pairs[0]
    last_i, last_j = pairs[-1]
    s0 = max(0.0, float(a[first_i] - b[first_j]))
    s1 = min(length_p, float(a[last_i] + (length_q - b[last_j])))
    anchors = [(s0, float(b[first_j] - (a[first_i] - s0)))]
    anchors += [(float(a[pi]), float(b[pj])) for pi, pj in pairs]
    anchors.append((s1, float(b[last_j] + (s1 - a[last_i]))))
    return CornerMatch(
        pairs=np.array(pairs, dtype=int),
        anchors=np.array(anchors),
        corner_energy=energy - shape_energy,
        shape_energy=shape_energy,
    )
