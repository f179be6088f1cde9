"""`build_curve_fit`: the unsolved curve-fit problem (after mink's `build_ik`).

Which dofs a solve may move: the curve's attribute set, plus the free joints of bodies that
the enabled MJCF equalities tie to the character (the axe's free joint when the grips are
on: the axe follows the hands), plus any `extra_dofs` the caller names. Everything else
stays at its value in `q0`. Constraints that cannot see the free dofs (a planted foot when
neither the legs nor the root may move) are left out of the iterations; they are still
reported in the violations.
"""

from __future__ import annotations

import weakref
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Literal

import mujoco
import numpy as np
import numpy.typing as npt

from constraints import (
    BoundConstraints,
    ConstraintSet,
    EqualityConstraint,
    MjcfEquality,
    NonPenetration,
    PlausibilityConstraint,
    StaticBalance,
)
from scenes import Scene
from squidgets3d.curves import SquidgetCurve
from squidgets3d.errors import InputError

ConstraintsArg = ConstraintSet | BoundConstraints | Sequence[str] | Literal["default"] | None
DEFAULT_REGULARIZATION = 1e-4  # [m^2 per rad^2]: the pull towards the start pose


@dataclass(frozen=True, eq=False)
class CurveFitProblem:
    """A curve-fit problem bound to a scene, ready for `solve_problem`.

    point_index: (k,) curve point indices; targets: (k, 3) [m] world; weights: (k,) >= 0;
    reference: (nq,) the pose the regularisation pulls towards (and the constraints were
    bound at); dofs: (a,) dof indices the solve moves; bound: the constraints;
    active: those the iterations linearise.
    """

    scene: Scene
    curve: SquidgetCurve
    point_index: np.ndarray
    targets: np.ndarray
    weights: np.ndarray
    regularization: float
    reference: np.ndarray
    dofs: np.ndarray
    bound: BoundConstraints
    active: tuple[PlausibilityConstraint, ...]

    def with_targets(self, targets: npt.ArrayLike) -> CurveFitProblem:
        """The same problem with new targets (k, 3) [m] (cheap: nothing is rebuilt)."""
        return replace(self, targets=_targets(targets, self.point_index.shape[0]))


def _targets(targets: npt.ArrayLike, k: int) -> np.ndarray:
    try:
        t = np.array(targets, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"targets: expected ({k}, 3) numbers: {exc}") from None
    if t.shape != (k, 3):
        raise InputError(f"targets: expected shape ({k}, 3) for {k} curve points, got {t.shape}")
    if not np.all(np.isfinite(t)):
        raise InputError("targets: must be finite")
    return t


def _constraint_set(scene: Scene, constraints: ConstraintsArg) -> ConstraintSet:
    if isinstance(constraints, ConstraintSet):
        return constraints
    if constraints is None:
        return ConstraintSet()
    base = ConstraintSet.from_scene(scene)
    if isinstance(constraints, str):
        if constraints != "default":
            raise InputError(
                f"constraints: expected a ConstraintSet, 'default' or names, got {constraints!r}"
            )
        return base
    if isinstance(constraints, BoundConstraints):  # build_curve_fit takes those as they are
        raise InputError("constraints: already bound; pass them to build_curve_fit")
    wanted = list(constraints)
    for name in wanted:
        base.spec(name)  # raises UnknownConstraintError listing the known names
    for name in base.names:
        if name not in wanted:
            base.disable(name)
    return base


def _start_pose(scene: Scene, q0: npt.ArrayLike | None) -> np.ndarray:
    m = scene.model
    q = scene.qpos if q0 is None else np.array(q0, dtype=float)
    if q.shape != (m.nq,):
        raise InputError(f"q0: expected shape ({m.nq},), got {q.shape}")
    if not np.all(np.isfinite(q)):
        raise InputError("q0: must be finite")
    q = q.copy()
    mujoco.mj_normalizeQuat(m, q)
    return q


# Whether an MJCF equality sees a set of dofs depends on the kinematic tree only, and
# those constraints are shared per model (constraints._set): remembered per (object, dofs).
_RELEVANT: weakref.WeakKeyDictionary[PlausibilityConstraint, dict[bytes, bool]]
_RELEVANT = weakref.WeakKeyDictionary()


