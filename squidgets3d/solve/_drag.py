"""`DragSolver`: select-drag, re-solved every frame from the previous frame's pose.

When a drag starts, the constraints are bound at the pose of that moment (feet planted
where they stand, locks holding its values) and the regularisation pulls towards it ("A'
close to A", A being the pose the drag began at). Each frame the controller moves the
selected curve rigidly; `update_rigid(rotation, translation)` turns that into targets for
the grabbed points, and a warm-started Gauss-Newton step (by default one,
`iters_per_update`) plus the projection follow.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from scenes import Scene
from squidgets3d.curves import SquidgetCurve
from squidgets3d.errors import InputError
from squidgets3d.solve._gauss_newton import (
    DEFAULT_TOL,
    INITIAL_RADIUS,
    Linearizer,
    _Point,
    iterate,
)
from squidgets3d.solve._problem import DEFAULT_REGULARIZATION, ConstraintsArg, build_curve_fit
from squidgets3d.solve._result import SolveResult

# One Gauss-Newton step (with its correction and the projection) per frame: the next frame
# continues from this one's pose, so further steps within a frame only chase a target the
# hand is already leaving. On the line-of-action recording (the axe on the log, every
# default constraint) 4 steps a frame gave a mean RMS fit of 0.384 mm, 1 step 0.397 mm
# (with the trust box carried over, below), at p95 5.5 ms instead of 1.7 ms a sample (the
# budget is 2 ms).
DEFAULT_ITERS_PER_UPDATE = 1
# Each frame starts with the trust box the last one ended with (shrunk after a rejected
# step, grown after a full one), not smaller than this [rad or m]: restarting every frame
# at INITIAL_RADIUS, a step rejected there was rejected again in every frame after it.
MIN_CARRIED_RADIUS = 0.01
_EYE = np.eye(3)


class DragSolver:
    """Warm-started per-frame curve fits for one drag of one curve.

    grab_points: (k, 3) [m] the dragged points where the drag began; q: (nq,) the pose of
    the last frame (the start pose before the first update).
    """

    def __init__(
        self,
        scene: Scene,
        curve: SquidgetCurve,
        *,
        points: Sequence[int] | npt.ArrayLike | None = None,
        constraints: ConstraintsArg = "default",
        weights: npt.ArrayLike | None = None,
        regularization: float = DEFAULT_REGULARIZATION,
        q0: npt.ArrayLike | None = None,
        iters_per_update: int = DEFAULT_ITERS_PER_UPDATE,
        tol: float = DEFAULT_TOL,
        extra_dofs: Sequence[int] = (),
    ) -> None:
        if iters_per_update < 1:
            raise InputError(f"iters_per_update: expected >= 1, got {iters_per_update}")
        k = len(curve) if points is None else int(np.asarray(points).reshape(-1).size)
        problem = build_curve_fit(
            scene,
            curve,
            np.zeros((k, 3)),
            points=points,
            constraints=constraints,
            weights=weights,
            regularization=regularization,
            q0=q0,
            extra_dofs=extra_dofs,
        )
        ws = problem.bound.workspace
        ws.update(problem.reference)
        self.grab_points = curve.world_points(ws.data)[problem.point_index].copy()
        self.problem = problem.with_targets(self.grab_points)
        self.grab_points.setflags(write=False)
        self._centroid = self.grab_points.mean(axis=0)
        self.q = self.problem.reference.copy()
        self.iters_per_update = int(iters_per_update)
        self.tol = float(tol)
        self._lin = Linearizer(self.problem)
        self._last: _Point | None = None  # final point of the last frame, reused as the start
        self._radius = INITIAL_RADIUS  # trust box for the next frame's first step
        self.frames = 0

    def update(self, targets: npt.ArrayLike) -> SolveResult:
        """One frame: targets (k, 3) [m] for the dragged points; warm start from `q`."""
        self._lin.p = self.problem.with_targets(targets)
        self.frames += 1
        return self._iterate(self.iters_per_update)

    def settle(self, max_iters: int) -> SolveResult:
        """The last frame's targets solved on, up to `max_iters` more steps, until the solve
        stops: where the drag ends (one step a frame trails a moving hand; once the hand
        lets go there is time to land). Before any frame, the start pose held."""
        return self._iterate(max_iters)

    def _iterate(self, max_iters: int) -> SolveResult:
        """Up to `max_iters` steps on the current targets from the last frame's point (the
        start pose before the first), carrying the trust box on."""
        start = self._last if self._last is not None else self.q
        result, self._last, radius = iterate(
            self._lin, start, max_iters=max_iters, tol=self.tol, radius=self._radius
        )
        self._radius = max(radius, MIN_CARRIED_RADIUS)
        self.q = np.array(result.q)
        return result

    def update_rigid(
        self,
        rotation: npt.ArrayLike,
        translation: npt.ArrayLike,
        pivot: npt.ArrayLike | None = None,
    ) -> SolveResult:
        """One frame of a rigid drag: grabbed points rotated (3, 3) about `pivot` (3,) [m]
        (default: their centroid) and translated (3,) [m], all in the world frame."""
        rot = np.asarray(rotation, dtype=float)
        if rot.shape != (3, 3) or not float(np.abs(rot @ rot.T - _EYE).max()) <= 1e-6:
            raise InputError(f"rotation: expected a (3, 3) rotation matrix, got {rot.shape}")
        t = np.asarray(translation, dtype=float).reshape(-1)
        if t.shape != (3,) or not np.all(np.isfinite(t)):
            raise InputError(f"translation: expected 3 finite numbers, got {translation!r}")
        c = self._centroid if pivot is None else np.asarray(pivot, dtype=float)
        return self.update((self.grab_points - c) @ rot.T + c + t)
