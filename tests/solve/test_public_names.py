"""Every public name of the solve and constraints packages imports and is what it says."""

from __future__ import annotations

import constraints
import squidgets3d
import squidgets3d.solve as solve

SOLVE_NAMES = (
    "CurveFitProblem",
    "DragSolver",
    "FitError",
    "IterationRecord",
    "SolveResult",
    "SolveStatus",
    "build_curve_fit",
    "solve_curve_fit",
    "solve_problem",
    "warm_up",
)
CONSTRAINT_NAMES = (
    "BoundConstraints",
    "Constraint",
    "ConstraintError",
    "ConstraintSet",
    "ConstraintValueError",
    "EqualityConstraint",
    "EqualityRows",
    "InequalityConstraint",
    "JointLimits",
    "JointLock",
    "MjcfEquality",
    "NonPenetration",
    "PlantedContact",
    "PlausibilityConstraint",
    "RotationLock",
    "StaticBalance",
    "TranslationLock",
    "UnknownConstraintError",
    "Workspace",
    "build_constraints",
    "carried_free_dofs",
    "contact_points",
    "polygon_margin",
    "support_halfplanes",
    "warm_up",
    "workspace_for",
)


def test_solve_names() -> None:
    for name in SOLVE_NAMES:
        assert getattr(solve, name) is not None


def test_constraint_names() -> None:
    for name in CONSTRAINT_NAMES:
        assert getattr(constraints, name) is not None


def test_top_level_exports() -> None:
    assert squidgets3d.solve_curve_fit is solve.solve_curve_fit
    assert squidgets3d.DragSolver is solve.DragSolver
    assert squidgets3d.SolveResult is solve.SolveResult
