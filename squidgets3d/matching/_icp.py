"""Rigid ICP in 3D of the stroke onto several curves (each on its own, in one compiled call).

Point-to-point steps first (robust far away), then damped point-to-line Gauss-Newton steps
(fast where point-to-point only creeps along a curve), started at the identity: strokes are
drawn near what they mean. A fixed number of iterations, tangents blended between vertices
and end pairs that fade out keep the result a continuous function of the input, so matching
stays invariant to rigid motions beyond rounding. Deterministic. The loops are in
``_icp_kernels`` (numba).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from squidgets3d.matching._icp_kernels import icp_batch
from squidgets3d.matching._rigid import _REGULARISATION

ICP_ITERATIONS = 5
_POINT_TO_POINT = 1
_DAMPING = 1e-3
# Point-to-line steps are stretched by this factor: sliding along a curve converges
# linearly (about 0.6 per step) as only the curvature constrains it.
_OVER_RELAXATION = 1.4


class IcpResult(NamedTuple):
    """ICP outcome for one curve: closest-point parameters before (``u_start``) and after
    (``u``) [m], RMS distances before and after [m], rotation ``angle`` [rad] of the fit."""

    u_start: np.ndarray
    u: np.ndarray
    rms_start: float
    rms: float
    angle: float


def icp_many(
    source: np.ndarray,
    targets: list[tuple[np.ndarray, np.ndarray]],
    open_ends: list[bool],
    spacings: list[float],
    iterations: int = ICP_ITERATIONS,
) -> list[IcpResult]:
    """ICP of ``source (n, 3)`` onto each target polyline ``(points (m, 3), params (m,))``.

    ``open_ends[k]``: pairs landing on an end of open target ``k`` fade out over
    ``spacings[k]`` [m] (the stroke may run past the curve's end).
    """
    # One layout and dtype for every call (each new one would be compiled anew).
    offsets = np.zeros(len(targets) + 1, dtype=np.int64)
    np.cumsum([points.shape[0] for points, _ in targets], out=offsets[1:])
    u_start, u, stats = icp_batch(
        np.ascontiguousarray(source, dtype=np.float64),
        np.ascontiguousarray(np.concatenate([points for points, _ in targets]), dtype=np.float64),
        np.ascontiguousarray(np.concatenate([params for _, params in targets]), dtype=np.float64),
        offsets,
        np.array(open_ends, dtype=np.bool_),
        np.array(spacings, dtype=np.float64),
        int(iterations),
        _POINT_TO_POINT,
        _DAMPING,
        _OVER_RELAXATION,
        _REGULARISATION,
    )
    return [
        IcpResult(u_start[k], u[k], float(rms_start), float(rms), float(angle))
        for k, (rms_start, rms, angle) in enumerate(stats.tolist())
    ]
