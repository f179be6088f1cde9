"""squidgets3d: pose articulated MuJoCo characters by drawing strokes in mid-air.

The public names of the core are re-exported here; every other module is private.
"""

from __future__ import annotations

import scenes as _scenes  # noqa: F401  (chooses the headless GL backend before mujoco loads)

__version__ = "0.1.0"
from squidgets3d.matching import CurveMatch as CurveMatch, MatchWeights as MatchWeights, match_curves as match_curves  # noqa: E501, I001
from squidgets3d.curves import SquidgetCurve as SquidgetCurve, abstraction_curves as abstraction_curves, rig_curves as rig_curves  # noqa: E501
from squidgets3d.engine import EditRecord as EditRecord, Feedback as Feedback, History as History, Session as Session, Stroke as Stroke, StrokeBuilder as StrokeBuilder  # noqa: E501, I001
from squidgets3d.solve import DragSolver as DragSolver, PlausibilityReport as PlausibilityReport, SolveResult as SolveResult, plausibility as plausibility, solve_curve_fit as solve_curve_fit  # noqa: E501
