"""Cheap lower bounds of every curve's energy, for exact branch-and-bound pruning.

The energy contains ``translation * mean_k |W (p_k - c_k)|`` over fixed stroke samples
``p_k``, with ``c_k`` on the curve (or on its resampling, whose chords stray at most half a
sample spacing ``h`` from it), and all other terms are non-negative. The distance from
``W p_k`` to the curve mapped by ``W`` is at least the distance to its nearest vertex minus
half its longest segment, so

    energy >= translation * mean_k max(0, min_v |W p_k - W v| - (max_seg + h) / 2).

Each curve is bounded in one compiled pass over its vertices (``_prune_kernels``). Before
it, a coarser bound per curve, from the sphere (centre ``c``, radius ``r``) around its bounding box,
``|W p - W v| >= |W p - W c| - r`` as the metric never lengthens a vector, leaves out curves
that cannot reach ``limit``: they keep the coarse bound, which already exceeds it, so which
curves are matched, and in which order, does not change. Curves are then matched in order
of their bound, and a curve whose bound exceeds the current k-th best energy (or the
rejection threshold) can never enter the result: pruning never changes it.
"""

from __future__ import annotations

import numpy as np

from squidgets3d.matching._prune_kernels import curve_bounds, polyline_bounds


def energy_lower_bounds(
    samples: np.ndarray,
    stacked: np.ndarray,
    origin: np.ndarray,
    starts: np.ndarray,
    low: np.ndarray,
    high: np.ndarray,
    longest: np.ndarray,
    metric: np.ndarray,
    translation: float,
    limit: float = np.inf,
) -> np.ndarray:
    """Lower bounds ``(C,)`` of the energies of the ``C`` curves.

    Args:
        samples: ``(k, 3)`` [m] the stroke samples of the spatial energy, relative to
            ``origin``.
        stacked: ``(N, 3)`` all the curves' vertices, curve after curve (not relative to
            ``origin``).
        origin: ``(3,)`` [m] the stroke's centre, which the computation is relative to.
        starts: ``(C,)`` index of each curve's first vertex in ``stacked``.
        low, high: ``(C, 3)`` [m] the corners of each curve's bounding box (not relative to
            ``origin``).
        longest: ``(C,)`` [m] each curve's longest segment (the closing one included), plus
            the spacing of its resampling when the energy measures distances to that. The
            depth metric only shortens segments, so this bounds their mapped length too.
        metric: ``(3, 3)`` the depth metric.
        translation: the translation weight [1/m].
        limit: curves whose coarse bound exceeds this may get the coarse bound (still above
            ``limit``, and a lower bound) instead of the finer one.
    """
    probes = np.ascontiguousarray((samples @ metric.T).T)
    return curve_bounds(
        probes,
        stacked,
        starts,
        low,
        high,
        origin,
        np.ascontiguousarray(metric, dtype=np.float64),
        np.ascontiguousarray(longest, dtype=np.float64),
        float(translation),
        float(limit),
    )


def refined_lower_bounds(
    samples: np.ndarray,
    corners: np.ndarray,
    polylines: list[np.ndarray],
    slacks: np.ndarray,
    translation: float,
    corner: float,
) -> np.ndarray:
    """Tighter lower bounds ``(K,)`` of the energies of ``K`` curves, from exact distances.

    The spatial energy measures each stroke sample's distance to chords of the curve's
    resampling (or, beyond the matched part, to the curve itself). Those chords join points
    of the curve ``h`` apart along it, so every chord point lies within ``h / 2`` of the
    curve: ``d(p, chords) >= d(p, curve) - h / 2`` (also under the depth metric, which never
    lengthens a vector). Every stroke corner costs either ``corner`` (left out) or at least
    ``translation x`` its distance to a point of the resampled curve (matched), so

        energy >= translation * mean_k max(0, d(p_k) - h/2)
                  + sum_i min(corner, translation * max(0, d(o_i) - h/2)).

    Args:
        samples: ``(k, 3)`` the spatial energy's stroke samples, mapped by the depth metric.
        corners: ``(m, 3)`` the stroke's corner points, mapped by the depth metric.
        polylines: ``K`` curve polylines ``(M_i, 3)`` (closed ones with the first point
            repeated last), mapped by the depth metric.
        slacks: ``(K,)`` [m] each curve's ``h / 2``.
        translation, corner: the weights [1/m], [1].
    """
    probes = np.concatenate([samples, corners]) if corners.shape[0] else samples
    sizes = np.array([p.shape[0] for p in polylines], dtype=np.int64)
    starts = np.zeros_like(sizes)
    np.cumsum(sizes[:-1], out=starts[1:])
    return polyline_bounds(
        np.ascontiguousarray(probes, dtype=np.float64),
        samples.shape[0],
        np.concatenate(polylines),
        starts,
        np.ascontiguousarray(slacks, dtype=np.float64),
        float(translation),
        float(corner),
    )