def _relevant(c: PlausibilityConstraint, bound: BoundConstraints, dofs: np.ndarray) -> bool:
    if isinstance(c, NonPenetration | StaticBalance) or not isinstance(c, EqualityConstraint):
        return True  # contact sets change; COM and limits are cheap
    shared = isinstance(c, MjcfEquality)
    key = dofs.tobytes()
    if shared and key in _RELEVANT.get(c, {}):
        return _RELEVANT[c][key]
    jac = c.compute_jacobian(bound.workspace)
    out = bool(jac.size) and bool(np.any(jac[:, dofs] != 0.0))
    if shared:
        _RELEVANT.setdefault(c, {})[key] = out
    return out


def build_curve_fit(
    scene: Scene,
    curve: SquidgetCurve,
    targets: npt.ArrayLike,
    *,
    points: Sequence[int] | npt.ArrayLike | None = None,
    constraints: ConstraintsArg = "default",
    weights: npt.ArrayLike | None = None,
    regularization: float = DEFAULT_REGULARIZATION,
    q0: npt.ArrayLike | None = None,
    extra_dofs: Sequence[int] = (),
) -> CurveFitProblem:
    """Validate the request and bind the constraints at `q0` (default: the scene's pose).

    targets: (k, 3) [m] world positions for the curve points `points` (indices into the
    curve; default all, in order). weights: (k,) per point (default 1). regularization:
    weight of `||q - q0||^2` in dof space [m^2/rad^2]. constraints: a `ConstraintSet`, the
    scene's defaults ("default"), a subset of their names, None for none, or
    `BoundConstraints` already bound at `q0` (not bound again).
    """
    n = len(curve)
    if points is None:
        index = np.arange(n)
    else:
        index = np.asarray(points).reshape(-1)
        if index.size == 0 or not np.issubdtype(index.dtype, np.integer):
            raise InputError(f"points: expected integer indices into the curve, got {points!r}")
        index = index.astype(int)
        if np.any(index < 0) or np.any(index >= n):
            raise InputError(f"points: indices must be in [0, {n}), got {index.tolist()}")
    tgt = _targets(targets, index.shape[0])
    if weights is None:
        w = np.ones(index.shape[0])
    else:
        w = np.array(weights, dtype=float).reshape(-1)
        if w.shape != (index.shape[0],) or not np.all(np.isfinite(w)) or np.any(w < 0):
            raise InputError(
                f"weights: expected {index.shape[0]} finite values >= 0, got {weights!r}"
            )
    if not np.isfinite(regularization) or regularization < 0:
        raise InputError(f"regularization: expected a finite value >= 0, got {regularization!r}")
    if np.any(curve.bodies >= scene.model.nbody):
        raise InputError(f"curve {curve.name!r}: body ids outside scene {scene.name!r}")
    reference = _start_pose(scene, q0)
    if isinstance(constraints, BoundConstraints):  # bound already, by a caller that checked it
        if not np.array_equal(constraints.reference, reference):
            raise InputError("constraints: bound at another pose than q0; bind them at q0")
        bound = constraints
    else:
        bound = _constraint_set(scene, constraints).build(scene, reference)
    nv = scene.model.nv
    extra = np.asarray(list(extra_dofs), dtype=int)
    if np.any(extra < 0) or np.any(extra >= nv):
        raise InputError(f"extra_dofs: indices must be in [0, {nv})")
    dofs = np.unique(np.concatenate([curve.dofs, np.asarray(bound.carried_dofs, dtype=int), extra]))
    if dofs.size == 0 or np.any(dofs >= nv):
        raise InputError(f"curve {curve.name!r}: attribute set has no valid dofs: {curve.dofs}")
    active = tuple(c for c in bound.constraints if _relevant(c, bound, dofs))
    return CurveFitProblem(
        scene,
        curve,
        index,
        tgt,
        w,
        float(regularization),
        reference,
        dofs.astype(int),
        bound,
        active,
    )
