"""Cheap lower bounds of every curve's energy, for exact branch-and-bound pruning.

The energy contains ``translation * mean_k |W (p_k - c_k)|`` over fixed stroke samples
``p_k``, with ``c_k`` on the curve, and all other terms are non-negative. The distance from
``W p_k`` to the curve mapped by ``W`` is at least the distance to its nearest vertex minus
half its longest segment, so

    energy >= translation * mean_k max(0, min_v |W p_k - W v| - max_seg / 2).

All curves are bounded together with one matrix product. Curves are then matched in order
of their bound, and a curve whose bound exceeds the current k-th best energy (or the
rejection threshold) can never enter the result: pruning never changes it.
"""

from __future__ import annotations

import numpy as np


def energy_lower_bounds(
    samples: np.ndarray,
    stacked: np.ndarray,
    starts: np.ndarray,
    closed: np.ndarray,
    metric: np.ndarray,
    translation: float,
) -> np.ndarray:
    """Lower bounds ``(C,)`` of the energies of the ``C`` curves.

    Args:
        samples: ``(k, 3)`` [m] the stroke samples of the spatial energy.
        stacked: ``(N, 3)`` [m] every curve's vertices, curve after curve.
        starts: ``(C,)`` index of each curve's first vertex in ``stacked``.
        closed: ``(C,)`` whether each curve is closed.
        metric: ``(3, 3)`` depth metric.
        translation: the translation weight [1/m].
    """
    vertices = stacked @ metric.T
    probes = samples @ metric.T
    d2 = (
        np.einsum("ij,ij->i", probes, probes)[:, None]
        - 2.0 * probes @ vertices.T
        + np.einsum("ij,ij->i", vertices, vertices)[None, :]
    )
    nearest = np.sqrt(np.maximum(np.minimum.reduceat(d2, starts, axis=1), 0.0))
    steps = np.linalg.norm(np.diff(vertices, axis=0), axis=1)
    ends = np.append(starts[1:], vertices.shape[0]) - 1
    steps[ends[:-1]] = 0.0  # the step from one curve to the next is no segment
    longest = np.maximum.reduceat(np.append(steps, 0.0), starts)
    closing = np.linalg.norm(vertices[ends] - vertices[starts], axis=1)
    longest = np.where(closed, np.maximum(longest, closing), longest)
    slack = nearest - 0.5 * longest[None, :]
    # A little below the exact bound, for floating-point rounding of the energies.
    return translation * np.maximum(slack, 0.0).mean(axis=0) * (1.0 - 1e-9) - 1e-12
