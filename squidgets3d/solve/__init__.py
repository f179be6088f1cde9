"""The constrained curve-fit solve: move a squidget curve onto its targets, plausibly.

`solve_curve_fit` (one edit), `DragSolver` (select-drag, warm-started every frame),
`plausibility` (a report on a pose), `warm_up` (compile the numba kernels ahead). See
docs/solve.md.
"""

from __future__ import annotations

from squidgets3d.solve._api import solve_curve_fit as solve_curve_fit
from squidgets3d.solve._drag import DragSolver as DragSolver
from squidgets3d.solve._gauss_newton import DEFAULT_MAX_ITERS as DEFAULT_MAX_ITERS
from squidgets3d.solve._gauss_newton import DEFAULT_TOL as DEFAULT_TOL
from squidgets3d.solve._gauss_newton import solve_problem as solve_problem
from squidgets3d.solve._plausibility import HoldResult as HoldResult
from squidgets3d.solve._plausibility import PlausibilityReport as PlausibilityReport
from squidgets3d.solve._plausibility import plausibility as plausibility
from squidgets3d.solve._plausibility import servo_controls as servo_controls
from squidgets3d.solve._plausibility import static_forces as static_forces
from squidgets3d.solve._problem import DEFAULT_REGULARIZATION as DEFAULT_REGULARIZATION
from squidgets3d.solve._problem import CurveFitProblem as CurveFitProblem
from squidgets3d.solve._problem import build_curve_fit as build_curve_fit
from squidgets3d.solve._result import FitError as FitError
from squidgets3d.solve._result import IterationRecord as IterationRecord
from squidgets3d.solve._result import SolveResult as SolveResult
from squidgets3d.solve._result import SolveStatus as SolveStatus
from squidgets3d.solve._warm_up import warm_up as warm_up
