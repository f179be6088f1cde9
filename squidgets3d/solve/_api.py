"""`solve_curve_fit`: build the problem and solve it, in one call."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from scenes import Scene
from squidgets3d.curves import SquidgetCurve
from squidgets3d.errors import InputError
from squidgets3d.solve._gauss_newton import DEFAULT_MAX_ITERS, DEFAULT_TOL, solve_problem
from squidgets3d.solve._problem import DEFAULT_REGULARIZATION, ConstraintsArg, build_curve_fit
from squidgets3d.solve._result import SolveResult


def solve_curve_fit(
    scene: Scene,
    curve: SquidgetCurve,
    targets: npt.ArrayLike,
    *,
    points: Sequence[int] | npt.ArrayLike | None = None,
    constraints: ConstraintsArg = "default",
    weights: npt.ArrayLike | None = None,
    regularization: float = DEFAULT_REGULARIZATION,
    q0: npt.ArrayLike | None = None,
    max_iters: int = DEFAULT_MAX_ITERS,
    tol: float = DEFAULT_TOL,
    extra_dofs: Sequence[int] = (),
    start: npt.ArrayLike | None = None,
) -> SolveResult:
    """Joint values that put the curve's points on `targets`, within the constraints.

    targets: (k, 3) [m] world positions for the curve points `points` (indices into the
    curve; default all, in order). The solve starts at `q0` (default: the scene's current
    pose, which it does not change) and pulls towards it with weight `regularization`;
    constraints are bound there (feet planted where they are, locks holding its values).
    `tol` [m]: the solve has converged when every point is within `tol` of its target and
    every constraint holds. `start` (nq,): where the iterations begin (default `q0`), e.g.
    the pose a shorter solve of the same problem reached; the pull and the constraints stay
    at `q0`. Raises `InputError` for a malformed request, nothing else.
    """
    problem = build_curve_fit(
        scene,
        curve,
        targets,
        points=points,
        constraints=constraints,
        weights=weights,
        regularization=regularization,
        q0=q0,
        extra_dofs=extra_dofs,
    )
    if start is not None:
        first = np.array(start, dtype=float).reshape(-1)
        if first.shape != problem.reference.shape or not np.all(np.isfinite(first)):
            raise InputError(
                f"start: expected {problem.reference.size} finite joint values, got {first.shape}"
            )
        return solve_problem(problem, first, max_iters=max_iters, tol=tol)
    return solve_problem(problem, max_iters=max_iters, tol=tol)
