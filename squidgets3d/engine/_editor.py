"""The `Editor` protocol (how an edit is applied) and the constrained editor the Session uses.

An editor takes the scene, the pose to start from, a curve, the curve vertices to move and
their targets, and returns the new pose with a report. `ConstrainedEditor` runs the
constrained curve-fit solve (`squidgets3d.solve.solve_curve_fit`) with the scene's default
constraints minus the ones the session has switched off; its drags run `DragSolver`, warm-
started from the previous sample.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal, Protocol

import mujoco
import numpy as np
import numpy.typing as npt

from constraints import BoundConstraints, ConstraintSet
from scenes import Scene
from squidgets3d.curves import SquidgetCurve
from squidgets3d.errors import InputError
from squidgets3d.solve import (
    DEFAULT_MAX_ITERS,
    DEFAULT_REGULARIZATION,
    DEFAULT_TOL,
    DragSolver,
    SolveResult,
    solve_curve_fit,
)


@dataclass(frozen=True, eq=False)
class EditOutcome:
    """What an editor returns.

    qpos: (nq,) the new pose; fit_error / fit_max: RMS and largest distance [m] of the moved
    curve points to their targets; converged: every point within tolerance and every
    enabled constraint satisfied; status: why the solve stopped (`SolveStatus`);
    iterations: Gauss-Newton steps; violations: (constraint name, violation in its unit)
    for every enabled constraint; solver: a short name of what produced it.
    """

    qpos: np.ndarray = field(repr=False)
    fit_error: float
    converged: bool
    violations: tuple[tuple[str, float], ...] = ()
    solver: str = ""
    fit_max: float = 0.0
    status: str = ""
    iterations: int = 0

    @classmethod
    def from_result(cls, result: SolveResult, solver: str) -> EditOutcome:
        """Wrap a `SolveResult` (violations sorted by name, so reports are stable)."""
        return cls(
            qpos=np.array(result.q, dtype=float),
            fit_error=float(result.fit_error.rms),
            converged=bool(result.converged),
            violations=tuple(sorted((k, float(v)) for k, v in result.violations.items())),
            solver=solver,
            fit_max=float(result.fit_error.max),
            status=str(result.status),
            iterations=int(result.iterations),
        )


class DragHandle(Protocol):
    """One drag in progress: `update(targets)` per input sample, `settle()` once released."""

    def update(self, targets: np.ndarray) -> EditOutcome:
        """targets: (v, 3) [m] world positions for the dragged vertices."""
        ...

    def settle(self) -> EditOutcome:
        """The last sample's targets solved to convergence: the pose the drag ends at."""
        ...


class Editor(Protocol):
    """Applies edits: make curve vertices `points` reach `targets`."""

    def edit(
        self,
        scene: Scene,
        qpos: np.ndarray,
        curve: SquidgetCurve,
        points: np.ndarray,
        targets: np.ndarray,
        *,
        disabled_constraints: frozenset[str] = frozenset(),
        max_iters: int | None = None,
        start: np.ndarray | None = None,
    ) -> EditOutcome:
        """qpos: (nq,) start pose; points: (v,) vertex indices of `curve`; targets: (v, 3)
        [m] world frame; max_iters: a cap on the solve's iterations below the editor's own
        (a quick trial solve, to rank candidate edits); start: (nq,) where the iterations
        begin, when not at `qpos` (continuing a trial solve; the edit is still from `qpos`).
        Must not change `scene`'s pose. Returns the new pose and a report."""
        ...

    def start_drag(
        self,
        scene: Scene,
        qpos: np.ndarray,
        curve: SquidgetCurve,
        points: np.ndarray,
        *,
        disabled_constraints: frozenset[str] = frozenset(),
    ) -> DragHandle:
        """Begin a drag of vertices `points` (v,) from pose `qpos` (nq,)."""
        ...

    def restore(
        self,
        scene: Scene,
        target: np.ndarray,
        curve: SquidgetCurve,
        *,
        disabled_constraints: frozenset[str] = frozenset(),
    ) -> EditOutcome:
        """The pose nearest to `target` (nq,) over the curve's attribute set that satisfies
        the constraints: `target` itself, bit for bit, when it already does (a bookmark
        restored onto the pose it was drawn at)."""
        ...


ConstraintChoice = Literal["default", "none"]


class ConstrainedEditor:
    """The constrained curve-fit solve, with the scene's default constraints.

    constraints: "default" (the scene's `default_constraints` minus the session's disabled
    ones) or "none" (the same Gauss-Newton solve with no plausibility constraints at all:
    a comparison, never the default). regularization [m^2/rad^2], max_iters and tol [m]
    are passed to `solve_curve_fit`; drag_iters is the warm-started iterations per sample.
    """

    def __init__(
        self,
        *,
        constraints: ConstraintChoice = "default",
        regularization: float = DEFAULT_REGULARIZATION,
        max_iters: int = DEFAULT_MAX_ITERS,
        tol: float = DEFAULT_TOL,
        drag_iters: int = 1,  # DragSolver's default: one step per sample
    ) -> None:
        if constraints not in ("default", "none"):
            raise InputError(f"constraints: expected 'default' or 'none', got {constraints!r}")
        if not regularization >= 0.0 or max_iters < 1 or not tol > 0.0 or drag_iters < 1:
            raise InputError(
                "need regularization >= 0, max_iters >= 1, tol > 0 and drag_iters >= 1; got "
                f"{regularization}, {max_iters}, {tol}, {drag_iters}"
            )
        self.constraints: ConstraintChoice = constraints
        self.regularization = float(regularization)
        self.max_iters = int(max_iters)
        self.tol = float(tol)
        self.drag_iters = int(drag_iters)
        self.solver = "constrained" if constraints == "default" else "unconstrained"
        # the constraints last bound for `edit`: a one-stroke search solves a dozen trial
        # edits from the same pose with the same constraints (binding took ~1 ms each)
        self._bound: tuple[Scene, mujoco.MjModel, bytes, frozenset[str], BoundConstraints] | None
        self._bound = None

    def constraint_set(self, scene: Scene, disabled: frozenset[str]) -> ConstraintSet | None:
        """The scene's default constraints, every one on except `disabled` (None when "none").

        `disabled` is the whole truth: a constraint the scene declares off is switched on
        when the session no longer lists it."""
        if self.constraints == "none":
            return None
        cs = ConstraintSet.from_scene(scene)
        for name in cs.names:
            if name in disabled:
                cs.disable(name)
            else:
                cs.enable(name)
        return cs

    def bound_constraints(
        self, scene: Scene, qpos: np.ndarray, disabled: frozenset[str]
    ) -> BoundConstraints | None:
        """`constraint_set` bound at `qpos` (nq,) with its quaternions normalised, as
        `solve_curve_fit` binds them; the last binding is reused for the same scene (and
        model), pose and switches, with its workspace brought back to that pose."""
        if self.constraints == "none":
            return None
        q = np.array(qpos, dtype=float)
        if q.shape != (scene.model.nq,):  # the messages `solve_curve_fit` gives
            raise InputError(f"q0: expected shape ({scene.model.nq},), got {q.shape}")
        if not np.all(np.isfinite(q)):
            raise InputError("q0: must be finite")
        mujoco.mj_normalizeQuat(scene.model, q)
        key = q.tobytes()
        last = self._bound
        if (
            last is not None
            and last[0] is scene
            and last[1] is scene.model
            and last[2] == key
            and last[3] == disabled
        ):
            last[4].update(q)  # where binding leaves the workspace
            return last[4]
        cs = self.constraint_set(scene, disabled)
        assert cs is not None
        bound = cs.build(scene, q)
        self._bound = (scene, scene.model, key, disabled, bound)
        return bound

    def edit(
        self,
        scene: Scene,
        qpos: np.ndarray,
        curve: SquidgetCurve,
        points: np.ndarray,
        targets: np.ndarray,
        *,
        disabled_constraints: frozenset[str] = frozenset(),
        max_iters: int | None = None,
        start: np.ndarray | None = None,
    ) -> EditOutcome:
        """See `Editor.edit`."""
        iters = self.max_iters if max_iters is None else max(1, min(int(max_iters), self.max_iters))
        result = solve_curve_fit(
            scene,
            curve,
            targets,
            points=np.asarray(points, dtype=int),
            constraints=self.bound_constraints(scene, qpos, disabled_constraints),
            regularization=self.regularization,
            q0=qpos,
            max_iters=iters,
            tol=self.tol,
            start=start,
        )
        return EditOutcome.from_result(result, self.solver)

    def start_drag(
        self,
        scene: Scene,
        qpos: np.ndarray,
        curve: SquidgetCurve,
        points: np.ndarray,
        *,
        disabled_constraints: frozenset[str] = frozenset(),
    ) -> _ConstrainedDrag:
        """See `Editor.start_drag`: a `DragSolver` bound at `qpos`."""
        solver = DragSolver(
            scene,
            curve,
            points=np.asarray(points, dtype=int),
            constraints=self.constraint_set(scene, disabled_constraints),
            regularization=self.regularization,
            q0=qpos,
            iters_per_update=self.drag_iters,
            tol=self.tol,
        )
        return _ConstrainedDrag(solver, f"{self.solver}_drag", self.max_iters)

    def restore(
        self,
        scene: Scene,
        target: np.ndarray,
        curve: SquidgetCurve,
        *,
        disabled_constraints: frozenset[str] = frozenset(),
    ) -> EditOutcome:
        """See `Editor.restore`.

        The constraints are bound at `target` (feet planted where the target puts them,
        locks holding its values), so only the absolute ones act: joint limits, the grips
        and other MJCF equalities, clearance and balance. When one is violated, the solve
        minimises the distance to `target` (the curve's own points are given zero weight:
        a bookmark curve stays on its canvas) within the constraints.
        """
        q = np.array(target, dtype=float)
        cs = self.constraint_set(scene, disabled_constraints)
        if cs is None:
            return EditOutcome(q, 0.0, True, (), f"{self.solver}_restore", status="target")
        # bound and solved from the target with its quaternions normalised, as
        # `solve_curve_fit` takes q0 (a blend of two bookmarks is normalised only to
        # rounding, and a binding at another pose than q0 is refused)
        start = q.copy()
        mujoco.mj_normalizeQuat(scene.model, start)
        bound = cs.build(scene, start)
        bound.update(start)
        if bound.feasible():
            violations = tuple(sorted((k, float(v)) for k, v in bound.violations().items()))
            return EditOutcome(
                q, 0.0, True, violations, f"{self.solver}_restore", status="target_feasible"
            )
        result = solve_curve_fit(
            scene,
            curve,
            np.asarray(curve.local_points)
            if np.all(curve.bodies == 0)
            else _world(scene, start, curve),
            constraints=bound,  # bound at the target above: not bound twice
            weights=np.zeros(len(curve)),
            regularization=1.0,
            q0=start,
            max_iters=self.max_iters,
            tol=self.tol,
        )
        return EditOutcome.from_result(result, f"{self.solver}_restore")


def _world(scene: Scene, qpos: np.ndarray, curve: SquidgetCurve) -> np.ndarray:
    """(k, 3) [m] the curve's world points at pose `qpos` (the scene's pose is unchanged)."""
    data = mujoco.MjData(scene.model)
    data.qpos[:] = qpos
    mujoco.mj_kinematics(scene.model, data)
    return curve.world_points(data)


class _ConstrainedDrag:
    def __init__(self, solver: DragSolver, name: str, settle_iters: int) -> None:
        self.solver = solver
        self.name = name
        self.settle_iters = settle_iters

    def update(self, targets: npt.ArrayLike) -> EditOutcome:
        return EditOutcome.from_result(self.solver.update(targets), self.name)

    def settle(self) -> EditOutcome:
        return EditOutcome.from_result(self.solver.settle(self.settle_iters), self.name)
